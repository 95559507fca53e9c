// The periodic paths' samples (prrr_pin.step.trajectories: Circle, Sine), a row per time, in
// the core: a run samples its path a chunk at a time from Python, and here that is one call
// that keeps the GIL (no numpy call of its own lets it go and waits to take it back).
#include <cmath>

#include "core.hpp"

namespace prrr {

void circle_along(const VectorXd& start, double radius, double omega, double phase, int a,
                  int b, const Eigen::Ref<const VectorXd>& t, Eigen::Ref<RowMatrix> x,
                  Eigen::Ref<RowMatrix> xdot) {
  const double cos0 = std::cos(phase), sin0 = std::sin(phase);
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    const double angle = phase + omega * t[k], c = std::cos(angle), s = std::sin(angle);
    x.row(k) = start.transpose();
    xdot.row(k).setZero();
    x(k, a) += radius * (c - cos0);
    x(k, b) += radius * (s - sin0);
    xdot(k, a) = -radius * omega * s;
    xdot(k, b) = radius * omega * c;
  }
}

void sine_along(const VectorXd& start, const VectorXd& amplitude, double period,
                const Eigen::Ref<const VectorXd>& t, Eigen::Ref<RowMatrix> x,
                Eigen::Ref<RowMatrix> xdot) {
  const double w = 2.0 * M_PI / period;
  const VectorXd half = 0.5 * amplitude, speed = half * w;
  for (Eigen::Index k = 0; k < t.size(); ++k) {
    const double c = std::cos(w * t[k]), s = std::sin(w * t[k]);
    for (Eigen::Index i = 0; i < start.size(); ++i) {
      x(k, i) = start[i] + half[i] * (1.0 - c);
      xdot(k, i) = speed[i] * s;
    }
  }
}

}  // namespace prrr
