// `shakectl commission --config FILE --record FILE [--steps S,...]`: walks the commissioning
// checklist (docs/commissioning.md) on the rig and records each step's result, with what it
// saw, in a commissioning file. Steps the program can judge (the preflight, the probe and the
// boards' calibration, the valves' polarity at the low stage) it judges; steps a person must
// do (press an e-stop, pull a wire, watch a relay, move a sensor) it asks for on the terminal
// and then checks what the daemon shows where it can (the e-stop latched, a reset refused while
// the chain is open). The record is rewritten after every step, so an interrupted session
// keeps what was done.
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "config/load.hpp"
#include "control/io/atomic_write.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/daemon_client.hpp"
#include "daemon/shakectl/run_program.hpp"

namespace shake::daemon::shakectl {
namespace commission_verbs {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kUsage =
    "usage: shakectl commission --config FILE --record FILE [--steps S,...] [--socket PATH]\n"
    "                           [--shaketabled PATH] [--offset X] [--seconds S]\n"
    "  walks the commissioning checklist (docs/commissioning.md) and records each step's\n"
    "  result and evidence in the JSON file FILE (rewritten after each step). Steps, in order\n"
    "  (default: all):\n"
    "    preflight    shaketabled --preflight: real-time kernel, CPU, memory lock, latency\n"
    "    probe        shaketabled --probe (the daemon stopped): every board, channel and the\n"
    "                 calibration of each subdevice; fails on a board left uncalibrated\n"
    "    loopback     shaketabled --loopback (the daemon stopped, the pump off): each output\n"
    "                 of backend.comedi.loopback written at test volts and read back\n"
    "    estop        press an e-stop button: the daemon must latch estop; release: reset\n"
    "    cut-wire     pull the e-stop chain's wire: estop latched, reset refused until closed\n"
    "    heartbeat    stop the servo loop: the watchdog relay must drop (you watch it)\n"
    "    sensors      one reading of every sensor; you check signs and scales by hand\n"
    "    polarity     hydraulics low, `valve` on each actuator at --offset (0.02) for\n"
    "                 --seconds (0.5), hydraulics off\n"
    "    closed-loop  closed loop at low gain, as the checklist says (you judge it)\n"
    "  Questions are answered on standard input: y (as expected), n (not), s (skip), with an\n"
    "  optional note after the letter. Exit status 0 when no step failed, 1 otherwise.\n";

const std::vector<std::string> kSteps = {"preflight", "probe",     "loopback", "estop",
                                         "cut-wire",  "heartbeat", "sensors",  "polarity",
                                         "closed-loop"};

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {};
  return gethostname(buf, sizeof buf - 1) == 0 ? buf : "unknown";
}

std::string user_name() {
  const passwd* pw = getpwuid(geteuid());
  return pw != nullptr ? pw->pw_name : std::to_string(geteuid());
}

/// shaketabled beside this shakectl (a build folder), in ../sbin (an install), else the PATH.
std::string find_shaketabled() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& p : {self.parent_path() / "shaketabled",
                              self.parent_path().parent_path() / "sbin" / "shaketabled"}) {
      if (access(p.c_str(), X_OK) == 0) return p.string();
    }
  }
  return "shaketabled";
}

struct Answer {
  char letter = 's';  ///< y, n or s
  std::string note;
};

/// Asks on the terminal; end of input is a skip.
Answer ask(const std::string& question) {
  std::cout << question << " [y/n/s, then a note] " << std::flush;
  std::string line;
  Answer a;
  if (!std::getline(std::cin, line)) {
    std::cout << "(no answer: skipped)\n";
    a.note = "no answer";
    return a;
  }
  const auto first = line.find_first_not_of(" \t");
  if (first == std::string::npos) return a;
  const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(line[first])));
  a.letter = c == 'y' || c == 'n' ? c : 's';
  const auto note = line.find_first_not_of(" \t", first + 1);
  if (note != std::string::npos) a.note = line.substr(note);
  return a;
}

