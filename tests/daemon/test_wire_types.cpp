// The replies' and events' types (daemon/protocol): each survives to_json then from_json
// whole, a reader refuses a line without a required field or with a field of the wrong type
// and names it, and the names on the wire are the ones operators' scripts read.
#include <gtest/gtest.h>

#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include "daemon/protocol/event_types.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/protocol/reply_envelope.hpp"
#include "daemon/protocol/reply_types.hpp"

namespace shake::protocol::wire_types_test {
namespace {

using wire_detail::is_array_v;
using wire_detail::is_optional_v;
using wire_detail::is_vector_v;

/// Every member a value of its own (n counts up), optionals set, lists of two: a round trip
/// that drops or mixes up any member shows.
template <class M>
void fill(M& m, int& n) {
  if constexpr (Described<M>) {
    std::apply([&](const auto&... f) { (fill(m.*(f.member), n), ...); }, M::fields());
  } else if constexpr (is_optional_v<M>) {
    typename M::value_type v{};
    fill(v, n);
    m = v;
  } else if constexpr (is_vector_v<M>) {
    m.resize(2);
    for (auto& e : m) fill(e, n);
  } else if constexpr (is_array_v<M>) {
    for (auto& e : m) fill(e, n);
  } else if constexpr (std::is_same_v<M, json>) {
    m = json{{"k", n++}};
  } else if constexpr (std::is_same_v<M, std::string>) {
    m = "s" + std::to_string(n++);
  } else if constexpr (std::is_same_v<M, bool>) {
    m = !m;
  } else if constexpr (std::is_integral_v<M>) {
    m = static_cast<M>(n++);
  } else {
    m = n++ + 0.5;
  }
}

template <class T>
T filled() {
  T v{};
  int n = 1;
  fill(v, n);
  return v;
}

template <class T>
std::string names_of() {
  std::string out;
  std::apply(
      [&](const auto&... f) { ((out += (out.empty() ? "" : ",") + std::string(f.name)), ...); },
      T::fields());
  return out;
}

/// How a field of a value with nothing set goes on the wire.
void expect_unset(const json& j, const char* name, Presence presence) {
  EXPECT_EQ(j.contains(name), presence != Presence::Optional) << name;
  if (presence == Presence::Nullable) {
    EXPECT_TRUE(j[name].is_null()) << name;
  }
}

template <class T>
class WireType : public ::testing::Test {};

using AllTypes =
    ::testing::Types<ReplyEnvelope, ErrorDetail, StatusReply, RunPosition, LoopStatus, LatencyUs,
                     IoStatus, IoTimes, SampleCounts, CurrentReference, CurrentFrf, CurrentDrive,
                     FaultDetail, SubscribeReply, MonitorReply, HydraulicsReply, SetReply,
                     IdentifyReply, PlayReply, CampaignReply, CampaignLevel, StopReply, AbortReply,
                     ResetReply, SaveFrfReply, LoadFrfReply, LoadReferenceReply, ValveReply,
                     StateEvent, FaultEvent, WarningEvent, ProgressEvent, RunEvent, IterationEvent,
                     IterationProbe, JobEvent, SampleEvent, GapEvent, MonitorEndEvent>;
TYPED_TEST_SUITE(WireType, AllTypes);

TYPED_TEST(WireType, ToJsonThenFromJsonGivesTheSameValue) {
  const TypeParam v = filled<TypeParam>();
  const json j = v;
  EXPECT_EQ(decode<TypeParam>(j), v) << j.dump();
  EXPECT_EQ(json(decode<TypeParam>(j)), j);
  // Nothing set: nullable fields go as null, optional ones not at all, and come back so.
  const TypeParam empty{};
  const json e = empty;
  EXPECT_EQ(decode<TypeParam>(e), empty) << e.dump();
  std::apply([&](const auto&... f) { (expect_unset(e, f.name, f.presence), ...); },
             TypeParam::fields());
}

TYPED_TEST(WireType, AMissingRequiredFieldIsAnErrorNamingIt) {
  const json full = filled<TypeParam>();
  std::apply(
      [&](const auto&... f) {
        const auto check = [&](const char* name, Presence presence) {
          json j = full;
          j.erase(name);
          if (presence != Presence::Required) {
            EXPECT_NO_THROW(decode<TypeParam>(j)) << name << " may be absent";
            return;
          }
          try {
            decode<TypeParam>(j);
            ADD_FAILURE() << "no error without " << name;
          } catch (const WireError& e) {
            EXPECT_EQ(e.path(), name);
            EXPECT_EQ(std::string(e.what()), std::string("missing field '") + name + "'");
          }
        };
        (check(f.name, f.presence), ...);
      },
      TypeParam::fields());
}

TYPED_TEST(WireType, AFieldOfTheWrongTypeIsAnErrorNamingIt) {
  const json full = filled<TypeParam>();
  std::apply(
      [&](const auto&... f) {
        const auto check = [&](const char* name, bool any_json) {
          if (any_json) return;  // a JSON member takes anything
          json j = full;
          j[name] = json{{"not", "this"}};
          try {
            decode<TypeParam>(j);
            ADD_FAILURE() << name << " took an object of another type";
          } catch (const WireError& e) {
            EXPECT_EQ(e.path().rfind(name, 0), 0u) << e.what();
          }
        };
        (check(f.name,
               std::is_same_v<std::remove_cvref_t<decltype(std::declval<TypeParam&>().*(f.member))>,
                              json>),
         ...);
      },
      TypeParam::fields());
}

TEST(WireTypes, ANestedFieldIsNamedByItsPath) {
  json status = filled<StatusReply>();
  status["loop"]["wakeup_us"].erase("max");
  try {
    decode<StatusReply>(status);
    ADD_FAILURE();
  } catch (const WireError& e) {
    EXPECT_STREQ(e.what(), "missing field 'loop.wakeup_us.max'");
  }
  json campaign = filled<CampaignReply>();
  campaign["levels"][1]["table_runs"] = "three";
  try {
    decode<CampaignReply>(campaign);
    ADD_FAILURE();
  } catch (const WireError& e) {
    EXPECT_STREQ(e.what(), "field 'levels[1].table_runs': expected an integer, got string");
  }
}

TEST(WireTypes, IntegersAreCheckedBeforeTheyAreNarrowed) {
  json run = json{{"id", 4294967296LL}, {"index", 3}};
  EXPECT_THROW(decode<RunPosition>(run), WireError) << "over a uint32";
  run["id"] = -1;
  EXPECT_THROW(decode<RunPosition>(run), WireError);
  run["id"] = 2.5;
  EXPECT_THROW(decode<RunPosition>(run), WireError);
  run["id"] = 7;
  EXPECT_EQ(decode<RunPosition>(run).id, 7u);
}

TEST(WireTypes, AReaderKeepsTheDefaultOfAnAlwaysFieldAndIgnoresWhatItDoesNotKnow) {
  json it = filled<IterationEvent>();
  it.erase("drive_scale");
  it["added_by_a_newer_daemon"] = 1;
  EXPECT_EQ(decode<IterationEvent>(it).drive_scale, 1.0);
  json nullable = filled<StatusReply>();
  nullable.erase("job");  // a missing nullable field reads as null
  EXPECT_FALSE(decode<StatusReply>(nullable).job.has_value());
}

/// The names on the wire, as the daemon wrote them before they had types. Operators' scripts
/// read them: a field may be added, never renamed or dropped.
template <class T>
void expect_names(const std::string& expected) {
  std::set<std::string> have;
  std::apply([&](const auto&... f) { (have.insert(f.name), ...); }, T::fields());
  std::istringstream in(expected);
  std::string name;
  while (std::getline(in, name, ',')) {
    EXPECT_TRUE(have.count(name)) << T::kTypeName << " lost '" << name << "': " << names_of<T>();
  }
}

TEST(WireTypes, TheNamesOnTheWireStayTheNamesScriptsRead) {
  expect_names<ReplyEnvelope>("id,ok,error");
  expect_names<ErrorDetail>("code,message");
  expect_names<StatusReply>(
      "state,hydraulics,job,file_job,fault,fault_detail,warnings,last_warning,supply_stage,"
      "servo_mode,rig,virtual_time,tick,time_s,supply_pressure_mpa,run,loop,backend_error,"
      "samples,reference,frf,drive,last_job");
  expect_names<RunPosition>("id,index");
  expect_names<LoopStatus>(
      "ticks,missed,consecutive_missed,max_consecutive_missed,wakeup_us,compute_us,fault,io");
  expect_names<LatencyUs>("min,avg,p99,max");
  expect_names<IoStatus>("ioctls_per_tick,io_us");
  expect_names<IoTimes>("last,avg,max");
  expect_names<SampleCounts>("records,gaps");
  expect_names<CurrentReference>("source,samples,duration_s");
  expect_names<CurrentFrf>("source,lines");
  expect_names<CurrentDrive>("source");
  const std::string fault_facts =
      "fault,action,evidence,sensor,candidates,table,dof,value,limit,tick,time_s,null_ms,"
      "rest_ms,escalated_by,cause_present";
  expect_names<FaultDetail>(fault_facts + ",actuator");
  expect_names<SubscribeReply>("subscribed,state");
  expect_names<MonitorReply>("signals,rate_hz,decimation");
  expect_names<HydraulicsReply>("hydraulics,supply_pressure_mpa,already,cancelled");
  expect_names<SetReply>("path,value,old,applies");
  expect_names<IdentifyReply>("lines,warnings,saved");
  expect_names<PlayReply>("outcome,samples,response");
  expect_names<CampaignReply>("result,out,iterations,summary,reason,worst_rmse_rel,levels");
  expect_names<CampaignLevel>("level,table_runs,worst_rmse_rel");
  expect_names<StopReply>("stopping");
  expect_names<AbortReply>("aborted");
  expect_names<ResetReply>("state,cleared");
  expect_names<SaveFrfReply>("path");
  expect_names<LoadFrfReply>("path,lines,outputs");
  expect_names<LoadReferenceReply>("source,channels,samples,fs_hz,duration_s,conditioned");
  expect_names<ValveReply>(
      "actuator,offset,seconds,outcome,displacement_change_mm,velocity_mm_s,pressure_change_mpa,"
      "drift_mm,drift_mpa,max_internal_pressure_mpa,moved,ended,polarity,evidence");
  expect_names<StateEvent>("state");
  expect_names<FaultEvent>(fault_facts + ",actuator,actuator_name");
  expect_names<WarningEvent>(fault_facts + ",actuator");
  expect_names<ProgressEvent>("job,stage,fraction");
  expect_names<RunEvent>("job,kind,k");
  // summary.json's entry (daemon/jobs/campaign_summary.cpp), with the job and the level.
  expect_names<IterationEvent>(
      "job,k,table_runs,rmse_abs_g,rmse_rel,rmse_abs_g_broadband,rmse_rel_broadband,"
      "peak_err_rel,psa_share_outside_10pct,drive_scale,probe,level");
  expect_names<IterationProbe>("alpha,impedance_diag");
  expect_names<JobEvent>("job,reply");
  expect_names<SampleEvent>("tick,t_s,values");
  expect_names<GapEvent>("from_tick,ticks,samples,ring,client");
  expect_names<MonitorEndEvent>("samples,lost,lost_ring,lost_client,gaps,reason");
}

TEST(WireTypes, TheEventNamesStayTheNamesScriptsRead) {
  std::string names;
  std::apply([&](auto... e) { ((names += std::string(decltype(e)::kEvent) + ","), ...); },
             EventTypes{});
  EXPECT_EQ(names, "state,fault,warning,progress,run,iteration,job,sample,gap,monitor_end,");
}

TEST(WireTypes, ALineIsItsTypeWithTheEnvelope) {
  const std::string ok = reply_ok(json(3), SetReply{"servo.valve_limit", 0.8, 0.9, "now"});
  EXPECT_EQ(ok,
            R"({"applies":"now","id":3,"ok":true,"old":0.9,"path":"servo.valve_limit","value":0.8})"
            "\n");
  const std::string failed = reply_error(json("a"), {ErrorCode::CampaignDiverged, "grew"},
                                         CampaignReply{.result = "diverged", .out = "/c"});
  const json f = json::parse(failed);
  EXPECT_EQ(decode<ReplyEnvelope>(f).error, (ErrorDetail{"campaign_diverged", "grew"}));
  EXPECT_EQ(decode<CampaignReply>(f).out, "/c");
  EXPECT_FALSE(f.contains("levels")) << "absent, as before";
  EXPECT_EQ(event_line(StateEvent{"armed"}), "{\"event\":\"state\",\"state\":\"armed\"}\n");
  const json end = json::parse(event_line(MonitorEndEvent{.reason = "duration"}));
  EXPECT_EQ(event_name(end), "monitor_end");
  EXPECT_FALSE(is_reply(end));
}

}  // namespace
}  // namespace shake::protocol::wire_types_test
