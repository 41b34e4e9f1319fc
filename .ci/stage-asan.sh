#!/usr/bin/env bash
# AddressSanitizer + UBSan stage: the test executables and the two programs they run (no
# benchmarks) in build-asan/ (the tree the fuzz stage shares: .ci/sanitizer-env.sh), and every
# CTest test on them.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/.ci/sanitizer-env.sh"
# The fuzz targets' replays (label fuzz_replay) are not built here: the fuzz stage, before
# this one in the same tree, runs each libFuzzer program over the same seeds, regressions and
# pending inputs under the same sanitizers first.
asan_build "${asan_test_targets[@]}"
cd "$asan_dir"
# Left out under ASan (each runs in the normal stage): the closed-loop iteration studies, the
# no-false-trip drives and the full-length real-record campaigns (RealRecord, ShippedRecord,
# FlexibleDeckRecord:
# 190-240 s each here, 7 of the stage's 13.5 min when they ran), 10-40 s each there and 3-10
# times that here, which repeat the code paths the shorter tests cover; the soak's 150 steps
# (its first steps run in the fault tests).
# The real-clock tests (label realclock) keep wall-clock margins that ASan's slowdown breaks;
# they run alone in the normal stage. The emulated Comedi boards (label comedi_emulated, a
# library preloaded into the test programs and the daemon) run in the normal stage only: they
# have not been tried under ASan.
# RigSession.ADeadlineFault... runs the 1 kHz loop on the real clock and expects reset to hold
# it free of misses, which ASan's slowdown on a loaded machine does not allow.
slow='^(ClosedLoop\.|SafetyNormalOperation\.|DaemonSoak\.|RealRecord\.|FlexibleDeck\.|.*FlexibleDeckRecord\.|.*ShippedRecord\.|'
slow+='RigSession\.ADeadlineFaultLatchesOnAHungReadAndResetClearsIt|'
# As under TSan: the daemon-process tests that play whole campaigns or 45 s plays over the
# socket pass the test client's wall-clock waits (60 s replies, 30 s events) at ASan's speed
# (seen: AWholeCampaignWithRawJsonLines, the three FaultDuringPlay cases), and the
# fifty-stalled-monitors test bounds the daemon's resident memory, which ASan's shadow and
# quarantine inflate (580 MB against its 495 MB bound): figures for the normal stage.
slow+='DaemonCampaign\.AWholeCampaignWithRawJsonLines|.*DaemonFaultDuringPlay\.|'
slow+='DaemonMonitor\.FiftyStalled|'
# The daemon-process campaigns: the same campaign code runs under ASan in-process above
# (CampaignOnBareTables, the integration tests); a daemon per test under ASan costs minutes.
slow+='DaemonCampaign\.|DaemonShutdown\.|DaemonStateGuard\.StatusFromASecondClient|'
# A campaign and its tampered copies resumed, and a campaign as another user until its save
# fails: the checks are the normal stage's (9 and 7 s here, a daemon's campaign under ASan).
slow+='DaemonResumeChecks\.|CheckBeforeRunsAsAnotherUser\.|'
slow+='DaemonRunControl\.(IdentifyThenIterate|StopEndsTheCampaign)|ShakectlInterrupt\.|'
# One whole campaign in process (CampaignOnBareTables.AnAdaptiveCampaign...), as under TSan: the
# resume at a level is the same code on the same data (35-40 s each here). Of the report tests,
# the whole report and a corrupt file stay; a truncated or missing file is the same reader's
# error path, and the reference that stays loaded and the line per run are the daemon's, not
# the report's (12-13 s each here: the campaign's files read under ASan). The bandwidth sweep
# and the specimen's resonance are long runs of the plant and servo that the stability and
# bare-resonance tests run in short (13-19 s each here).
slow+='CampaignOnBareTables\.ACampaignWithLevelsResumes|ServoOnRig\.(EachTranslationHasTheDocumentedBandwidth|TheBandwidthsAtTwoAndFourKilohertzAreThoseAtOne)|'
# The twelve-channel campaign (11 s) and the bandwidths at three rates (6 s): their kernels at
# 12 and 24 channels and the servo at every rate run under ASan in test_control's and the
# rig session's shorter tests.
slow+='CampaignSixDof\.|'
# The seven perturbed-plant campaigns (3 s each here, 25 s in all): the plant's scale and the
# sensor gain run under ASan in test_plant_sim, the campaign's code in CampaignReportFolder.
slow+='Issue27/PerturbedPlant\.|'
slow+='RigResonance\.SpecimenAddsTheLoadedModeInsideTheBandBelowTheOilColumn|'
slow+='CampaignReport\.(ATruncatedRunFileIsNamed|AMissingRunFileIsNamedAndNoReportIsMade|'
slow+='AfterTheCampaignItsReferenceStaysLoaded|WithoutATerminalTheCampaignPrintsALinePerRun|'
# The report twice more with other units: the reading of channel_units is a line of C++.
slow+='EachChannelIsInItsUnitAndAnOlderFolderInG)|'
# The report in a browser and its model error, and reference build's noise floor: shakectl's
# report and conditioning code under ASan stays in EveryPlotIsMade and the fit-advice tests;
# these add Chromium, two more reports and El Centro conditioned a dozen times (6-15 s each).
slow+='CampaignReport\.(HeadlessChromium|TheModelError)|ReferenceNoiseFloor\.|'
slow+='ShakectlReference\.TheAdviceFollowedAsPrintedFits|'
# The in-process campaign (21 s here; the tsan and normal stages run it) and the peer-rights
# check through a daemon started as a system user (10 s; the same rights code runs as root in
# FilesARequestNamesAreOpenedWithThePeersRights): a campaign's code stays under ASan in
# CampaignReportFolder, through the daemon process.
slow+='CampaignOnBareTables\.AnAdaptiveCampaignWritesTheCampaignFolder|'
slow+='DaemonSafety\.AnUnprivilegedDaemonWithOnlySetuidAndSetgidOpensFilesWithThePeersRights|'
slow+='.*_NOT_BUILT)'
# Label web: shaketable-web and its browser tests are the normal stage's (its HTTP parsing is
# Boost.Beast's; Chromium under ASan would be slow and is not ours).
ctest --output-on-failure -j "$(nproc)" --timeout 900 -E "$slow" -LE 'realclock|comedi_emulated|fuzz_replay|web'