/// A step a person judges: their y is a pass, n a fail, anything else a skip.
const char* result_of(const Answer& a) {
  return a.letter == 'y' ? "pass" : a.letter == 'n' ? "fail" : "skipped";
}

json answer_json(const Answer& a) {
  return {{"answer", std::string(1, a.letter)}, {"note", a.note}};
}

/// One connection to the daemon: requests with ids, events skipped.
class Daemon {
 public:
  std::optional<std::string> connect(const std::string& socket) { return client_.connect(socket); }
  /// The reply to `request` (nullopt when the daemon closed the connection).
  std::optional<json> request(json request) {
    request["id"] = ++id_;
    if (!client_.send_line(request.dump())) return std::nullopt;
    while (auto line = client_.read_line()) {
      json reply = json::parse(*line, nullptr, false);
      if (reply.is_object() && reply.value("id", -1) == id_) return reply;
    }
    return std::nullopt;
  }
  /// The next event named `name` on this connection (nullopt when the daemon closed it).
  std::optional<json> next_event(const std::string& name) {
    while (auto line = client_.read_line()) {
      json event = json::parse(*line, nullptr, false);
      if (event.is_object() && event.value("event", std::string()) == name) return event;
    }
    return std::nullopt;
  }
  /// Polls status until `done(status)` or `seconds` pass; the last status.
  template <class F>
  json poll_status(F done, double seconds) {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<long>(seconds * 1000));
    json last;
    for (;;) {
      if (auto s = request({{"cmd", "status"}})) last = *s;
      if (done(last) || std::chrono::steady_clock::now() > until) return last;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

 private:
  DaemonClient client_;
  int id_ = 0;
};

/// `reset` until it clears the fault or `seconds` pass (a chain's relays take their time to
/// close again); the last reply.
json reset_until_cleared(Daemon& d, double seconds) {
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::milliseconds(static_cast<long>(seconds * 1000));
  for (;;) {
    const auto r = d.request({{"cmd", "reset"}});
    if (!r) return json("no reply");
    if (r->value("ok", false) || std::chrono::steady_clock::now() > until) return *r;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
}

bool is_fault(const json& status, const char* code) {
  return status.is_object() && status.value("ok", false) && status.contains("fault") &&
         status["fault"].is_string() && status["fault"] == code;
}

struct Session {
  config::RigConfig rig;
  std::string socket, shaketabled, record_path;
  double offset = 0.02;
  double seconds = 0.5;
  json record;

  void save() const { control::write_file_atomically(record_path, record.dump(2) + "\n"); }

  /// Adds a step's outcome and rewrites the record; prints one line for the operator.
  bool note(const std::string& step, const std::string& result, json evidence) {
    record["steps"].push_back(
        {{"step", step}, {"result", result}, {"at_utc", utc_now()}, {"evidence", evidence}});
    save();
    std::cout << "commission: " << step << ": " << result << "\n";
    return result != "fail";
  }

  /// Connects `d`; false (the reason in `evidence`) when no daemon answers.
  bool connect(Daemon& d, json& evidence) const {
    if (auto err = d.connect(socket)) {
      evidence["error"] = "cannot connect to the daemon at " + socket + ": " + *err +
                          " (start shaketabled for this step)";
      return false;
    }
    return true;
  }
};

bool step_preflight(Session& s) {
  const ProgramResult r =
      run_program({s.shaketabled, "--config", s.rig.source_file, "--preflight"});
  return s.note("preflight", r.exit_code == 0 ? "pass" : "fail",
                {{"exit_code", r.exit_code}, {"output", r.output}});
}

bool step_probe(Session& s) {
  const bool daemon_running = !Daemon{}.connect(s.socket).has_value();
  if (daemon_running) {
    return s.note("probe", "fail",
                  {{"error", "the daemon is running at " + s.socket +
                                 ": stop it first (the probe cannot read boards it holds)"}});
  }
  const ProgramResult r = run_program({s.shaketabled, "--config", s.rig.source_file, "--probe"});
  // What calibrates each subdevice, as the probe says it (hal/comedi_probe.cpp).
  json calibration = json::array();
  bool uncalibrated = false;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    for (const char* what : {"caldacs from ", "softcal from ", "uncalibrated", "nominal ranges"}) {
      if (line.find(what) != std::string::npos && line.find("  subdevice ") == 0) {
        calibration.push_back(line.substr(2));
        if (line.find("uncalibrated: no calibration file") != std::string::npos) {
          uncalibrated = true;
        }
        break;
      }
    }
  }
  const bool ok = r.exit_code == 0 && !uncalibrated;
  return s.note("probe", ok ? "pass" : "fail",
                {{"exit_code", r.exit_code}, {"calibration", calibration}, {"output", r.output}});
}

bool step_loopback(Session& s) {
  if (s.rig.backend.comedi.loopback.empty()) {
    return s.note("loopback", "skipped",
                  {{"reason", "backend.comedi.loopback lists no output wired back to an input: "
                              "check each output with a voltmeter during `polarity`"}});
  }
  if (!Daemon{}.connect(s.socket).has_value()) {
    return s.note("loopback", "fail",
                  {{"error", "the daemon is running at " + s.socket +
                                 ": stop it first (the loopback writes the outputs it holds)"}});
  }
  const ProgramResult r =
      run_program({s.shaketabled, "--config", s.rig.source_file, "--loopback"});
  // Each loopback's header line and whether a point of it failed (hal/comedi_loopback.cpp).
  json pairs = json::array();
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("backend.comedi.loopback[", 0) == 0) {
      pairs.push_back({{"loopback", line}, {"result", "pass"}});
    } else if (!pairs.empty() && line.find("  FAIL") != std::string::npos) {
      pairs.back()["result"] = "fail";
    }
  }
  return s.note("loopback", r.exit_code == 0 ? "pass" : "fail",
                {{"exit_code", r.exit_code}, {"pairs", pairs}, {"output", r.output}});
}

