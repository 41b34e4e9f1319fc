// The replies of the job thread's commands: hydraulics, identify, play, iterate and campaign,
// reset, valve. They come when the job ends; a job that failed replies ok: false with its
// error code and, for play, campaign and valve, these fields beside the error.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daemon/protocol/wire_fields.hpp"

namespace shake::protocol {

/// `hydraulics on`, `low` and `off`.
struct HydraulicsReply {
  std::string hydraulics{};
  std::optional<double> supply_pressure_mpa{};
  std::optional<bool> already{};
  std::optional<std::string> cancelled{};

  bool operator==(const HydraulicsReply&) const = default;
  static constexpr const char* kTypeName = "HydraulicsReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = HydraulicsReply;
    return std::tuple{
        field("hydraulics", &R::hydraulics, Required, "high (on), low, or off"),
        field("supply_pressure_mpa", &R::supply_pressure_mpa, Optional,
              "on and low: the supply pressure reached, MPa"),
        field("already", &R::already, Optional, "true when it was there already"),
        field("cancelled", &R::cancelled, Optional,
              "off during a job: the job it cancelled (`hydraulics on` while pressurising)")};
  }
};

struct IdentifyReply {
  std::uint64_t lines = 0;
  std::vector<std::string> warnings{};
  std::optional<std::string> saved{};

  bool operator==(const IdentifyReply&) const = default;
  static constexpr const char* kTypeName = "IdentifyReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = IdentifyReply;
    return std::tuple{
        field("lines", &R::lines, Required, "the FRF's frequency lines"),
        field("warnings", &R::warnings, Required, "coherence warnings (advice, not errors)"),
        field("saved", &R::saved, Optional, "with save_frf: the file written")};
  }
};

struct PlayReply {
  std::string outcome{};
  std::int64_t samples = 0;
  std::optional<std::string> response{};

  bool operator==(const PlayReply&) const = default;
  static constexpr const char* kTypeName = "PlayReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = PlayReply;
    return std::tuple{
        field("outcome", &R::outcome, Required, "completed, stopped, aborted or fault"),
        field("samples", &R::samples, Required, "samples played"),
        field("response", &R::response, Optional,
              "the response CSV in data_dir, when a sample was played")};
  }
};

/// One level of `campaign --levels`.
struct CampaignLevel {
  double level = 1.0;
  int table_runs = 0;
  std::optional<double> worst_rmse_rel{};

  bool operator==(const CampaignLevel&) const = default;
  static constexpr const char* kTypeName = "CampaignLevel";
  static constexpr auto fields() {
    using enum Presence;
    using L = CampaignLevel;
    return std::tuple{
        field("level", &L::level, Required, "the fraction of the reference"),
        field("table_runs", &L::table_runs, Required, "table runs spent at this level"),
        field("worst_rmse_rel", &L::worst_rmse_rel, Optional,
              "the worst channel's rmse_rel of its last control run")};
  }
};

/// `campaign` and `iterate`; also beside the error of campaign_diverged, campaign_aborted and
/// campaign_fault.
struct CampaignReply {
  std::string result{};
  std::string out{};
  std::uint64_t iterations = 0;
  std::string summary{};
  std::optional<std::string> reason{};
  std::optional<double> worst_rmse_rel{};
  std::optional<std::vector<CampaignLevel>> levels{};

  bool operator==(const CampaignReply&) const = default;
  static constexpr const char* kTypeName = "CampaignReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = CampaignReply;
    return std::tuple{
        field("result", &R::result, Required, "completed, converged, diverged, aborted or fault"),
        field("out", &R::out, Required, "the campaign folder"),
        field("iterations", &R::iterations, Required, "control runs at full level, D0 included"),
        field("summary", &R::summary, Required, "the folder's summary.json"),
        field("reason", &R::reason, Optional, "why it ended, when it did not complete"),
        field("worst_rmse_rel", &R::worst_rmse_rel, Optional,
              "the worst channel's rmse_rel of the last control run"),
        field("levels", &R::levels, Optional, "with `levels`: each level")};
  }
};

struct ResetReply {
  std::string state{};
  std::string cleared{};

