#include "plant_sim/single_actuator_rig.hpp"

#include <cmath>

namespace shake::plant {

SingleActuatorState single_actuator_derivative(const SingleActuatorParams& p,
                                               const SingleActuatorState& x, double command) {
  const ActuatorState s{{x[0], x[1]}, x[2], x[3]};
  ActuatorInputs in;
  in.xp = x[4];
  in.vp = x[5];
  in.command = command;
  in.supply_pa = p.supply_pa;
  in.tank_pa = p.tank_pa;
  const ActuatorRates r = actuator_derivative(p.actuator, s, in);
  SingleActuatorState dx;
  dx << r.spool.position, r.spool.rate, r.pa, r.pb, x[5], r.force_n / p.mass_kg;
  return dx;
}

SingleActuatorState single_actuator_rest(const SingleActuatorParams& p, double x0) {
  const double mean = 0.5 * (p.supply_pa + p.tank_pa);
  SingleActuatorState x;
  x << 0, 0, mean, mean, x0, 0;
  return x;
}

void single_actuator_advance(const SingleActuatorParams& p, SingleActuatorState& x, double command,
                             double duration_s, double h, Rk4Workspace<SingleActuatorState>& w) {
  const auto f = [&](const SingleActuatorState& s, SingleActuatorState& ds) {
    ds = single_actuator_derivative(p, s, command);
  };
  const long steps = std::lround(duration_s / h);
  for (long i = 0; i < steps; ++i) rk4_step(f, x, h, w);
}

}  // namespace shake::plant
