#include "daemon/shakectl/socket_commands.hpp"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "control/io/text_file.hpp"

#include "daemon/protocol/command_table.hpp"
#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/daemon_client.hpp"
#include "daemon/shakectl/number_format.hpp"

namespace shake::daemon::shakectl {
namespace {

using nlohmann::json;

/// Commands that play table runs: a progress bar while they run (on a terminal).
bool runs_long(const std::string& cmd) {
  const auto* spec = protocol::find_command(cmd);
  return spec != nullptr && spec->execution == protocol::Execution::Job && spec->moves_table &&
         spec->id != protocol::Command::Hydraulics && spec->id != protocol::Command::Reset &&
         spec->id != protocol::Command::Valve;
}

std::string scalar(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

double worst(const json& values) {
  double w = 0;
  for (const auto& v : values) w = std::max(w, v.get<double>());
  return w;
}

void print_status(const json& r) {
  std::printf("state:       %s\n", r["state"].get<std::string>().c_str());
  std::printf("hydraulics:  %s (supply %.2f MPa)\n", r["hydraulics"].get<std::string>().c_str(),
              r["supply_pressure_mpa"].get<double>());
  std::printf("servo:       %s\n", r["servo_mode"].get<std::string>().c_str());
  std::printf("job:         %s\n", r["job"].is_null() ? "none" : scalar(r["job"]).c_str());
  if (!r["fault"].is_null()) std::printf("fault:       %s\n", scalar(r["fault"]).c_str());
  if (!r["run"].is_null()) {
    std::printf("run:         %s at sample %s\n", scalar(r["run"]["id"]).c_str(),
                scalar(r["run"]["index"]).c_str());
  }
  std::printf("rig time:    %.3f s (tick %s)%s\n", r["time_s"].get<double>(),
              scalar(r["tick"]).c_str(), r["virtual_time"].get<bool>() ? ", virtual time" : "");
  const auto& loop = r["loop"];
  std::printf("servo loop:  %s ticks, %s missed, wake-up max %.1f us\n",
              scalar(loop["ticks"]).c_str(), scalar(loop["missed"]).c_str(),
              loop["wakeup_us"]["max"].get<double>());
  // What is loaded, in words (not the reply's JSON): its source and size.
  const auto loaded = [&](const char* k) -> std::string {
    const json& v = r[k];
    if (!v.is_object()) return "none";
    std::string out = human(v.value("source", json("?")));
    if (v.contains("samples")) {
      char size[96];
      std::snprintf(size, sizeof size, ", %s samples (%.3f s)", human(v["samples"]).c_str(),
                    v.value("duration_s", 0.0));
      out += size;
    }
    if (v.contains("lines")) out += ", " + human(v["lines"]) + " lines";
    return out;
  };
  for (const char* k : {"reference", "frf", "drive"}) {
    std::printf("%-12s %s\n", (std::string(k) + ":").c_str(), loaded(k).c_str());
  }
}

/// The identification's coherence warnings, one a line (they are advice, not errors).
void print_warnings(const json& warnings) {
  if (!warnings.is_array()) return;
  for (const auto& w : warnings) {
    std::printf("coherence warning: %s\n", scalar(w).c_str());
  }
}

/// The campaign folder's identification warnings (summary.json, readable by the operator).
json campaign_warnings(const json& r) {
  if (!r.contains("out") || !r["out"].is_string()) return json();
  try {
    const json s = json::parse(control::read_text_file(
        (std::filesystem::path(r["out"].get<std::string>()) / "summary.json").string()));
    return s.value("identification_warnings", json());
  } catch (const std::exception&) {
    return json();  // the reply itself said what happened; the summary is an extra
  }
}

/// "3 iterations after D0": the reply's `iterations` counts control runs, D0 included.
std::string iteration_count(const json& r) {
  const long runs = r.value("iterations", 0L);
  const long after = std::max(0L, runs - 1);
  return std::to_string(after) + (after == 1 ? " iteration" : " iterations") + " after D0";
}

/// "valve T1_X1 +0.02 for 0.5 s: completed; extends 3.2 mm (6.4 mm/s), ..., polarity as commanded"
void print_valve(const json& r) {
  std::printf("valve %s %+g for %g s: %s", scalar(r["actuator"]).c_str(), r.value("offset", 0.0),
              r.value("seconds", 0.0), scalar(r["outcome"]).c_str());
  if (r.contains("moved")) {
    std::printf("; %s %+.2f mm (%+.2f mm/s), load pressure %+.2f MPa, force fight up to %.2f MPa",
                scalar(r["moved"]).c_str(), r.value("displacement_change_mm", 0.0),
                r.value("velocity_mm_s", 0.0), r.value("pressure_change_mpa", 0.0),
                r.value("max_internal_pressure_mpa", 0.0));
    if (r.contains("drift_mm")) {
      std::printf(", drift %+.2f mm %+.2f MPa", r.value("drift_mm", 0.0), r.value("drift_mpa", 0.0));
    }
  }
  if (r.contains("polarity")) {
    std::printf(", polarity %s (%s)", scalar(r["polarity"]).c_str(),
                r.value("evidence", std::string("none")) == "none"
                    ? "no response: stuck, unpowered or unconnected valve, or too small an offset"
                    : ("from the " + scalar(r["evidence"])).c_str());
  }
  if (r.value("ended", std::string("time")) != "time") {
    std::printf(" (ended early: %s half way to its trip)", scalar(r["ended"]).c_str());
  }
  std::printf("\n");
}

void print_human(const std::string& cmd, const json& r) {
  if (cmd == "status") return print_status(r);
  if (cmd == "valve") return print_valve(r);
  if (cmd == "campaign" || cmd == "iterate") {
    print_warnings(campaign_warnings(r));
    std::printf("%s %s: %s in %s", cmd.c_str(), r["result"].get<std::string>().c_str(),
                iteration_count(r).c_str(), r["out"].get<std::string>().c_str());
    if (r.contains("worst_rmse_rel")) {
      std::printf(" (worst relative RMSE %.1f %%)", 100 * r["worst_rmse_rel"].get<double>());
    }
    std::printf("\n");
    // campaign --levels: the table runs each level spent, and where it ended.
    for (const auto& l : r.value("levels", json::array())) {
      std::printf("  level %g: %d table runs", l.value("level", 1.0), l.value("table_runs", 0));
      if (l.contains("worst_rmse_rel")) {
        std::printf(", worst relative RMSE %.1f %%", 100 * l["worst_rmse_rel"].get<double>());
      }
      std::printf("\n");
    }
    return;
  }
  if (cmd == "identify") {
    std::printf("identify: ok, %s lines", scalar(r["lines"]).c_str());
    if (r.contains("saved")) std::printf(", saved to %s", scalar(r["saved"]).c_str());
    std::printf("\n");
    print_warnings(r.value("warnings", json()));
    return;
  }
  std::printf("%s: ok", cmd.c_str());
  for (auto it = r.begin(); it != r.end(); ++it) {
    if (it.key() == "id" || it.key() == "ok") continue;
    std::printf("  %s=%s", it.key().c_str(), human(it.value()).c_str());
  }
  std::printf("\n");
}

void print_error(const json& r) {
  const auto& e = r["error"];
  std::fprintf(stderr, "shakectl: %s: %s\n", e.value("code", "error").c_str(),
               e.value("message", "").c_str());
  if (r.contains("out")) {
    print_warnings(campaign_warnings(r));
    std::fprintf(stderr, "campaign folder: %s\n", scalar(r["out"]).c_str());
  }
}

/// A progress line on stderr (a terminal): stage and a bar of the run's fraction.
void draw_progress(const json& e) {
  const double f = std::clamp(e.value("fraction", 0.0), 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(f * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, ' ');
  std::fprintf(stderr, "\r%-14s [%s] %3d %%", e.value("stage", "").c_str(), bar.c_str(),
               static_cast<int>(100 * f));
  std::fflush(stderr);
}

/// How a long job's progress shows: a bar on a terminal (stderr), else a plain line per run and
/// per iteration on stdout (a log or a pipe sees progress through a 35-minute campaign).
enum class Progress : std::uint8_t { None, Bar, Lines };

/// Prints events of a subscribed connection; true when `line` was the reply to `id`.
bool show_line(const std::string& line, int id, Progress progress, json& reply) {
  json j = json::parse(line, nullptr, false);
  if (j.is_discarded()) return false;
  if (j.contains("ok") && j.value("id", json()) == json(id)) {
    reply = j;
    return true;
  }
  if (!j.contains("event")) return false;
  const std::string kind = j["event"];
  if (progress == Progress::Bar && kind == "progress") {
    draw_progress(j);
  } else if (progress == Progress::Bar && kind == "iteration") {
    std::fprintf(stderr, "\riteration %d: %d table runs, worst relative RMSE %.1f %%%20s\n",
                 j["k"].get<int>(), j["table_runs"].get<int>(), 100 * worst(j["rmse_rel"]), "");
  } else if (progress == Progress::Lines && kind == "run") {
    std::printf("run: %s %s\n", scalar(j.value("kind", json("?"))).c_str(),
                scalar(j.value("k", json("?"))).c_str());
    std::fflush(stdout);
  } else if (progress == Progress::Lines && kind == "iteration") {
    std::printf("iteration %d: %d table runs, worst relative RMSE %.1f %%\n", j["k"].get<int>(),
                j["table_runs"].get<int>(), 100 * worst(j["rmse_rel"]));
    std::fflush(stdout);
  }
  return false;
}

int finish(const std::string& cmd, const GlobalOptions& o, const json& reply,
           const std::string& raw) {
  if (o.json) {
    std::printf("%s\n", raw.c_str());
  } else if (reply.value("ok", false)) {
    print_human(cmd, reply);
  } else {
    print_error(reply);
  }
  return reply.value("ok", false) ? kExitOk : kExitFailure;
}

/// subscribe and monitor: the reply, then lines until the stream ends or the daemon goes.
int stream(DaemonClient& client, const std::string& cmd, const GlobalOptions& o) {
  bool replied = false;
  while (auto line = client.read_line()) {
    json j = json::parse(*line, nullptr, false);
    if (o.json) {
      std::printf("%s\n", line->c_str());
    } else if (!replied && j.contains("ok")) {
      if (!j.value("ok", false)) {
        print_error(j);
        return kExitFailure;
      }
      print_human(cmd, j);
    } else if (j.value("event", "") == "sample") {
      std::printf("%.3f", j["t_s"].get<double>());
      for (const auto& v : j["values"]) std::printf(" %.6g", v.get<double>());
      std::printf("\n");
    } else {
      std::printf("%s\n", line->c_str());
    }
    std::fflush(stdout);
    if (!replied && j.contains("ok")) {
      replied = true;
      if (!j.value("ok", false)) return kExitFailure;
    }
    if (j.value("event", "") == "monitor_end") return kExitOk;
  }
  return replied && cmd == "subscribe" ? kExitOk : kExitNoDaemon;
}

}  // namespace

int run_socket_command(const GlobalOptions& o, json request) {
  const std::string cmd = request.at("cmd").get<std::string>();
  DaemonClient client;
  if (auto error = client.connect(o.socket)) {
    std::fprintf(stderr, "shakectl: %s\n", error->c_str());
    return kExitNoDaemon;
  }
  constexpr int kId = 1;
  request["id"] = kId;
  if (cmd == "subscribe" || cmd == "monitor") {
    if (!client.send_line(request.dump())) return kExitNoDaemon;
    return stream(client, cmd, o);
  }
  Progress progress = Progress::None;
  if (runs_long(cmd) && isatty(STDERR_FILENO) == 1) {
    progress = Progress::Bar;
  } else if (runs_long(cmd) && !o.json) {
    progress = Progress::Lines;  // --json prints the reply line alone, for scripts
  }
  const bool bar = progress == Progress::Bar;
  if (progress != Progress::None) {
    // Progress comes as events: subscribe this connection first (its reply has id 0).
    if (!client.send_line(json{{"id", 0}, {"cmd", "subscribe"}}.dump())) return kExitNoDaemon;
  }
  if (!client.send_line(request.dump())) return kExitNoDaemon;
  json reply;
  while (auto line = client.read_line()) {
    if (show_line(*line, kId, progress, reply)) {
      if (bar) std::fprintf(stderr, "\n");
      return finish(cmd, o, reply, *line);
    }
  }
  std::fprintf(stderr, "shakectl: the daemon closed the connection before replying\n");
  return kExitNoDaemon;
}

}  // namespace shake::daemon::shakectl