bool step_estop(Session& s) {
  json ev;
  Daemon d;
  if (!s.connect(d, ev)) return s.note("estop", "fail", ev);
  const Answer pressed = ask("Pump off. Press an e-stop button and keep it pressed. Pressed?");
  ev["pressed"] = answer_json(pressed);
  if (pressed.letter != 'y') return s.note("estop", "skipped", ev);
  const json latched = d.poll_status([](const json& st) { return is_fault(st, "estop"); }, 10);
  ev["status_after_press"] = latched;
  if (!is_fault(latched, "estop")) {
    ev["finding"] = "the daemon did not latch estop within 10 s: check the wiring and active_low";
    return s.note("estop", "fail", ev);
  }
  const Answer released = ask("Release the e-stop button. Released?");
  ev["released"] = answer_json(released);
  const json reset = reset_until_cleared(d, 15);
  ev["reset"] = reset;
  const bool cleared = reset.is_object() && reset.value("ok", false);
  if (!cleared) ev["finding"] = "reset refused for 15 s after the release: the chain is still open";
  return s.note("estop", cleared ? "pass" : "fail", ev);
}

bool step_cut_wire(Session& s) {
  json ev;
  Daemon d;
  if (!s.connect(d, ev)) return s.note("cut-wire", "fail", ev);
  const Answer pulled =
      ask("Pump off. Pull the e-stop chain's wire at the board's terminal. Pulled?");
  ev["pulled"] = answer_json(pulled);
  if (pulled.letter != 'y') return s.note("cut-wire", "skipped", ev);
  const json latched = d.poll_status([](const json& st) { return is_fault(st, "estop"); }, 10);
  ev["status_after_cut"] = latched;
  if (!is_fault(latched, "estop")) {
    ev["finding"] = "a cut wire did not latch estop: the line is not wired fail-safe";
    return s.note("cut-wire", "fail", ev);
  }
  const auto refused = d.request({{"cmd", "reset"}});
  ev["reset_while_open"] = refused ? *refused : json("no reply");
  const bool was_refused = refused && !refused->value("ok", true);
  const Answer reconnected = ask("Reconnect the wire. Reconnected?");
  ev["reconnected"] = answer_json(reconnected);
  const json reset = reset_until_cleared(d, 15);
  ev["reset"] = reset;
  const bool cleared = reset.is_object() && reset.value("ok", false);
  if (!was_refused) ev["finding"] = "reset cleared estop while the wire was still cut";
  if (was_refused && !cleared) ev["finding"] = "reset refused for 15 s after reconnecting";
  return s.note("cut-wire", was_refused && cleared ? "pass" : "fail", ev);
}