  bool operator==(const ResetReply&) const = default;
  static constexpr const char* kTypeName = "ResetReply";
  static constexpr auto fields() {
    using enum Presence;
    return std::tuple{field("state", &ResetReply::state, Required, "idle"),
                      field("cleared", &ResetReply::cleared, Required, "the fault cleared")};
  }
};

/// `valve`: what the offset and its reversal did (absent what a refused offset never measured).
struct ValveReply {
  std::string actuator{};
  double offset = 0;
  double seconds = 0;
  std::string outcome{};
  std::optional<double> displacement_change_mm{};
  std::optional<double> velocity_mm_s{};
  std::optional<double> pressure_change_mpa{};
  std::optional<double> drift_mm{};
  std::optional<double> drift_mpa{};
  std::optional<double> max_internal_pressure_mpa{};
  std::optional<std::string> moved{};
  std::optional<std::string> ended{};
  std::optional<std::string> polarity{};
  std::optional<std::string> evidence{};

  bool operator==(const ValveReply&) const = default;
  static constexpr const char* kTypeName = "ValveReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = ValveReply;
    return std::tuple{
        field("actuator", &R::actuator, Required, "the actuator"),
        field("offset", &R::offset, Required, "the valve command"),
        field("seconds", &R::seconds, Required, "both halves"),
        field("outcome", &R::outcome, Required,
              "completed, stopped, aborted, faulted, refused or unfinished"),
        field("displacement_change_mm", &R::displacement_change_mm, Optional,
              "the valve's doing: half the difference of the two halves, mm"),
        field("velocity_mm_s", &R::velocity_mm_s, Optional, "mm/s"),
        field("pressure_change_mpa", &R::pressure_change_mpa, Optional,
              "the load pressure's change, MPa"),
        field("drift_mm", &R::drift_mm, Optional,
              "with a reversal: half the sum, what moves at null, mm"),
        field("drift_mpa", &R::drift_mpa, Optional, "with a reversal: the same in MPa"),
        field("max_internal_pressure_mpa", &R::max_internal_pressure_mpa, Optional,
              "the force fight's largest, MPa"),
        field("moved", &R::moved, Optional, "extends, retracts or still"),
        field("ended", &R::ended, Optional,
              "time, or force_fight / load_pressure: faded out early half way to its trip"),
        field("polarity", &R::polarity, Optional,
              "as commanded, inverted or unclear (not for offset 0)"),
        field("evidence", &R::evidence, Optional, "load_pressure, displacement or none")};
  }
};

/// `friction`: one actuator's fit.
struct FrictionActuator {
  std::string actuator{};
  std::string dof{};
  double coulomb_n = 0;
  double viscous_nspm = 0;
  double residual_n = 0;

  bool operator==(const FrictionActuator&) const = default;
  static constexpr const char* kTypeName = "FrictionActuator";
  static constexpr auto fields() {
    using enum Presence;
    using A = FrictionActuator;
    return std::tuple{
        field("actuator", &A::actuator, Required, "the actuator"),
        field("dof", &A::dof, Required, "the triangle it was measured in (x, y or z)"),
        field("coulomb_n", &A::coulomb_n, Required, "its Coulomb friction, N"),
        field("viscous_nspm", &A::viscous_nspm, Required, "its viscous friction, N s/m"),
        field("residual_n", &A::residual_n, Required, "the fit's RMS residual, N")};
  }
};

/// `friction`: the actuators' friction and the feed-forward it gives.
struct FrictionReply {
  double coulomb_n = 0;
  double viscous_nspm = 0;
  std::vector<FrictionActuator> actuators{};
  std::string set{};

  bool operator==(const FrictionReply&) const = default;
  static constexpr const char* kTypeName = "FrictionReply";
  static constexpr auto fields() {
    using enum Presence;
    using R = FrictionReply;
    return std::tuple{
        field("coulomb_n", &R::coulomb_n, Required, "the median Coulomb friction, N"),
        field("viscous_nspm", &R::viscous_nspm, Required, "the median viscous friction, N s/m"),
        field("actuators", &R::actuators, Required, "each actuator a triangle moved"),
        field("set", &R::set, Required,
              "the `set` that feeds the median forward (servo.friction_compensation.coulomb_n)")};
  }
};

}  // namespace shake::protocol
