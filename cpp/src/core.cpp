// A first compiled piece: Pinocchio's CRBA and a proxsuite box QP, to check the build recipe.
#include <nanobind/nanobind.h>
#include <nanobind/eigen/dense.h>
#include <nanobind/stl/string.h>

#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <proxsuite/proxqp/dense/dense.hpp>

namespace nb = nanobind;

Eigen::MatrixXd mass_matrix(const std::string& urdf, const Eigen::VectorXd& q) {
  pinocchio::Model model;
  pinocchio::urdf::buildModel(urdf, model);
  pinocchio::Data data(model);
  pinocchio::crba(model, data, q);
  data.M.triangularView<Eigen::StrictlyLower>() = data.M.transpose().triangularView<Eigen::StrictlyLower>();
  return data.M;
}

Eigen::VectorXd box_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g,
                       const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  const auto n = H.rows();
  proxsuite::proxqp::dense::QP<double> qp(n, 0, 0, true);
  qp.settings.eps_abs = 1e-9;
  qp.settings.eps_rel = 0.0;
  qp.init(H, g, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt, lower, upper);
  qp.solve();
  return qp.results.x;
}

NB_MODULE(_core, m) {
  m.def("mass_matrix", &mass_matrix, "CRBA D(q) of a URDF");
  m.def("box_qp", &box_qp, "min 1/2 x^T H x + g^T x s.t. lower <= x <= upper");
}
