// prrr_pin's compiled core (prototype): the drift-corrected step loop of a frame-position task
// with the energy objective (wk D(q), wp g(q)) and the velocity and position limits, the same
// operations in the same order as the Python path (prrr_pin.loop.simulate with DriftQP).
#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>
#include <vector>

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <proxsuite/proxqp/dense/dense.hpp>

namespace nb = nanobind;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

namespace {

constexpr double kMargin = 1e-6;  // prrr_pin.methods.proxsuite_qp.MARGIN
enum Status : int { SOLVED = 0, FAILED = 3 };

bool within(const VectorXd& x, const VectorXd& lower, const VectorXd& upper, double margin) {
  return (x - lower).minCoeff() >= margin && (upper - x).minCoeff() >= margin;
}

}  // namespace

// (q (N+1, nq), qdot (N, nv), status (N), iterations (N), step time (N) [s])
std::tuple<RowMatrix, RowMatrix, Eigen::VectorXi, Eigen::VectorXi, VectorXd> drift_qp_run(
    const std::string& urdf, const std::string& frame, const std::vector<int>& axes,
    const VectorXd& q0, const RowMatrix& x_des, const RowMatrix& xd_des, double dt,
    double wk, double wp, double wt, const VectorXd& K, const VectorXd& qdot_min,
    const VectorXd& qdot_max, const std::vector<int>& q_index, const std::vector<int>& v_index,
    const VectorXd& q_lower, const VectorXd& q_upper, double limit_gain) {
  pinocchio::Model model;
  pinocchio::urdf::buildModel(urdf, model);
  pinocchio::Data data(model);
  const auto fid = model.getFrameId(frame);
  const int nv = model.nv, m = static_cast<int>(axes.size());
  const int n = static_cast<int>(x_des.rows()) - 1;

  RowMatrix q(n + 1, model.nq), qdot(n, nv);
  Eigen::VectorXi status(n), iterations(n);
  VectorXd step_time(n);
  q.row(0) = q0;

  // the position limit's scaled bounds: gain/dt (q_lo - q) <= qd <= gain/dt (q_hi - q)
  const double scale = limit_gain / dt;
  VectorXd scaled_lower = VectorXd::Constant(nv, -std::numeric_limits<double>::infinity());
  VectorXd scaled_upper = VectorXd::Constant(nv, std::numeric_limits<double>::infinity());
  std::vector<int> q_of_row(nv, 0);
  for (size_t i = 0; i < v_index.size(); ++i) {
    scaled_lower[v_index[i]] = scale * q_lower[i];
    scaled_upper[v_index[i]] = scale * q_upper[i];
    q_of_row[v_index[i]] = q_index[i];
  }

  proxsuite::proxqp::dense::QP<double> qp(nv, 0, 0, true);
  qp.settings.max_iter = 100;
  qp.settings.eps_abs = 1e-9;
  qp.settings.eps_rel = 0.0;
  qp.settings.check_duality_gap = true;
  qp.settings.eps_duality_gap_abs = 1e-9;
  qp.settings.eps_duality_gap_rel = 0.0;
  qp.settings.verbose = false;
  bool ready = false, warm = false, try_unbounded = true;
  auto start_next = [&](bool w) {
    if (w != warm) {
      warm = w;
      qp.settings.initial_guess =
          w ? proxsuite::proxqp::InitialGuessStatus::WARM_START_WITH_PREVIOUS_RESULT
            : proxsuite::proxqp::InitialGuessStatus::EQUALITY_CONSTRAINED_INITIAL_GUESS;
    }
  };

  pinocchio::Data::Matrix6x J6(6, nv);
  MatrixXd J(m, nv), H(nv, nv);
  VectorXd e(m), v(m), g(nv), lower(nv), upper(nv), x(nv), scaled_q(nv);
  for (int k = 0; k < n; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const VectorXd qk = q.row(k).transpose();
    pinocchio::computeJointJacobians(model, data, qk);
    pinocchio::crba(model, data, qk);
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
    const VectorXd& gravity = pinocchio::computeGeneralizedGravity(model, data, qk);
    pinocchio::updateFramePlacement(model, data, fid);
    J6.setZero();
    pinocchio::getFrameJacobian(model, data, fid, pinocchio::LOCAL_WORLD_ALIGNED, J6);
    for (int r = 0; r < m; ++r) {
      e[r] = data.oMf[fid].translation()[axes[r]] - x_des(k, r);
      J.row(r) = J6.row(axes[r]);
      v[r] = xd_des(k, r) - K[r] * e[r];
    }
    H.noalias() = wk * data.M;
    H.noalias() += wt * J.transpose() * J;
    g.noalias() = wp * gravity;
    g.noalias() -= wt * J.transpose() * v;
    // the box: the velocity limits, then the position limit clipped into them
    for (int i = 0; i < nv; ++i) scaled_q[i] = scale * qk[q_of_row[i]];
    const VectorXd lo = scaled_lower - scaled_q, hi = scaled_upper - scaled_q;
    lower = lo.cwiseMax(qdot_min).cwiseMin(qdot_max);
    upper = hi.cwiseMax(lower).cwiseMin(qdot_max);

    bool solved = false;
    int iters = 0;
    if (try_unbounded) {
      Eigen::LLT<MatrixXd> llt(H);
      if (llt.info() == Eigen::Success) {
        x = -llt.solve(g);
        if (within(x, lower, upper, 0.0)) {
          start_next(false);
          solved = true;
        }
      }
    }
    if (!solved) {
      if (ready) {
        qp.update(H, g, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt,
                  lower, upper);
      } else {
        qp.init(H, g, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt,
                lower, upper);
        ready = true;
      }
      qp.solve();
      iters = static_cast<int>(qp.results.info.iter);
      const bool ok = qp.results.info.status == proxsuite::proxqp::QPSolverOutput::PROXQP_SOLVED
                      && std::isfinite(qp.results.x.squaredNorm());
      start_next(ok);
      try_unbounded = ok && within(qp.results.x, lower, upper, kMargin);
      if (ok) {
        x = qp.results.x;
        solved = true;
      }
    }
    if (!solved) x.setZero();  // the exact fallback lives on the Python path
    status[k] = solved ? SOLVED : FAILED;
    iterations[k] = iters;
    qdot.row(k) = x.transpose();
    q.row(k + 1) = pinocchio::integrate(model, qk, VectorXd(x * dt)).transpose();
    step_time[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return {q, qdot, status, iterations, step_time};
}

NB_MODULE(_core, m) {
  m.doc() = "prrr_pin's compiled step loop (prototype)";
  m.def("drift_qp_run", &drift_qp_run, "the drift-corrected run of a frame-position task");
}
