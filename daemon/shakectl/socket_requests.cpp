#include "daemon/shakectl/socket_requests.hpp"

#include <cmath>
#include <filesystem>

#include "daemon/shakectl/arguments.hpp"

namespace shake::daemon::shakectl {
namespace {

using nlohmann::json;

std::string absolute(const std::string& path) {
  return std::filesystem::absolute(path).lexically_normal().string();
}

void no_positionals(const Arguments& a, const std::string& cmd) {
  if (!a.positionals().empty()) {
    throw UsageError("'" + cmd + "' takes no argument '" + a.positionals()[0] + "'");
  }
}

int integer(const Arguments& a, const std::string& name) {
  const double v = *a.number(name);
  if (v != std::floor(v)) throw UsageError("--" + name + " must be an integer");
  return static_cast<int>(v);
}

void method_and_gains(const Arguments& a, json& r) {
  if (const auto m = a.value("method")) {
    if (*m != "adaptive" && *m != "traditional") {
      throw UsageError("--method must be adaptive or traditional, got '" + *m + "'");
    }
    r["method"] = *m;
  }
  if (a.has("iterations")) r["iterations"] = integer(a, "iterations");
  if (a.has("gain")) r["gain"] = *a.number("gain");
  if (a.has("learning-gain")) r["learning_gain"] = *a.number("learning-gain");
}

json campaign(const std::vector<std::string>& args) {
  const Arguments a(args,
                    {"reference", "channel", "frf", "save-frf", "method", "iterations", "gain",
                     "learning-gain", "out", "resume"},
                    {"identify"});
  no_positionals(a, "campaign");
  json r = {{"cmd", "campaign"}};
  if (const auto dir = a.value("resume")) {
    if (a.has("reference") || a.has("channel") || a.has("out") || a.has("frf") ||
        a.flag("identify") || a.has("iterations") || a.has("method")) {
      throw UsageError("campaign --resume DIR takes no other option");
    }
    r["out"] = absolute(*dir);
    r["resume"] = true;
    return r;
  }
  if (!a.has("reference") || !a.has("out") || !a.has("iterations") || !a.has("method")) {
    throw UsageError("campaign needs --reference FILE --method M --iterations N --out DIR");
  }
  if (a.has("frf") && a.flag("identify")) throw UsageError("give --frf FILE or --identify");
  r["reference"] = absolute(*a.value("reference"));
  r["out"] = absolute(*a.value("out"));
  if (a.has("channel")) r["channel"] = *a.value("channel");
  if (a.has("frf")) r["frf"] = absolute(*a.value("frf"));
  if (a.flag("identify")) r["identify"] = true;
  if (a.has("save-frf")) r["save_frf"] = absolute(*a.value("save-frf"));
  method_and_gains(a, r);
  return r;
}

json one_path(const std::string& cmd, const std::vector<std::string>& args) {
  const Arguments a(
      args, cmd == "load-reference" ? std::set<std::string>{"channel"} : std::set<std::string>{},
      {});
  if (a.positionals().size() != 1) throw UsageError("'" + cmd + "' needs one FILE");
  json r = {{"cmd", cmd}, {"path", absolute(a.positionals()[0])}};
  if (a.has("channel")) r["channel"] = *a.value("channel");
  return r;
}

}  // namespace

json build_request(const std::vector<std::string>& args) {
  const std::string& cmd = args.at(0);
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (cmd == "campaign") return campaign(rest);
  if (cmd == "save-frf" || cmd == "load-frf" || cmd == "load-reference") {
    return one_path(cmd, rest);
  }
  if (cmd == "hydraulics") {
    if (rest.size() != 1 || (rest[0] != "on" && rest[0] != "off")) {
      throw UsageError("hydraulics needs 'on' or 'off'");
    }
    return {{"cmd", cmd}, {"state", rest[0]}};
  }
  if (cmd == "set") {
    if (rest.size() != 2) throw UsageError("set needs PATH VALUE");
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(rest[1], &used);
      if (used != rest[1].size()) throw std::invalid_argument(rest[1]);
    } catch (const std::exception&) {
      throw UsageError("set: VALUE '" + rest[1] + "' is not a number");
    }
    return {{"cmd", cmd}, {"path", rest[0]}, {"value", v}};
  }
  if (cmd == "monitor") {
    const Arguments a(rest, {"rate", "duration"}, {});
    if (a.positionals().empty()) throw UsageError("monitor needs at least one SIGNAL");
    json r = {{"cmd", cmd}, {"signals", a.positionals()}};
    if (a.has("rate")) r["rate_hz"] = *a.number("rate");
    if (a.has("duration")) r["duration_s"] = *a.number("duration");
    return r;
  }
  if (cmd == "identify") {
    const Arguments a(rest, {"save-frf"}, {});
    no_positionals(a, cmd);
    json r = {{"cmd", cmd}};
    if (a.has("save-frf")) r["save_frf"] = absolute(*a.value("save-frf"));
    return r;
  }
  if (cmd == "iterate") {
    const Arguments a(rest, {"method", "iterations", "gain", "learning-gain"}, {});
    no_positionals(a, cmd);
    if (!a.has("iterations")) throw UsageError("iterate needs --iterations N");
    json r = {{"cmd", cmd}};
    method_and_gains(a, r);
    return r;
  }
  const Arguments a(rest, {}, {});
  no_positionals(a, cmd);
  return {{"cmd", cmd}};
}

}  // namespace shake::daemon::shakectl
