// Servo tuning aid (not a benchmark): the closed-loop displacement response of the
// translational DOFs of table 1 on the simulated rig, for the gains of a config file,
// optionally overridden on the command line.
//   build/bench/tune_servo [--config FILE] [--dof x|y|z] [--kp K] [--kv K] [--ka K]
//                          [--ff_v K] [--ff_a K] [--fb K]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "config/load.hpp"
#include "daemon/jobs/servo_response.hpp"

int main(int argc, char** argv) {
  std::string path = std::string(SHAKE_SOURCE_DIR) + "/config/sim.yaml";
  std::string only;
  struct Override {
    const char* flag;
    double value;
    bool set;
  } o[] = {{"--kp", 0, false},   {"--kv", 0, false},   {"--ka", 0, false},
           {"--ff_v", 0, false}, {"--ff_a", 0, false}, {"--fb", 0, false}};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--config") == 0) {
      path = argv[i + 1];
    } else if (std::strcmp(argv[i], "--dof") == 0) {
      only = argv[i + 1];
    } else {
      bool known = false;
      for (auto& x : o) {
        if (std::strcmp(argv[i], x.flag) == 0) {
          x.value = std::atof(argv[i + 1]);
          x.set = known = true;
        }
      }
      if (!known) {
        std::fprintf(stderr, "unknown option %s\n", argv[i]);
        return 2;
      }
    }
  }
  auto rig = shake::config::load_rig_config_or_throw(path);
  const std::vector<double> f = {1, 2, 4, 6, 8, 10, 11, 12, 13, 14, 16, 18, 20, 25, 30};
  for (auto dof : {shake::config::Dof::X, shake::config::Dof::Y, shake::config::Dof::Z}) {
    if (!only.empty() && only != shake::config::dof_name(dof)) continue;
    auto& g = rig.servo.gains[static_cast<std::size_t>(dof)];
    if (o[0].set) g.kp = o[0].value;
    if (o[1].set) g.kv = o[1].value;
    if (o[2].set) g.ka = o[2].value;
    if (o[3].set) g.ff_v = o[3].value;
    if (o[4].set) g.ff_a = o[4].value;
    if (o[5].set) rig.servo.force_balance_gain = o[5].value;
    shake::daemon::DofResponseSpec spec;
    spec.dof = dof;
    spec.f_hz = f;
    const auto r = shake::daemon::measure_dof_response(rig, spec);
    std::printf("DOF %s kp %g kv %g ka %g ff_v %g ff_a %g:\n ", shake::config::dof_name(dof), g.kp,
                g.kv, g.ka, g.ff_v, g.ff_a);
    for (const auto& p : r) std::printf(" %.0fHz %.2f/%.0f", p.f_hz, p.gain, p.phase_deg);
    const auto b = shake::daemon::bandwidth_of(r);
    std::printf("\n  bandwidth %.1f Hz, peaking %.2f dB\n", b.bandwidth_hz, b.peaking_db);
  }
  const auto hf = shake::daemon::high_frequency_ratio(rig);
  std::printf(
      "large-signal check (0.4 g multi-sine): acceleration above 40 Hz / below: "
      "x %.3f  y %.3f  z %.3f\n",
      hf[0], hf[1], hf[2]);
  return 0;
}
