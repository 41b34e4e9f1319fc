#include "daemon/protocol/command_table.hpp"

#include <sstream>

#include "config/rig_config.hpp"

namespace shake::protocol {
namespace {

using DS = DaemonState;
using FT = FieldType;

constexpr StateSet kIdleArmed{DS::Idle, DS::Armed};
constexpr StateSet kArmed{DS::Armed};
constexpr StateSet kNotFault{DS::Idle,    DS::Pressurising, DS::Armed,
                             DS::Running, DS::Computing,    DS::Depressurising};
constexpr const char* kNeedsArmed = "needs hydraulics on at high pressure and no job running";
constexpr const char* kNeedsPressure =
    "needs hydraulics low (servo off: valve polarity) or on (servo holding), and no job running";

std::vector<Choice> methods() {
  std::vector<Choice> out;
  for (auto m : config::kIterationMethods) out.push_back({config::iteration_method_name(m)});
  return out;
}

FieldSpec method_field() {
  return {.name = "method",
          .type = FT::String,
          .required = false,
          .help = "iteration method (default from config)",
          .choices = methods(),
          .metavar = "M"};
}
FieldSpec gain_field() {
  return {.name = "gain",
          .type = FT::Number,
          .required = false,
          .help = "traditional alpha",
          .range = Range{0, 2, true},
          .metavar = "A"};
}
FieldSpec learning_gain_field() {
  return {.name = "learning_gain",
          .type = FT::Number,
          .required = false,
          .help = "adaptive learning gain",
          .range = Range{0, 1, true},
          .metavar = "A"};
}
FieldSpec iterations_field(bool required) {
  return {.name = "iterations",
          .type = FT::Integer,
          .required = required,
          .help = "control iterations after D0",
          .range = Range{0, 1000},
          .metavar = "N",
          .required_unless = required ? nullptr : "resume"};
}
FieldSpec path_field(const char* help) {
  return {.name = "path",
          .type = FT::Path,
          .required = true,
          .help = help,
          .positional = 0,
          .metavar = "FILE"};
}

std::vector<CommandSpec> make_table() {
  std::vector<CommandSpec> t;
  t.push_back({.id = Command::Status,
               .name = "status",
               .help = "state, hydraulics, loop timing, current job",
               .access = Access::Anyone,
               .moves_table = false,
               .execution = Execution::Immediate,
               .allowed = StateSet::all(),
               .needs = "",
               .fields = {},
               .reply = "`state`, `hydraulics` (off/low/high), `job`, `file_job`, `fault`, "
                        "`servo_mode`, `tick`, `time_s`, `supply_pressure_mpa`, `run` {`id`, "
                        "`index`}, `loop` (ticks, missed, wake-up and compute latency in us; "
                        "`io`: the backend's `ioctls_per_tick` and `io_us` {last, avg, max}), "
                        "`backend_error` (with an `io_error` fault: the board, keys and "
                        "driver's message), "
                        "`samples` {records, gaps}, `reference`, `frf`, `drive`, `last_job`"});
  t.push_back({.id = Command::Subscribe,
               .name = "subscribe",
               .help = "turn this connection into an event stream",
               .access = Access::Anyone,
               .moves_table = false,
               .execution = Execution::Immediate,
               .allowed = StateSet::all(),
               .needs = "",
               .fields = {},
               .reply = "`{\"subscribed\": true, \"state\"}`; from then on the connection also "
                        "gets event lines"});
  t.push_back(
      {.id = Command::Monitor,
       .name = "monitor",
       .help = "stream live signals",
       .access = Access::Anyone,
       .moves_table = false,
       .execution = Execution::Immediate,
       .allowed = StateSet::all(),
       .needs = "",
       .fields = {{.name = "signals",
                   .type = FT::StringList,
                   .required = true,
                   .help = "signal names, e.g. T1_X1.displacement, X1.response",
                   .positional = 0,
                   .metavar = "SIGNAL"},
                  {.name = "rate_hz",
                   .type = FT::Number,
                   .required = false,
                   .help = "decimated rate (default 50, at most the loop rate)",
                   // Bounded below before any conversion: fs / 1e-308 is no integer.
                   .range = Range{0.01, 1e6},
                   .cli = "rate",
                   .metavar = "HZ"},
                  {.name = "duration_s",
                   .type = FT::Number,
                   .required = false,
                   .help = "stop after this long of rig time (default: until disconnect)",
                   .range = Range{0, 1e6, true},
                   .cli = "duration",
                   .metavar = "S"}},
       .reply =
           "`{\"signals\", \"rate_hz\", \"decimation\"}`, then `{\"event\": \"sample\", "
           "\"tick\", \"t_s\", \"values\": [...]}` on the grid of every `decimation`-th tick "
           "from the first (floats in their shortest form, `servo_mode` and `run_index` "
           "integers, non-finite `null`); samples lost are counted in `gap` events (below); "
           "`{\"event\": \"monitor_end\", \"samples\", \"lost\", \"lost_ring\", "
           "\"lost_client\", \"gaps\", \"reason\": \"duration\"|\"shutdown\"}` after "
           "`duration_s` of rig time (or of wall time + 0.5 s while the rig stands still) or "
           "at SIGTERM; at most 8 streams per connection (`too_many_streams`). Signals: "
           "`<actuator>.displacement|pressure|acceleration|valve`, "
           "`<channel>.drive|feedback|response|error|reference`, `supply_pressure`, "
           "`servo_mode`, `run_index`; units m, MPa (pressures, as in `status`), g, valve "
           "command (-1..1), and for a rotation's channel rad and rad/s^2 "
           "(`status.channel_units`); `.reference` is the acceleration a control run of a campaign "
           "is meant to reproduce at that sample, `null` outside one"});
  t.push_back(
      {.id = Command::Hydraulics,
       .name = "hydraulics",
       .help = "hydraulic power",
       .access = Access::MotionUsers,
       .moves_table = true,
       .execution = Execution::Job,
       .allowed = StateSet::all(),
       .needs = "",
       .fields = {{.name = "state",
                   .type = FT::String,
                   .required = true,
                   .help = "on: low pressure, dwell, high pressure, servo holding; low "
                           "(commissioning): the low stage only, servo off, valves at null; off: "
                           "valves to null, then pressure off (in any state: it cancels what runs)",
                   .choices = {{"on", kIdleArmed,
                                "reset the fault first, or wait until the pressure is down"},
                               {"off"},
                               {"low", StateSet{DS::Idle},
                                "only from idle: hydraulics off first, or reset the fault"}},
                   .positional = 0,
                   .metavar = "on|off|low"}},
       .reply = "on: once high pressure is reached `{\"hydraulics\": \"high\", "
                "\"supply_pressure_mpa\"}`, or `hydraulics_failed`, or `run_ended` when a stop, "
                "abort or `hydraulics off` cancelled it; low: `{\"hydraulics\": \"low\", "
                "\"supply_pressure_mpa\"}` once the low stage is reached (state idle, servo off); "
                "off: `{\"hydraulics\": \"off\"}` once the pressure is off"});
  t.push_back(
      {.id = Command::Set,
       .name = "set",
       .help = "change a servo gain or limit",
       .access = Access::MotionUsers,
       .moves_table = true,
       .execution = Execution::Immediate,
       .allowed = kNotFault,
       .needs = "reset the fault first",
       .fields = {{.name = "path",
                   .type = FT::String,
                   .required = true,
                   .help = "servo.gains.<dof>.<kp|kv|ka|ff_v|ff_a>, servo.force_balance_gain, "
                           "servo.valve_limit, servo.arm_ramp_s, "
                           "servo.friction_compensation.coulomb_n, limits.<quantity>.<axis>, "
                           "limits.rotation_rad, limits.valve_command",
                   .positional = 0,
                   .metavar = "PATH"},
                  {.name = "value",
                   .type = FT::Number,
                   .required = true,
                   .help = "new value (validated like the config file)",
                   .positional = 1,
                   .metavar = "VALUE"}},
       .reply = "`{\"path\", \"value\", \"old\", \"applies\"}`; servo settings change only while "
                "the table holds (idle, armed); limits apply to the next run"});
  t.push_back({.id = Command::Identify,
               .name = "identify",
               .help = "background-noise run, random excitation, H1 FRF",
               .access = Access::MotionUsers,
               .moves_table = true,
               .execution = Execution::Job,
               .allowed = kArmed,
               .needs = kNeedsArmed,
               .fields = {{.name = "save_frf",
                           .type = FT::Path,
                           .required = false,
                           .help = "also write the FRF to this CSV file",
                           .metavar = "FILE"}},
               .reply = "the FRF becomes the current one: `{\"lines\", \"warnings\"}`"});
  t.push_back({.id = Command::Play,
               .name = "play",
               .help = "play the current drive once",
               .access = Access::MotionUsers,
               .moves_table = true,
               .execution = Execution::Job,
               .allowed = kArmed,
               .needs = kNeedsArmed,
               .fields = {},
               .reply = "the last control drive of the last campaign or iterate, after the "
                        "pre-run limit check (`limits_exceeded`): `{\"outcome\", \"samples\", "
                        "\"response\"}` (a CSV in data_dir; a run that ended early keeps its "
                        "samples in `..._response_<outcome>.csv`)"});
  t.push_back(
      {.id = Command::Iterate,
       .name = "iterate",
       .help = "iterate the drive of the loaded reference",
       .access = Access::MotionUsers,
       .moves_table = true,
       .execution = Execution::Job,
       .allowed = kArmed,
       .needs = kNeedsArmed,
       .fields = {iterations_field(true), method_field(), gain_field(), learning_gain_field()},
       .reply = "a campaign of the loaded reference with the current FRF into "
                "`data_dir/iterate-<time>-<n>/`; reply as `campaign`"});
  t.push_back(
      {.id = Command::Campaign,
       .name = "campaign",
       .help = "reference, FRF, N iterations, into a campaign folder",
       .access = Access::MotionUsers,
       .moves_table = true,
       .execution = Execution::Job,
       .allowed = kArmed,
       .needs = kNeedsArmed,
       .fields = {{.name = "reference",
                   .type = FT::Path,
                   .required = false,
                   .help = "reference file (AT2 or CSV)",
                   .metavar = "FILE",
                   .required_unless = "resume"},
                  {.name = "channel",
                   .type = FT::String,
                   .required = false,
                   .help = "channel an AT2 reference drives",
                   .metavar = "CH"},
                  {.name = "frf",
                   .type = FT::Path,
                   .required = false,
                   .help = "FRF CSV file to use instead of identifying",
                   .metavar = "FILE",
                   .excludes = {"identify", "save_frf"}},
                  {.name = "identify",
                   .type = FT::Boolean,
                   .required = false,
                   .help = "identify the FRF on the rig first"},
                  {.name = "save_frf",
                   .type = FT::Path,
                   .required = false,
                   .help = "write the identified FRF here",
                   .metavar = "FILE"},
                  method_field(),
                  iterations_field(false),
                  gain_field(),
                  learning_gain_field(),
                  {.name = "levels",
                   .type = FT::String,
                   .required = false,
                   .help = "iterate at these fractions of the reference first, increasing in "
                           "(0, 1], e.g. 0.25,0.5 (full level appended if missing)",
                   .metavar = "L,L,..."},
                  {.name = "out",
                   .type = FT::Path,
                   .required = true,
                   .help = "campaign folder (absolute; created with the peer's rights)",
                   .metavar = "DIR"},
                  {.name = "resume",
                   .type = FT::Boolean,
                   .required = false,
                   .help = "continue the campaign in `out` from its last completed run",
                   .metavar = "DIR",
                   .cli_sets = "out",
                   .excludes = {"reference", "channel", "frf", "identify", "save_frf", "method",
                                "iterations", "gain", "learning_gain", "levels"}}},
       .reply = "`{\"result\", \"out\", \"iterations\", \"summary\", \"worst_rmse_rel\", "
                "\"levels\"}` (`levels` with `--levels`: `[{\"level\", \"table_runs\", "
                "\"worst_rmse_rel\"}]`); `ok` for `completed`/`converged`; `diverged`, "
                "`aborted`, `fault` reply `ok: false` with code `campaign_<result>` and the same "
                "fields; `failed` (a file could not be written after the checks) with "
                "`job_failed`, and summary.json says `failed` with the reason"});
  t.push_back({.id = Command::Stop,
               .name = "stop",
               .help = "bring the table to rest: the run fades out to hold",
               .access = Access::Anyone,
               .moves_table = false,
               .execution = Execution::Immediate,
               .allowed = StateSet::all(),
               .needs = "",
               .fields = {},
               .reply = "the run in progress fades out (the drive plays on under the fade) and "
                        "no further run of the job starts; a `hydraulics on` in progress is "
                        "cancelled: `{\"stopping\": <job>}`"});
  t.push_back({.id = Command::Abort,
               .name = "abort",
               .help = "fastest safe stop: valves to null, then pressure off",
               .access = Access::Anyone,
               .moves_table = false,
               .execution = Execution::Immediate,
               .allowed = StateSet::all(),
               .needs = "",
               .fields = {},
               .reply = "the valve commands ramp from what they were to null in 50 ms (servo "
                        "off), the job ends, then the pressure goes off: `{\"aborted\": <job>}`"});
  t.push_back({.id = Command::Reset,
               .name = "reset",
               .help = "clear a latched fault",
               .access = Access::MotionUsers,
               .moves_table = true,
               .execution = Execution::Job,
               .allowed = StateSet{DS::Fault},
               .needs = "there is no fault to reset",
               .fields = {{.name = "valve_checked",
                           .type = FT::Boolean,
                           .required = false,
                           .help = "a latched valve_stuck: the valve was checked (a stuck spool "
                                   "cannot be seen with the pressure off)"}},
               .reply = "valves at null, pressure off, then clears the fault once its cause is "
                        "gone: `{\"cleared\": <fault>}`, or `reset_failed` naming the cause; "
                        "a `valve_stuck` only with `valve_checked`"});
  t.push_back({.id = Command::SaveFrf,
               .name = "save-frf",
               .help = "save the current FRF",
               .access = Access::Anyone,
               .moves_table = false,
               .execution = Execution::Files,
               .allowed = StateSet::all(),
               .needs = "",
               .fields = {path_field("CSV file to write (with the peer's rights)")},
               .reply = "`{\"path\"}` (temporary file + rename)"});
  t.push_back({.id = Command::LoadFrf,
               .name = "load-frf",
               .help = "make an FRF file the current one",
               .access = Access::MotionUsers,
               .moves_table = false,
               .execution = Execution::Files,
               .allowed = kIdleArmed,
               .needs = "not while a job runs",
               .fields = {path_field("FRF CSV file (read with the peer's rights)")},
               .reply = "an FRF that fits the rig's channels and band: `{\"path\", \"lines\", "
                        "\"outputs\"}`"});
  t.push_back({.id = Command::LoadReference,
               .name = "load-reference",
               .help = "load a reference",
               .access = Access::MotionUsers,
               .moves_table = false,
               .execution = Execution::Files,
               .allowed = kIdleArmed,
               .needs = "not while a job runs",
               .fields = {path_field("reference CSV, or an AT2 with channel"),
                          {.name = "channel",
                           .type = FT::String,
                           .required = false,
                           .help = "channel an AT2 file drives",
                           .metavar = "CH"}},
               .reply = "conditioned as `shakectl reference build` does unless already "
                        "conditioned, then checked against the limits: `{\"source\", "
                        "\"channels\", \"samples\", \"fs_hz\", \"duration_s\", \"conditioned\"}`"});
  t.push_back(
      {.id = Command::Valve,
       .name = "valve",
       .help = "commissioning: one valve at a small open-loop offset, the others at null",
       .access = Access::MotionUsers,
       .moves_table = true,
       .execution = Execution::Job,
       .allowed = kIdleArmed,
       .needs = kNeedsPressure,
       .fields = {{.name = "actuator",
                   .type = FT::String,
                   .required = true,
                   .help = "actuator name, e.g. T1_X1",
                   .positional = 0,
                   .metavar = "ACTUATOR"},
                  {.name = "offset",
                   .type = FT::Number,
                   .required = true,
                   .help = "valve command (-1..1 is full flow; 0 shows the drift at null)",
                   .range = Range{-kMaxOpenLoopOffset, kMaxOpenLoopOffset},
                   .positional = 1,
                   .metavar = "OFFSET"},
                  {.name = "seconds",
                   .type = FT::Number,
                   .required = false,
                   .help = "how long, both halves and their 20 ms fades (default 0.5)",
                   .range = Range{0.1, kMaxOpenLoopSeconds},
                   .metavar = "S"}},
       .reply = "after `hydraulics low` (servo off) or `hydraulics on` (the servo lets go): that "
                "valve holds the offset for half the time and its reversal for the other half "
                "while every other valve is at null, then the valves are at null again or the "
                "servo holds where the table is; what changed sign with the command is the "
                "valve's doing (half the difference: `displacement_change_mm`, "
                "`pressure_change_mpa`), half the sum is the drift (`drift_mm`, `drift_mpa`); "
                "offset 0 is one span, the drift at null; each offset fades out early once "
                "the force fight or the actuator's load pressure is half way to its trip limit "
                "(`ended`): `{\"actuator\", \"offset\", "
                "\"seconds\", \"outcome\", \"displacement_change_mm\", \"velocity_mm_s\", "
                "\"pressure_change_mpa\", \"max_internal_pressure_mpa\", \"ended\": "
                "\"time\"|\"force_fight\"|"
                "\"load_pressure\", \"moved\": "
                "\"extends\"|\"retracts\"|\"still\", \"polarity\": \"as commanded\"|"
                "\"inverted\"|\"unclear\", \"evidence\": \"load_pressure\"|\"displacement\"|"
                "\"none\"}` (polarity from the load pressure when it changed 0.5 MPa or more, "
                "else from a displacement of 0.1 mm or more; no polarity for offset 0); `stop` "
                "fades the offset out, `abort` ramps it to "
                "null; `run_ended` when stopped, aborted or faulted (a stop between the two halves "
                "skips the reversal), `wrong_state` when the servo thread refused it"});
  t.push_back({.id = Command::Friction,
               .name = "friction",
               .help = "measure the actuators' friction: slow triangles in each iterated "
                       "translation",
               .access = Access::MotionUsers,
               .moves_table = true,
               .execution = Execution::Job,
               .allowed = kArmed,
               .needs = kNeedsArmed,
               .fields = {},
               .reply = "each translation the channels iterate plays two cycles of a 10 mm "
                        "triangle at 10 mm/s and two at 30 mm/s (a quarter of the displacement "
                        "limit on a smaller rig); each actuator's force over the steady parts "
                        "gives its Coulomb and viscous friction: `{\"coulomb_n\", "
                        "\"viscous_nspm\", \"actuators\": [{\"actuator\", \"dof\", "
                        "\"coulomb_n\", \"viscous_nspm\", \"residual_n\"}], \"set\"}`, "
                        "the medians over the actuators and the `set` line that feeds them "
                        "forward; nothing changes until the operator sets it; `run_ended` when "
                        "stopped, aborted or faulted, `limits_exceeded` (nothing played) when "
                        "a triangle exceeds the limits, `friction_unfit` when no actuator's "
                        "record could be fitted"});
  return t;
}

std::string escape_pipes(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else {
      out += c;
    }
  }
  return out;
}

std::string field_cell(const CommandSpec& c) {
  std::string out;
  for (const auto& f : c.fields) {
    std::string cell = std::string("`") + f.name + "`";
    if (!f.choices.empty()) {
      std::string values;
      for (const auto& ch : f.choices) {
        values += (values.empty() ? "" : " | ") + std::string(ch.value);
      }
      cell += ": " + values;
    } else {
      cell += std::string(" (") + field_type_name(f.type) +
              (f.range ? " in " + f.range->describe() : std::string()) + ")";
    }
    if (f.required) cell += ", required";
    if (f.required_unless != nullptr) cell += std::string(", required unless ") + f.required_unless;
    out += (out.empty() ? "" : "; ") + cell;
  }
  return out;
}

}  // namespace

