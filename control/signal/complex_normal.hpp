// A complex normal draw whose order of draws is fixed: `cplx(normal(rng), normal(rng))` leaves
// it to the compiler (gcc takes the imaginary part first, clang the real), so one seed gave two
// different records. Drawn in gcc's order: the records and figures recorded so far stay.
#pragma once

#include <complex>
#include <random>

namespace shake::control {

template <class Engine>
std::complex<double> complex_normal(std::normal_distribution<double>& normal, Engine& rng) {
  const double imag = normal(rng);
  const double real = normal(rng);
  return {real, imag};
}

}  // namespace shake::control