bool step_heartbeat(Session& s) {
  const auto& hb = s.rig.backend.comedi.digital.heartbeat;
  if (!hb) {
    return s.note("heartbeat", "fail",
                  {{"finding", "no heartbeat line in backend.comedi.digital: nothing drops the "
                               "amplifiers' enable if the servo loop stops"}});
  }
  json ev = {{"line", hb->device + " subdevice " + std::to_string(hb->subdevice) + " channel " +
                          std::to_string(hb->channel)},
             {"relay_drop_ms", s.rig.backend.comedi.digital.heartbeat_relay_drop_ms}};
  const Answer a = ask(
      "Pump off. Stop the servo loop (kill -STOP the daemon, then kill -CONT it, or pull the "
      "heartbeat wire). Did the relay drop within relay_drop_ms, open the amplifiers' enable and "
      "the pump contactor, and the pump stay off when the pulses came back?");
  ev["operator"] = answer_json(a);
  return s.note("heartbeat", result_of(a), ev);
}

bool step_sensors(Session& s) {
  json ev;
  Daemon d;
  if (!s.connect(d, ev)) return s.note("sensors", "fail", ev);
  json signals = json::array();
  const auto names = config::actuator_names(s.rig);
  for (const auto& n : names) {
    for (const char* q : {".displacement", ".pressure", ".acceleration"}) signals.push_back(n + q);
  }
  const auto reply =
      d.request({{"cmd", "monitor"}, {"signals", signals}, {"rate_hz", 10}, {"duration_s", 0.2}});
  if (!reply || !reply->value("ok", false)) {
    ev["monitor"] = reply ? *reply : json("no reply");
    return s.note("sensors", "fail", ev);
  }
  ev["signals"] = signals;
  // One reading of each, in the signals' order and units (m, MPa, g), to compare by hand.
  const auto sample = d.next_event("sample");
  ev["values"] = sample ? sample->value("values", json::array()) : json::array();
  const Answer a = ask(
      "Move each actuator (or its LVDT core) a known distance, load each pressure transducer "
      "against a gauge, tilt each accelerometer (1 g), watching `shakectl monitor`. Are every "
      "sign and scale right?");
  ev["operator"] = answer_json(a);
  return s.note("sensors", result_of(a), ev);
}

bool step_polarity(Session& s) {
  json ev;
  Daemon d;
  if (!s.connect(d, ev)) return s.note("polarity", "fail", ev);
  const auto low = d.request({{"cmd", "hydraulics"}, {"state", "low"}});
  ev["hydraulics_low"] = low ? *low : json("no reply");
  if (!low || !low->value("ok", false)) return s.note("polarity", "fail", ev);
  json valves = json::array();
  bool all_as_commanded = true;
  for (const auto& name : config::actuator_names(s.rig)) {
    const auto r = d.request(
        {{"cmd", "valve"}, {"actuator", name}, {"offset", s.offset}, {"seconds", s.seconds}});
    const std::string polarity =
        r && r->value("ok", false) ? r->value("polarity", std::string("unclear")) : "refused";
    if (polarity != "as commanded") all_as_commanded = false;
    valves.push_back({{"actuator", name}, {"polarity", polarity}, {"reply", r ? *r : json()}});
    std::cout << "  " << name << ": " << polarity << "\n";
    if (polarity == "refused") break;  // a fault latched: nothing more moves
  }
  ev["valves"] = valves;
  const auto off = d.request({{"cmd", "hydraulics"}, {"state", "off"}});
  ev["hydraulics_off"] = off ? *off : json("no reply");
  return s.note("polarity", all_as_commanded ? "pass" : "fail", ev);
}

