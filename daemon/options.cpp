#include "daemon/options.hpp"

#include <CLI/CLI.hpp>

#include <array>
#include <memory>

namespace shake::daemon {
namespace {

constexpr std::array<const char*, 5> kLevels = {"trace", "debug", "info", "warn", "error"};

/// The command line, bound to `o`. Every option takes its last value when given twice, as the
/// hand-written parser did; unknown words are left for the caller to name.
std::unique_ptr<CLI::App> make_app(Options& o) {
  auto app = std::make_unique<CLI::App>(
      "shaketabled: real-time control of the shaking-table rig (exit status: 0 ok, 1 the "
      "daemon failed, 2 usage or an invalid configuration).",
      "shaketabled");
  app->allow_extras();
  app->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app->add_option("--config", o.config_path, "the rig's YAML file")->type_name("FILE");
  app->add_flag("--check-config", o.check_config,
                "check the file as start-up does, print its summary, and exit");
  app->add_flag("--probe", o.probe,
                "describe the Comedi boards and read every input once (nothing written)");
  app->add_flag("--loopback", o.loopback,
                "write test voltages to each output wired back to an input "
                "(backend.comedi.loopback) and read them back; the daemon stopped, the pump off; "
                "exit 0 when every point is within its tolerance");
  app->add_flag("--preflight", o.preflight,
                "check this machine for the servo loop (PREEMPT_RT, isolated CPU, limits, the "
                "board's interrupt thread, governor, a latency measurement) and exit: 0 without "
                "a refusal");
  app->add_option("--preflight-seconds", o.preflight_seconds,
                  "how long --preflight measures the wake-up latency")
      ->type_name("S")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            double s = 0;
            if (!CLI::detail::lexical_cast(text, s) || !(s >= 0.1 && s <= 600.0)) {
              return "--preflight-seconds must be 0.1 to 600 s, not '" + text + "'";
            }
            return "";
          },
          "", "seconds"));
  app->add_flag("--record-exit", o.record_exit,
                "the unit's ExecStopPost: record how the daemon ended (from systemd's "
                "SERVICE_RESULT, EXIT_CODE, EXIT_STATUS) for the next start's previous_exit");
  app->add_option("--socket", o.socket_path, "the operator socket (overrides daemon.socket_path)")
      ->type_name("PATH");
  app->add_option("--data-dir", o.data_dir, "campaign folders (overrides daemon.data_dir)")
      ->type_name("DIR");
  app->add_flag("--virtual-time", o.virtual_time,
                "the simulated rig on a virtual clock, as fast as the CPU allows");
  app->add_option("--log-level", o.log_level, "trace, debug, info, warn or error")
      ->type_name("LEVEL")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& level) -> std::string {
            for (const char* l : kLevels) {
              if (level == l) return "";
            }
            return "unknown --log-level '" + level + "' (trace, debug, info, warn or error)";
          },
          "", "log level"));
  return app;
}

/// `--config: 1 required FILE missing` -> `--config needs a value`.
std::string missing_value(const std::string& what) {
  const auto colon = what.find(':');
  return colon == std::string::npos ? what : what.substr(0, colon) + " needs a value";
}

}  // namespace

std::string usage() {
  Options o;
  return make_app(o)->help();
}

ParsedOptions parse_options(const std::vector<std::string>& args) {
  ParsedOptions parsed;
  Options o;
  const auto app = make_app(o);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  try {
    app->parse(reversed);
  } catch (const CLI::CallForHelp&) {
    parsed.help = true;
    return parsed;
  } catch (const CLI::ArgumentMismatch& e) {
    parsed.error = missing_value(e.what());
    return parsed;
  } catch (const CLI::ValidationError& e) {
    const std::string what = e.what();  // `--log-level: unknown --log-level ...`
    const auto at = what.find(": ");
    parsed.error = at == std::string::npos ? what : what.substr(at + 2);
    return parsed;
  } catch (const CLI::ParseError& e) {
    parsed.error = e.what();
    return parsed;
  }
  if (const auto extras = app->remaining(); !extras.empty()) {
    parsed.error = "unknown argument '" + extras.front() + "'";
    return parsed;
  }
  if (o.config_path.empty()) {
    parsed.error = "--config FILE is required";
    return parsed;
  }
  parsed.options = o;
  return parsed;
}

}  // namespace shake::daemon
