// Classical fixed-step Runge-Kutta (4th order) on an Eigen vector state.
//
//     k1 = f(x), k2 = f(x + h/2 k1), k3 = f(x + h/2 k2), k4 = f(x + h k3)
//     x <- x + h/6 (k1 + 2 k2 + 2 k3 + k4)
// The workspace is sized once; a step never allocates. `f(x, dx)` writes dx for state x.
#pragma once

#include <Eigen/Core>

namespace shake::plant {

template <class Vec>
struct Rk4Workspace {
  Vec k1, k2, k3, k4, tmp;
  void resize(Eigen::Index n) {
    k1.resize(n);
    k2.resize(n);
    k3.resize(n);
    k4.resize(n);
    tmp.resize(n);
  }
};

template <class Vec, class Derivative>
void rk4_step(const Derivative& f, Vec& x, double h, Rk4Workspace<Vec>& w) {
  f(x, w.k1);
  w.tmp = x + (0.5 * h) * w.k1;
  f(w.tmp, w.k2);
  w.tmp = x + (0.5 * h) * w.k2;
  f(w.tmp, w.k3);
  w.tmp = x + h * w.k3;
  f(w.tmp, w.k4);
  x += (h / 6.0) * (w.k1 + 2.0 * w.k2 + 2.0 * w.k3 + w.k4);
}

}  // namespace shake::plant