bool step_closed_loop(Session& s) {
  const Answer a = ask(
      "Close the loop at low gain (`set` each DOF's kp to a fraction of the tuned one), hold, "
      "then small steps, raising the gains towards the tuned values. Did it hold and follow "
      "without a trip?");
  return s.note("closed-loop", result_of(a),
                {{"operator", answer_json(a)}});
}

std::vector<std::string> split_steps(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string step; std::getline(in, step, ',');) {
    if (std::find(kSteps.begin(), kSteps.end(), step) == kSteps.end()) {
      throw UsageError("--steps: unknown step '" + step + "'");
    }
    out.push_back(step);
  }
  return out;
}

int commission(const std::vector<std::string>& args) {
  const Arguments a(args, {"config", "record", "steps", "socket", "shaketabled", "offset", "seconds"},
                    {});
  if (!a.positionals().empty()) throw UsageError("commission takes no positional argument");
  if (!a.value("config") || !a.value("record")) throw UsageError("--config and --record are required");
  Session s;
  s.rig = config::load_rig_config_or_throw(*a.value("config"));
  s.rig.source_file = fs::absolute(s.rig.source_file).string();
  s.socket = a.value("socket").value_or(s.rig.daemon.socket_path);
  s.shaketabled = a.value("shaketabled").value_or(find_shaketabled());
  s.record_path = *a.value("record");
  if (const auto x = a.number("offset")) {
    if (!(*x > 0 && *x <= 0.05)) throw UsageError("--offset: in (0, 0.05], as `valve` takes it");
    s.offset = *x;
  }
  if (const auto x = a.number("seconds")) {
    if (!(*x >= 0.1 && *x <= 2)) throw UsageError("--seconds: in [0.1, 2], as `valve` takes it");
    s.seconds = *x;
  }
  const std::vector<std::string> steps = a.value("steps") ? split_steps(*a.value("steps")) : kSteps;
  s.record = {{"format", "shaketable-commissioning/1"},
              {"rig", s.rig.name},
              {"config", s.rig.source_file},
              {"host", host_name()},
              {"user", user_name()},
              {"started_utc", utc_now()},
              {"steps", json::array()}};
  s.save();
  bool all = true;
  for (const auto& step : steps) {
    bool ok = true;
    if (step == "preflight") ok = step_preflight(s);
    if (step == "probe") ok = step_probe(s);
    if (step == "loopback") ok = step_loopback(s);
    if (step == "estop") ok = step_estop(s);
    if (step == "cut-wire") ok = step_cut_wire(s);
    if (step == "heartbeat") ok = step_heartbeat(s);
    if (step == "sensors") ok = step_sensors(s);
    if (step == "polarity") ok = step_polarity(s);
    if (step == "closed-loop") ok = step_closed_loop(s);
    all = all && ok;
  }
  std::cout << "commission: record " << fs::absolute(s.record_path).string() << "\n";
  return all ? kExitOk : kExitFailure;
}

int run(const std::vector<std::string>& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  try {
    return commission(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "shakectl: %s\n%s", e.what(), kUsage);
  } catch (const std::exception& e) {  // the rig file, named (config::InputError)
    std::fprintf(stderr, "shakectl commission: %s\n", e.what());
  }
  return kExitUsage;
}

}  // namespace commission_verbs

const CommandGroup& commission_group() {
  static const CommandGroup group{
      "commission", "walk the commissioning checklist on the rig and record each step",
      commission_verbs::kUsage, &commission_verbs::run, true, false};
  return group;
}

}  // namespace shake::daemon::shakectl