const char* field_type_name(FieldType t) {
  switch (t) {
    case FT::String:
      return "a string";
    case FT::Path:
      return "a path";
    case FT::Number:
      return "a number";
    case FT::Integer:
      return "an integer";
    case FT::Boolean:
      return "true or false";
    case FT::StringList:
      return "a list of strings";
  }
  return "?";
}

std::string Range::describe() const {
  std::ostringstream s;
  s << (min_open ? "(" : "[") << min << ", " << max << (max_open ? ")" : "]");
  return s.str();
}

const FieldSpec* CommandSpec::field(std::string_view n) const {
  for (const auto& f : fields) {
    if (n == f.name) return &f;
  }
  return nullptr;
}

std::span<const CommandSpec> command_table() {
  static const std::vector<CommandSpec> table = make_table();
  return table;
}

const CommandSpec& spec_of(Command c) {
  return command_table()[static_cast<std::size_t>(c)];
}

const CommandSpec* find_command(std::string_view name) {
  for (const auto& c : command_table()) {
    if (name == c.name) return &c;
  }
  return nullptr;
}

std::vector<std::string> command_names() {
  std::vector<std::string> names;
  for (const auto& c : command_table()) names.emplace_back(c.name);
  return names;
}

std::string markdown_table() {
  std::string out =
      "| command | fields | who | states | runs on | reply / notes |\n"
      "| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& c : command_table()) {
    std::string states = c.allowed.describe();
    for (const auto& f : c.fields) {
      for (const auto& ch : f.choices) {
        if (!ch.allowed.empty()) {
          states += "; " + std::string(ch.value) + ": " + ch.allowed.describe();
        }
      }
    }
    const char* who = c.access == Access::Anyone ? "anyone" : "motion users";
    const char* runs = c.execution == Execution::Immediate ? "socket thread"
                       : c.execution == Execution::Files   ? "file thread"
                                                           : "job thread";
    out += "| `" + std::string(c.name) + "`" + (c.moves_table ? " (moves the table)" : "") + " | " +
           escape_pipes(field_cell(c)) + " | " + who + " | " + states + " | " + runs + " | " +
           escape_pipes(c.help) + ": " + escape_pipes(c.reply) + " |\n";
  }
  return out;
}

}  // namespace shake::protocol
