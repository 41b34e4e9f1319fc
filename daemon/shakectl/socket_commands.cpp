#include "daemon/shakectl/socket_commands.hpp"

#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "daemon/protocol/command_table.hpp"
#include "daemon/protocol/event_types.hpp"
#include "daemon/protocol/replies.hpp"
#include "daemon/protocol/requests.hpp"
#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/daemon_client.hpp"
#include "daemon/shakectl/interrupt_watch.hpp"
#include "daemon/shakectl/reply_views.hpp"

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

/// Commands whose reply comes when the table has done something: Ctrl-C must not leave it so.
bool moves_table(const std::string& cmd) {
  const auto* spec = protocol::find_command(cmd);
  return spec != nullptr && spec->execution == protocol::Execution::Job && spec->moves_table;
}

constexpr int kStopId = 2;
constexpr int kAbortId = 3;

/// The first Ctrl-C sends stop, any later one abort (after which a Ctrl-C ends shakectl).
bool send_interrupt(DaemonClient& client, InterruptWatch& watch, int interrupted) {
  const bool abort = interrupted >= 2;
  json r = abort ? protocol::to_json(protocol::Request{protocol::AbortRequest{}})
                 : protocol::to_json(protocol::Request{protocol::StopRequest{}});
  r["id"] = abort ? kAbortId : kStopId;
  if (abort) {
    std::fprintf(stderr,
                 "shakectl: Ctrl-C again: abort sent: the valves ramp to null now; waiting for "
                 "the reply (Ctrl-C once more leaves shakectl)\n");
    watch.release();
  } else {
    std::fprintf(stderr,
                 "shakectl: Ctrl-C: stop sent: the run ramps down and the table holds; waiting "
                 "for the reply (Ctrl-C again aborts)\n");
  }
  return client.send_line(r.dump());
}

/// A stop or abort that shakectl sent and the daemon refused: say so (the job goes on).
void report_refused_interrupt(const std::string& line) {
  const json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !protocol::is_reply(j)) return;
  try {
    const auto envelope = protocol::decode<protocol::ReplyEnvelope>(j);
    if (envelope.id != json(kStopId) && envelope.id != json(kAbortId)) return;
    if (!envelope.ok) {
      std::fprintf(stderr, "shakectl: the daemon refused the %s: %s\n",
                   envelope.id == json(kStopId) ? "stop" : "abort",
                   envelope.error ? envelope.error->message.c_str() : "no reason given");
    }
  } catch (const protocol::WireError&) {
  }
}

double worst_of(const std::vector<double>& values) {
  double w = 0;
  for (double v : values) w = std::max(w, v);
  return w;
}

