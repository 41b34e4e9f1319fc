#!/usr/bin/env bash
# Regenerates the measured figures in docs/results/: each NAME below runs its programs through
# bench/record.sh, which writes docs/results/NAME.md with the date, the tree, the machine and
# the command. Builds what they need first (the normal build/, benchmarks included).
# Usage: bench/record-results.sh NAME...   or   bench/record-results.sh --list
# Times (benchmarks) want a quiet machine; the simulation results (RMSE, runs, bandwidths) do
# not depend on the machine.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${SHAKE_BUILD_DIR:-$root/build}"
record() { "$root/bench/record.sh" "$@"; }

# name: what it is (the docs that explain it), one line.
declare -A about=(
  [tune-servo]="Closed-loop response of the servo loop per DOF with the shipped gains, loaded and bare rigs (procedure: docs/servo.md, \"Servo tuning\"; CTest ServoOnRig.* asserts the bandwidths)."
  [paper-table]="Zhang et al. 2023's scenarios on the simulated rig, beside the paper's figures (docs/iteration.md)."
  [record-campaigns]="Every shipped record at full length through the daemon: the worst channel's relative RMSE per table run, for the accurate, the 180-degree and the bare-table FRF (docs/iteration.md, \"Every shipped record\"; CTest ShippedRecord.* asserts the goals)."
  [benchmarks]="The Google Benchmark programs and the per-tick timings (medians; docs/servo.md and docs/development.md say what each measures and its target)."
  [campaign-folder-size]="The size of a campaign folder per file (docs/operator-guide.md, \"The campaign folder\")."
  [secant-large-error]="The secant method against the paper's 180-degree FRF error, per 1 Hz after every run (docs/iteration.md)."
  [vertical-floor]="Why the vertical channels stop where they do: noise, repeatable error, nonlinearity, per band (docs/iteration.md)."
  [iteration-study]="One method on El Centro at full length, per run and per line (docs/iteration.md)."
  [campaign-closed-loop]="The methods on the synthetic reference with three FRFs, as CTest ClosedLoop.* prints and asserts them (docs/iteration.md)."
  [flexible-specimen]="The flexible deck with the bare-table FRF, as CTest FlexibleDeck.* and FlexibleDeckRecord.* print and assert them (docs/iteration.md, \"A flexible specimen\")."
  [daemon-process]="status latency, stalled monitor clients and memory, as the daemon-process tests print them (docs/development.md, \"Daemon-process tests\")."
  [scale]="What the controller costs as the rig grows: identification and one update step per channel count and record length, the servo law and safety monitor per tick at 1-4 kHz with 16 and 32 actuators, fitted exponents (docs/iteration.md, \"Cost as the rig grows\")."
  [array-four]="Four tables under one flexible deck, 24 channels (config/sim-array4.yaml): identification, then the adaptive and the secant method, per table run (docs/iteration.md, \"Four tables\")."
  [perturbed-plant]="The perturbed-plant campaigns and the friction procedure as CTest PerturbedPlant.* and Friction* print and assert them (docs/iteration.md, \"When the rig is not the model\"; docs/servo.md, \"Friction feed-forward, measured on the rig\")."
  [fuzz-stage]="Executions per fuzz target in one run of the fuzz stage at 60 s a target (docs/development.md, \"Bad input and fuzzing\")."
)
names=(tune-servo paper-table record-campaigns benchmarks campaign-folder-size
       secant-large-error vertical-floor iteration-study campaign-closed-loop flexible-specimen
       daemon-process scale perturbed-plant array-four fuzz-stage)

if [[ $# -eq 0 ]]; then
  echo "usage: $0 NAME... | --list" >&2
  exit 2
fi
if [[ $1 == --list ]]; then
  for n in "${names[@]}"; do echo "$n: ${about[$n]}"; done
  echo "(test-stages: SHAKE_STAGE_TIMES=docs/results/test-stages.md ./tests/run.sh;"
  echo " unit-security: packaging/unit-security.sh after ./packaging/build-deb.sh)"
  exit 0
fi
for n in "$@"; do
  [[ -n ${about[$n]:-} ]] || { echo "unknown results '$n' (--list)" >&2; exit 2; }
done

"$root/.ci/build.sh" -- all  # all, the benchmarks among them (.ci/build.sh)
for n in "$@"; do
  case $n in
    tune-servo)
      record "$n" --about "${about[$n]}" -- sh -c \
        "tune_servo --config config/sim.yaml && tune_servo --config config/sim-bare.yaml" ;;
    paper-table)
      record "$n" --about "${about[$n]}" -- paper_table ;;
    record-campaigns)
      record "$n" --about "${about[$n]}" -- sh -c \
        "echo '## accurate FRF'; record_campaigns.sh; echo; echo '## FRF turned by 180 degrees over 5-15 Hz'; FRF=perturbed record_campaigns.sh; echo; echo '## the bare tables FRF'; FRF=bare record_campaigns.sh" ;;
    benchmarks)
      # The per-tick timings, then the Google Benchmark programs (medians of 5 repetitions).
      record "$n" --about "${about[$n]}" -- sh -c 'bench_servo_tick && bench_safety_monitor &&
        for b in bench_plant bench_identify bench_conditioning bench_iterate bench_monitor_fanout \
                 bench_comedi_io; do
          "$b" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true || exit 1
        done' ;;
    campaign-folder-size)
      record "$n" --about "${about[$n]}" -- campaign_folder_size.sh ;;
    secant-large-error)
      record "$n" --about "${about[$n]}" -- secant_large_error ;;
    vertical-floor)
      record "$n" --about "${about[$n]}" -- vertical_floor ;;
    iteration-study)
      record "$n" --about "${about[$n]}" -- iteration_study ;;
    campaign-closed-loop)
      record "$n" --about "${about[$n]}" -- "$build/tests/test_integration" --gtest_filter='ClosedLoop.*' ;;
    flexible-specimen)
      record "$n" --about "${about[$n]}" -- "$build/tests/test_integration" \
        --gtest_filter='FlexibleDeck.*:*FlexibleDeckRecord.*' ;;
    daemon-process)
      record "$n" --about "${about[$n]}" -- sh -c "$build/tests/daemon_process/test_daemon_process \
        --gtest_filter='DaemonStateGuard.*:DaemonMonitor.*' && $build/tests/daemon_process/test_daemon_realclock" ;;
    scale)
      record "$n" --about "${about[$n]}" -- bench_scale 3 ;;
    array-four)
      record "$n" --about "${about[$n]}" -- array_campaign 6 ;;
    perturbed-plant)
      record "$n" --about "${about[$n]}" -- "$build/tests/test_integration" \
        --gtest_filter='*PerturbedPlant.*:Friction*' ;;
    fuzz-stage)
      SHAKE_FUZZ_SECONDS=60 record "$n" --about "${about[$n]}" -- tests/run.sh --stage fuzz ;;
  esac
done
