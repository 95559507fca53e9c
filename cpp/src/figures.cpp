// A recorded run's figures, each array read once: what the summary's metrics give of the
// tracking, the bounds, the statuses, the step times and the energy account. Each loop is the
// definition its Python name documents (prrr_pin/app/results.py, prrr_pin/step/energy.py).
#include <algorithm>
#include <cmath>

#include "core.hpp"

namespace prrr {

namespace {

// the value at ``level`` (0 to 1) of the way through the sorted values, interpolated between
// the two order statistics around it (numpy's percentile by default); values are reordered
double quantile(std::vector<double>& values, double level) {
  const double at = level * static_cast<double>(values.size() - 1);
  const auto low = static_cast<std::ptrdiff_t>(std::floor(at));
  std::nth_element(values.begin(), values.begin() + low, values.end());
  const double below = values[low];
  const double above = low + 1 < static_cast<std::ptrdiff_t>(values.size())
                           ? *std::min_element(values.begin() + low + 1, values.end())
                           : below;
  return below + (above - below) * (at - static_cast<double>(low));
}

}  // namespace

RunFigures run_figures(const Eigen::Ref<const RowMatrix>& x,
                       const Eigen::Ref<const RowMatrix>& x_des,
                       const Eigen::Ref<const RowMatrix>& qdot,
                       const Eigen::Ref<const RowMatrix>& qdot_min,
                       const Eigen::Ref<const RowMatrix>& qdot_max,
                       const Eigen::Ref<const Statuses>& status,
                       const Eigen::Ref<const VectorXd>& alpha,
                       const Eigen::Ref<const Eigen::VectorXi>& iterations,
                       const Eigen::Ref<const RowMatrix>& step_time, int n_statuses) {
  RunFigures out;
  double squares = 0.0;
  for (Eigen::Index k = 0; k < x.rows(); ++k) {
    double e = 0.0;
    for (Eigen::Index a = 0; a < x.cols(); ++a) {
      const double apart = x(k, a) - x_des(k, a);
      e += apart * apart;
    }
    e = std::sqrt(e);
    out.tracking_max = std::max(out.tracking_max, e);
    squares += e * e;
    out.tracking_final = e;
  }
  if (x.rows() > 0) out.tracking_rms = std::sqrt(squares / static_cast<double>(x.rows()));
  for (Eigen::Index k = 0; k < qdot.rows(); ++k)
    for (Eigen::Index j = 0; j < qdot.cols(); ++j)
      out.bound_violation_max = std::max({out.bound_violation_max, qdot(k, j) - qdot_max(k, j),
                                          qdot_min(k, j) - qdot(k, j)});
  out.bound_violation_max += 0.0;  // -0.0, a bound met exactly, as 0.0
  out.status_counts.assign(n_statuses, 0);
  for (Eigen::Index k = 0; k < status.size(); ++k)
    if (status[k] >= 0 && status[k] < n_statuses) ++out.status_counts[status[k]];
  const Eigen::Index n = step_time.rows();
  out.phase_median = VectorXd::Zero(step_time.cols());
  if (n == 0) return out;
  out.alpha_min = alpha.minCoeff();
  out.iterations_max = iterations.maxCoeff();
  std::vector<double> column(n);
  for (Eigen::Index j = 0; j < step_time.cols(); ++j) {
    for (Eigen::Index k = 0; k < n; ++k) column[k] = step_time(k, j);
    out.phase_median[j] = quantile(column, 0.5);
  }
  for (Eigen::Index k = 0; k < n; ++k) column[k] = step_time.row(k).sum();
  out.step_median = quantile(column, 0.5);
  out.step_p95 = quantile(column, 0.95);
  return out;
}

EnergyFigures energy_figures(const Eigen::Ref<const VectorXd>& T,
                             const Eigen::Ref<const VectorXd>& U,
                             const Eigen::Ref<const VectorXd>& power,
                             const Eigen::Ref<const RowMatrix>& torque,
                             const Eigen::Ref<const RowMatrix>& qdot, double dt,
                             const Eigen::Ref<const VectorXd>& effort_limit, int first,
                             int last) {
  EnergyFigures out;
  const Eigen::Index n = qdot.rows(), nv = qdot.cols();
  out.kinetic_integral = T.sum() * dt;
  out.potential_change = U[U.size() - 1] - U[0];
  out.work = power.sum() * dt;
  out.torque_peak = VectorXd::Zero(nv);
  double positive = 0.0, losses = 0.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    for (Eigen::Index j = 0; j < nv; ++j) {
      // v_k = (qd_k-1 + qd_k) / 2, the arm at rest before the first step
      const double v = 0.5 * ((k > 0 ? qdot(k - 1, j) : 0.0) + qdot(k, j));
      if (j >= first && j < last) positive += std::max(torque(k, j) * v, 0.0);
      out.torque_peak[j] = std::max(out.torque_peak[j], std::abs(torque(k, j)));
      if (std::isfinite(effort_limit[j]))
        losses += torque(k, j) * torque(k, j) / (effort_limit[j] * effort_limit[j]);
    }
  }
  out.positive_work = positive * dt;
  if (n > 0) {
    out.kinetic_peak = T.maxCoeff();
    out.kinetic_final = T[n - 1];
    out.start_velocity_jump = qdot.row(0).cwiseAbs().maxCoeff();
  }
  for (Eigen::Index j = 0; j < nv; ++j)
    if (std::isfinite(effort_limit[j]))
      out.effort_ratio_peak = std::max(out.effort_ratio_peak.value_or(0.0),
                                       out.torque_peak[j] / effort_limit[j]);
  if (out.effort_ratio_peak) out.joule_losses = losses * dt;  // a joint with an effort limit
  return out;
}

}  // namespace prrr