/// A progress line on stderr (a terminal): stage and a bar of the run's fraction.
void draw_progress(const protocol::ProgressEvent& e) {
  const double f = std::clamp(e.fraction, 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(f * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, ' ');
  std::fprintf(stderr, "\r%-14s [%s] %3d %%", e.stage.c_str(), bar.c_str(),
               static_cast<int>(100 * f));
  std::fflush(stderr);
}

/// How a long job's progress shows: a bar on a terminal (stderr), else a plain line per run and
/// per iteration on stdout (a log or a pipe sees progress through a 35-minute campaign).
enum class Progress : std::uint8_t { None, Bar, Lines };

void show_event(const std::string& kind, const json& j, Progress progress) {
  using protocol::decode;
  using protocol::IterationEvent;
  if (progress == Progress::Bar && kind == protocol::ProgressEvent::kEvent) {
    draw_progress(decode<protocol::ProgressEvent>(j));
  } else if (progress == Progress::Bar && kind == IterationEvent::kEvent) {
    const auto it = decode<IterationEvent>(j);
    std::fprintf(stderr, "\riteration %d: %d table runs, worst relative RMSE %.1f %%%20s\n", it.k,
                 it.table_runs, 100 * worst_of(it.rmse_rel), "");
  } else if (progress == Progress::Lines && kind == protocol::RunEvent::kEvent) {
    const auto run = decode<protocol::RunEvent>(j);
    std::printf("run: %s %d\n", run.kind.c_str(), run.k);
    std::fflush(stdout);
  } else if (progress == Progress::Lines && kind == IterationEvent::kEvent) {
    const auto it = decode<IterationEvent>(j);
    std::printf("iteration %d: %d table runs, worst relative RMSE %.1f %%\n", it.k, it.table_runs,
                100 * worst_of(it.rmse_rel));
    std::fflush(stdout);
  }
}

/// Prints events of a subscribed connection; true when `line` was the reply to `id`.
bool show_line(const std::string& line, int id, Progress progress, json& reply) {
  json j = json::parse(line, nullptr, false);
  if (j.is_discarded()) return false;
  if (protocol::is_reply(j)) {
    // Another reply on this connection is the subscription's (id 0); an error without an id
    // is the daemon's answer to the connection itself (too_many_connections, a bad line).
    const auto envelope = protocol::decode<protocol::ReplyEnvelope>(j);
    if (envelope.id != json(id) && !(envelope.id.is_null() && !envelope.ok)) return false;
    reply = j;
    return true;
  }
  const auto kind = protocol::event_name(j);
  if (!kind) return false;
  try {
    show_event(*kind, j, progress);
  } catch (const protocol::WireError& e) {
    // Progress is a display: the job goes on, and its reply says how it ended.
    std::fprintf(stderr, "\nshakectl: a '%s' event this shakectl cannot read: %s\n", kind->c_str(),
                 e.what());
  }
  return false;
}

/// The reply, human-readable or as the line it came; the exit status.
int finish(const std::string& cmd, const GlobalOptions& o, const json& reply,
           const std::string& raw) {
  const auto envelope = protocol::decode<protocol::ReplyEnvelope>(reply);
  if (o.json) {
    std::printf("%s\n", raw.c_str());
  } else if (envelope.ok) {
    print_reply(cmd, reply);
  } else {
    print_error_reply(reply, envelope.error.value_or(protocol::ErrorDetail{"error", ""}));
  }
  return envelope.ok ? kExitOk : kExitFailure;
}

/// A reply or stream line that does not fit this shakectl's types.
int unreadable(const std::string& cmd, const protocol::WireError& e) {
  std::fprintf(stderr,
               "shakectl: the daemon's '%s' reply does not fit this shakectl: %s (shakectl "
               "--json shows the line)\n",
               cmd.c_str(), e.what());
  return kExitFailure;
}

/// A sample line: the rig time and the values (non-finite ones came as null).
void print_sample(const protocol::SampleEvent& s) {
  std::printf("%.3f", s.t_s);
  for (const auto& v : s.values) std::printf(" %.6g", v.value_or(std::nan("")));
  std::printf("\n");
}

/// subscribe and monitor: the reply, then lines until the stream ends or the daemon goes.
int stream(DaemonClient& client, const std::string& cmd, const GlobalOptions& o) {
  bool replied = false;
  while (auto line = client.read_line()) {
    const json j = json::parse(*line, nullptr, false);
    const auto kind = protocol::event_name(j);
    try {
      std::optional<protocol::ReplyEnvelope> reply;
      if (!replied && protocol::is_reply(j)) reply = protocol::decode<protocol::ReplyEnvelope>(j);
      if (o.json) {
        std::printf("%s\n", line->c_str());
      } else if (reply && !reply->ok) {
        print_error_reply(j, reply->error.value_or(protocol::ErrorDetail{"error", ""}));
      } else if (reply) {
        print_reply(cmd, j);
      } else if (kind == protocol::SampleEvent::kEvent) {
        print_sample(protocol::decode<protocol::SampleEvent>(j));
      } else {
        std::printf("%s\n", line->c_str());
      }
      std::fflush(stdout);
      if (reply) {
        replied = true;
        if (!reply->ok) return kExitFailure;
      }
    } catch (const protocol::WireError& e) {
      return unreadable(cmd, e);
    }
    if (kind == protocol::MonitorEndEvent::kEvent) return kExitOk;
  }
  return replied && cmd == "subscribe" ? kExitOk : kExitNoDaemon;
}

/// The connection ended (or a send failed) before the reply: a refusal the daemon sent before
/// closing (too_many_connections) is still in the socket's buffer; say it rather than a reset.
int closed_before_reply(DaemonClient& client, const std::string& cmd, const GlobalOptions& o) {
  while (const auto line = client.read_line()) {
    const json j = json::parse(*line, nullptr, false);
    if (j.is_discarded() || !protocol::is_reply(j)) continue;
    const auto envelope = protocol::decode<protocol::ReplyEnvelope>(j);
    if (envelope.id.is_null() && !envelope.ok) return finish(cmd, o, j, *line);
  }
  std::fprintf(stderr, "shakectl: the daemon closed the connection before replying\n");
  return kExitNoDaemon;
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
    if (!client.send_line(request.dump())) return closed_before_reply(client, cmd, o);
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
    json subscribe = protocol::to_json(protocol::Request{protocol::SubscribeRequest{}});
    subscribe["id"] = 0;
    if (!client.send_line(subscribe.dump())) return closed_before_reply(client, cmd, o);
  }
  if (!client.send_line(request.dump())) return closed_before_reply(client, cmd, o);
  std::optional<InterruptWatch> interrupts;
  if (moves_table(cmd)) interrupts.emplace();
  int interrupted = 0;
  json reply;
  try {
    for (;;) {
      if (interrupts && !client.wait_for_line_or(interrupts->fd())) {
        const int n = interrupts->take();
        if (n == 0) continue;
        if (bar) std::fprintf(stderr, "\n");
        if (o.detach) {
          std::fprintf(stderr,
                       "shakectl: Ctrl-C: detached (--detach); the %s goes on in the daemon: "
                       "shakectl stop or abort ends it\n",
                       cmd.c_str());
          return kExitDetached;
        }
        interrupted += n;
        if (!send_interrupt(client, *interrupts, interrupted)) return kExitNoDaemon;
        continue;
      }
      const auto line = client.read_line();
      if (!line) break;
      if (interrupted > 0) report_refused_interrupt(*line);
      if (show_line(*line, kId, progress, reply)) {
        if (bar) std::fprintf(stderr, "\n");
        return finish(cmd, o, reply, *line);
      }
    }
  } catch (const protocol::WireError& e) {
    return unreadable(cmd, e);
  }
  return closed_before_reply(client, cmd, o);
}

}  // namespace shake::daemon::shakectl
