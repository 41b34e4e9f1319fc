// `shakectl report DIR [--out DIR]`: a campaign folder as PNG plots and one HTML page.
//
// The numbers are computed here with the project's signal code (report_data.cpp); the plots
// are drawn by matplotlib (python3-matplotlib) from the script carried in shakectl, fed to
// `python3 -` on its standard input. Offline: no daemon needed.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "control/io/atomic_write.hpp"
#include "daemon/shakectl/arguments.hpp"
#include "daemon/shakectl/command_group.hpp"
#include "daemon/shakectl/report_data.hpp"
#include "generated/report_script.hpp"

extern char** environ;

namespace shake::daemon::shakectl {
namespace report_verbs {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: shakectl report DIR [--out OUT]\n"
    "  the campaign folder DIR as PNG plots and one self-contained HTML page in OUT\n"
    "  (default DIR/report): RMSE per channel versus iteration and table runs, the last\n"
    "  iteration's reference, achieved and error per channel, error spectra, the FRF used with\n"
    "  its coherence, target and achieved 5 %-damped response spectra (+-10 % band), alpha_k\n"
    "  and the impedance diagonal at summary.json's probe line, the coherence warnings.\n"
    "  Needs python3-matplotlib.\n";

/// Debian's python3 first: python3-matplotlib installs for it, and a python3 earlier on the
/// PATH (pyenv, a virtualenv) may not have it.
std::string python() {
  return access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
}

/// Runs `python3 - data out` with the script on its standard input; its exit status.
int run_plot_script(const std::string& data, const std::string& out) {
  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
  std::string py = python(), dash = "-", d = data, o = out;
  char* argv[] = {py.data(), dash.data(), d.data(), o.data(), nullptr};
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, py.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[0]);
  if (spawned != 0) {
    close(pipe_fds[1]);
    throw std::runtime_error(std::string("cannot run python3: ") + std::strerror(spawned) +
                             " (sudo apt-get install python3-matplotlib)");
  }
  const std::string script = kCampaignReportScript;
  std::size_t written = 0;
  while (written < script.size()) {
    const ssize_t n = write(pipe_fds[1], script.data() + written, script.size() - written);
    if (n <= 0) break;  // python3 died early: its exit status says why
    written += static_cast<std::size_t>(n);
  }
  close(pipe_fds[1]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

int report(const std::vector<std::string>& args) {
  const Arguments a(args, {"out"}, {});
  if (a.positionals().size() != 1) throw UsageError("report needs one campaign folder");
  const std::string dir = a.positionals()[0];
  const fs::path out = a.value("out") ? fs::path(*a.value("out")) : fs::path(dir) / "report";
  const nlohmann::json data = campaign_report_data(dir);  // every file checked first
  fs::create_directories(out);
  const std::string data_path = (out / "report_data.json").string();
  control::write_file_atomically(data_path, data.dump());
  if (run_plot_script(data_path, out.string()) != 0) {
    std::fprintf(stderr,
                 "shakectl report: the plotting script failed (above); it needs python3 with "
                 "matplotlib: sudo apt-get install python3-matplotlib\n");
    return kExitFailure;
  }
  std::printf("report: %s\n", fs::absolute(out / "index.html").c_str());
  return kExitOk;
}

int run(const std::vector<std::string>& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  try {
    return report(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "shakectl: %s\n%s", e.what(), kUsage);
  } catch (const std::exception& e) {  // a missing or corrupt file, named (config::InputError)
    std::fprintf(stderr, "shakectl report: %s\n", e.what());
  }
  return kExitUsage;
}

}  // namespace report_verbs

const CommandGroup& report_group() {
  static const CommandGroup group{"report", "a campaign folder as plots and an HTML page (offline)",
                                  report_verbs::kUsage, &report_verbs::run};
  return group;
}

}  // namespace shake::daemon::shakectl
