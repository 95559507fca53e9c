// prrr_pin's compiled core (prototype): the drift-corrected step loop of a frame-position task
// with the energy objective (wk D(q), wp g(q)) and the velocity and position limits, the same
// operations in the same order as the Python path (prrr_pin.loop.simulate with DriftQP).
#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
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

struct Run {
  RowMatrix q, qdot, qdot_min, qdot_max, task_error, step_time;
  Eigen::VectorXi status, iterations;
  int done = 0;  // steps run (fewer than asked where Ctrl-C stopped the run)
};

// The run of prrr_pin.loop.simulate for one frame-position task, the energy objective and
// the velocity and position limits, solved as DriftQP solves: ``fallback(W, c, J, v, weights,
// lower, upper)`` is DriftQP's exact route (None: no solution), called where proxsuite stops
// short; ``on_progress(k)`` about a hundred times.
Run drift_qp_run(
    const std::string& urdf, const std::string& frame, const std::vector<int>& axes,
    const VectorXd& q0, const RowMatrix& x_des, const RowMatrix& xd_des, double dt,
    double wk, double wp, double wt, const VectorXd& K, const VectorXd& qdot_min,
    const VectorXd& qdot_max, const std::vector<int>& q_index, const std::vector<int>& v_index,
    const VectorXd& q_lower, const VectorXd& q_upper, double limit_gain,
    nb::callable fallback, nb::object on_progress) {
  pinocchio::Model model;
  pinocchio::urdf::buildModel(urdf, model);
  pinocchio::Data data(model);
  const auto fid = model.getFrameId(frame);
  const int nv = model.nv, m = static_cast<int>(axes.size());
  const int n = static_cast<int>(x_des.rows()) - 1;
  using clock = std::chrono::steady_clock;
  auto seconds = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };

  Run run;
  run.q.resize(n + 1, model.nq);
  run.qdot.resize(n, nv);
  run.qdot_min.resize(n, nv);
  run.qdot_max.resize(n, nv);
  run.task_error.resize(n + 1, m);
  run.step_time = RowMatrix::Zero(n, 5);
  run.status.resize(n);
  run.iterations.resize(n);
  run.q.row(0) = q0;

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
  MatrixXd J(m, nv), H(nv, nv), W(nv, nv);
  VectorXd e(m), v(m), c(nv), g(nv), lower(nv), upper(nv), x(nv), scaled_q(nv);
  const VectorXd weights = VectorXd::Constant(m, wt);
  auto task_rows = [&](const VectorXd& qk) {  // the kinematics at qk and the task's rows
    pinocchio::computeJointJacobians(model, data, qk);
    pinocchio::updateFramePlacement(model, data, fid);
    J6.setZero();
    pinocchio::getFrameJacobian(model, data, fid, pinocchio::LOCAL_WORLD_ALIGNED, J6);
  };
  const int report_every = std::max(1, n / 100);
  for (int k = 0; k < n; ++k) {
    const auto t0 = clock::now();
    const VectorXd qk = run.q.row(k).transpose();
    task_rows(qk);
    pinocchio::crba(model, data, qk);
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
    const VectorXd& gravity = pinocchio::computeGeneralizedGravity(model, data, qk);
    for (int r = 0; r < m; ++r) {
      e[r] = data.oMf[fid].translation()[axes[r]] - x_des(k, r);
      J.row(r) = J6.row(axes[r]);
      v[r] = xd_des(k, r) - K[r] * e[r];
    }
    run.task_error.row(k) = e.transpose();
    const auto t1 = clock::now();
    W.noalias() = wk * data.M;
    c.noalias() = wp * gravity;
    H = W;
    H.noalias() += wt * J.transpose() * J;
    g = c;
    g.noalias() -= wt * J.transpose() * v;
    // the box: the velocity limits, then the position limit clipped into them
    for (int i = 0; i < nv; ++i) scaled_q[i] = scale * qk[q_of_row[i]];
    lower = (scaled_lower - scaled_q).cwiseMax(qdot_min).cwiseMin(qdot_max);
    upper = (scaled_upper - scaled_q).cwiseMax(lower).cwiseMin(qdot_max);
    const auto t2 = clock::now();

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
      } else {  // proxsuite stopped short: DriftQP's exact route decides
        nb::object found = fallback(W, c, J, v, weights, lower, upper);
        if (!found.is_none()) {
          x = nb::cast<VectorXd>(found);
          solved = true;
        }
      }
    }
    if (!solved) x.setZero();  // FAILED: no solution, zero velocity applied
    const auto t3 = clock::now();
    run.q.row(k + 1) = pinocchio::integrate(model, qk, VectorXd(x * dt)).transpose();
    const auto t4 = clock::now();
    run.status[k] = solved ? SOLVED : FAILED;
    run.iterations[k] = iters;
    run.qdot.row(k) = x.transpose();
    run.qdot_min.row(k) = lower.transpose();
    run.qdot_max.row(k) = upper.transpose();
    run.done = k + 1;
    run.step_time(k, 0) = seconds(t0, t1);
    run.step_time(k, 1) = seconds(t1, t2);
    run.step_time(k, 2) = seconds(t2, t3);
    run.step_time(k, 3) = seconds(t3, t4);
    run.step_time(k, 4) = seconds(t4, clock::now());
    if (k % report_every == 0) {
      if (!on_progress.is_none()) on_progress(k);
      if (PyErr_CheckSignals() != 0) {  // Ctrl-C: the steps done so far
        PyErr_Clear();
        break;
      }
    }
  }
  // the task error at the last sample, for the recording
  const VectorXd last = run.q.row(run.done).transpose();
  task_rows(last);
  for (int r = 0; r < m; ++r)
    run.task_error(run.done, r) = data.oMf[fid].translation()[axes[r]] - x_des(run.done, r);
  if (!on_progress.is_none() && run.done == n) on_progress(n);
  return run;
}

NB_MODULE(_core, m) {
  m.doc() = "prrr_pin's compiled step loop (prototype)";
  nb::class_<Run>(m, "Run")
      .def_ro("q", &Run::q)
      .def_ro("qdot", &Run::qdot)
      .def_ro("qdot_min", &Run::qdot_min)
      .def_ro("qdot_max", &Run::qdot_max)
      .def_ro("task_error", &Run::task_error)
      .def_ro("step_time", &Run::step_time)
      .def_ro("status", &Run::status)
      .def_ro("iterations", &Run::iterations)
      .def_ro("done", &Run::done);
  m.def("drift_qp_run", &drift_qp_run, "the drift-corrected run of a frame-position task");
}
