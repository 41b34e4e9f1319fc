// What the daemon core turns into the protocol's types: each job's result as its reply
// (byte for byte what the daemon sent before the replies had types), a fault as the station
// words it, the loop's timing as the rt layer reports it, and a campaign iteration as
// summary.json keeps it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "daemon/core/fault_detail_of.hpp"
#include "daemon/core/job_results.hpp"
#include "daemon/core/loop_status_of.hpp"
#include "daemon/jobs/campaign_summary.hpp"
#include "daemon/protocol/job_events.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/rt/latency_json.hpp"
#include "daemon/station/fault_report.hpp"
#include "hal/backend.hpp"
#include "support/shipped_rig.hpp"

namespace shake::daemon::wire_conversions_test {
namespace {

using nlohmann::json;

/// The reply's fields as JSON text (keys sorted, as on the wire).
std::string body(const JobResult& r) {
  return reply_body(r).dump();
}

TEST(JobReplies, HydraulicsOnLowAndOffAsBefore) {
  EXPECT_EQ(body(HydraulicsOnDone{20.5, false, false}),
            R"({"hydraulics":"high","supply_pressure_mpa":20.5})");
  EXPECT_EQ(body(HydraulicsOnDone{2.5, true, true}),
            R"({"already":true,"hydraulics":"low","supply_pressure_mpa":2.5})");
  EXPECT_EQ(body(HydraulicsOffDone{}), R"({"hydraulics":"off"})");
  EXPECT_EQ(body(HydraulicsOffDone{"hydraulics on"}),
            R"({"cancelled":"hydraulics on","hydraulics":"off"})");
}

TEST(JobReplies, IdentifyPlayResetAndTheFilesAsBefore) {
  EXPECT_EQ(body(IdentifyDone{2049, {"X: low coherence"}, std::nullopt}),
            R"({"lines":2049,"warnings":["X: low coherence"]})");
  EXPECT_EQ(body(IdentifyDone{17, {}, "/f.csv"}), R"({"lines":17,"saved":"/f.csv","warnings":[]})");
  EXPECT_EQ(body(PlayDone{RunOutcome::Completed, 100, ""}),
            R"({"outcome":"completed","samples":100})");
  EXPECT_EQ(body(PlayDone{RunOutcome::Stopped, 40, "/d/r.csv"}),
            R"({"outcome":"stopped","response":"/d/r.csv","samples":40})");
  EXPECT_EQ(body(ResetDone{FaultCode::StrokeLimit}),
            R"({"cleared":"stroke_limit","state":"idle"})");
  EXPECT_EQ(body(ReferenceLoaded{"/r.at2 -> X", {"X"}, 2001, 1000, 2.001, true}),
            R"({"channels":["X"],"conditioned":"here","duration_s":2.001,"fs_hz":1000.0,)"
            R"("samples":2001,"source":"/r.at2 -> X"})");
  EXPECT_EQ(
      json::parse(body(ReferenceLoaded{"/r.csv", {"X"}, 1, 1000, 0.001, false}))["conditioned"],
      "already");
  EXPECT_EQ(body(FrfLoaded{"/f.csv", 2049, {"X", "Y"}}),
            R"({"lines":2049,"outputs":["X","Y"],"path":"/f.csv"})");
  EXPECT_EQ(body(FrfSaved{"/f.csv"}), R"({"path":"/f.csv"})");
  EXPECT_EQ(body(JobFailed{{protocol::ErrorCode::BadFile, "no"}}), "{}");
}

TEST(JobReplies, ACampaignsOptionalFieldsComeOnlyWhenThere) {
  CampaignDone done;
  done.out = "/c";
  done.iterations = 3;
  done.summary = "/c/summary.json";
  EXPECT_EQ(body(done),
            R"({"iterations":3,"out":"/c","result":"completed","summary":"/c/summary.json"})");
  done.result = CampaignResult::Diverged;
  done.reason = "grew";
  done.worst_rmse_rel = 0.25;
  done.levels = {{.level = 0.5, .table_runs = 2, .worst_rmse_rel = std::nullopt}};
  const std::string line = reply_line(json("c1"), done);
  EXPECT_EQ(line,
            R"({"error":{"code":"campaign_diverged","message":"grew"},"id":"c1","iterations":3,)"
            R"("levels":[{"level":0.5,"table_runs":2}],"ok":false,"out":"/c","reason":"grew",)"
            R"("result":"diverged","summary":"/c/summary.json","worst_rmse_rel":0.25})"
            "\n");
  const json summary = reply_summary(done);
  EXPECT_EQ(summary["ok"], false);
  EXPECT_EQ(summary["error"]["code"], "campaign_diverged");
  EXPECT_FALSE(summary.contains("id"));
}

TEST(JobReplies, AValveOffsetAsBefore) {
  ValveDone v;
  v.actuator = "T1_X1";
  v.seconds = 0.5;
  v.record.outcome = OpenLoopRecord::Outcome::Refused;
  v.record.offset = 0.25;
  EXPECT_EQ(body(v), R"({"actuator":"T1_X1","offset":0.25,"outcome":"refused","seconds":0.5})")
      << "a refused offset measured nothing";
  v.record.outcome = OpenLoopRecord::Outcome::Completed;
  v.record.max_internal_pressure_pa = 524288;
  v.reverse = v.record;
  v.reverse->max_internal_pressure_pa = 1048576;
  v.reverse->ended = OpenLoopRecord::Ended::ForceFight;
  v.verdict = {.displacement_change_m = 0.001953125,
               .pressure_change_pa = 524288,
               .drift_m = 0.0009765625,
               .drift_pa = 65536,
               .velocity_mps = 0.00390625,
               .moved = "extends",
               .polarity = "as commanded",
               .evidence = "load_pressure"};
  EXPECT_EQ(body(v),
            R"({"actuator":"T1_X1","displacement_change_mm":1.953125,"drift_mm":0.9765625,)"
            R"("drift_mpa":0.065536,"ended":"force_fight","evidence":"load_pressure",)"
            R"("max_internal_pressure_mpa":1.048576,"moved":"extends","offset":0.25,)"
            R"("outcome":"completed","polarity":"as commanded","pressure_change_mpa":0.524288,)"
            R"("seconds":0.5,"velocity_mm_s":3.90625})");
  v.reverse.reset();
  v.verdict.polarity.clear();
  const json once = reply_body(v);
  EXPECT_FALSE(once.contains("drift_mm") || once.contains("polarity") || once.contains("evidence"))
      << once.dump();
}

FaultRecord stroke_fault(const config::RigConfig& rig) {
  FaultRecord f;
  f.trip.code = FaultCode::StrokeLimit;
  f.trip.action = config::TripAction::Abort;
  f.trip.actuator = static_cast<std::int16_t>(rig.actuator_index("T1_X1"));
  f.trip.candidates = 1u << static_cast<unsigned>(f.trip.actuator);
  f.trip.value = 0.11;
  f.trip.limit = 0.1;
  f.tick = 5000;
  f.time_s = 5.0;
  f.null_tick = 5002;
  return f;
}

TEST(FaultDetailOf, IsTheStationsFaultJsonFieldForField) {
  const auto& rig = test::sim_rig();
  const FaultRecord f = stroke_fault(rig);
  EXPECT_EQ(protocol::encode(fault_detail_of(f, rig)), fault_json(f, rig));
  FaultRecord none;  // no actuator, no table: the nulls stay null
  EXPECT_EQ(protocol::encode(fault_detail_of(none, rig)), fault_json(none, rig));
}

TEST(FaultDetailOf, TheFaultEventKeepsTheActuatorsIndexWithItsNameBeside) {
  const auto& rig = test::sim_rig();
  const FaultRecord f = stroke_fault(rig);
  const json e = json::parse(protocol::event_line(fault_event_of(f, rig)));
  json expected = fault_json(f, rig);
  expected["actuator_name"] = "T1_X1";
  expected["actuator"] = f.trip.actuator;
  expected["event"] = "fault";
  EXPECT_EQ(e, expected);
}

TEST(LoopStatusOf, IsTheRtLayersTimingWithTheBackendsCost) {
  rt::LatencySnapshot s;
  s.ticks = 1000;
  s.missed = 2;
  s.consecutive_missed = 1;
  s.max_consecutive_missed = 2;
  s.wakeup = {.count = 1000, .min_ns = 1500, .avg_ns = 2250.5, .p99_ns = 9000, .max_ns = 12345};
  s.compute = {.count = 1000, .min_ns = 100, .avg_ns = 150.0, .p99_ns = 300, .max_ns = 400};
  hal::IoStats io;
  io.ioctls_per_tick = 4;
  io.last_us = 12.5;
  io.avg_us = 11.0;
  io.max_us = 40.25;
  json expected = rt::to_json(s, true);
  expected["io"] = {{"ioctls_per_tick", 4},
                    {"io_us", {{"last", 12.5}, {"avg", 11.0}, {"max", 40.25}}}};
  EXPECT_EQ(protocol::encode(loop_status_of(s, true, io)), expected);
}

TEST(IterationEvent, IsSummaryJsonsEntryWithTheJobAndTheLevel) {
  IterationEntry e;
  e.k = 2;
  e.table_runs = 5;
  e.rmse_abs_g = {0.01, 0.02};
  e.rmse_rel = {0.1, 0.2};
  e.rmse_abs_g_broadband = {0.011, 0.021};
  e.rmse_rel_broadband = {0.11, 0.21};
  e.peak_err_rel = {-0.05, 0.03};
  e.psa_share_outside_10pct = {0.0, 0.25};
  e.drive_scale = 0.9;
  e.probe = ProbeLine{{0.5, -0.25}, {{1.0, 2.0}, {3.0, -4.0}}};
  json line = to_json(e);  // as the campaign publishes it (daemon/jobs)
  line["job"] = "campaign";
  line["level"] = 0.5;
  const auto typed = protocol::decode<protocol::IterationEvent>(line);
  EXPECT_EQ(protocol::encode(typed), line) << "no field of summary.json's entry lost";
  EXPECT_EQ(typed.probe->impedance_diag[1], (std::array<double, 2>{3.0, -4.0}));
}

}  // namespace
}  // namespace shake::daemon::wire_conversions_test
