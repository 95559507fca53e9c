// Collision avoidance as inequality rows (prrr_pin.CollisionLimit), the velocity damper of
// Faverjon and Tournassoud: for each pair (a, b) of bodies nearer than the influence distance
// d_i, at distance d with witness points p_a, p_b and unit normal n from a to b (coal),
//   n^T (J_b(p_b) - J_a(p_a)) qd >= -xi (d - d_s) / (d_i - d_s),
// J the point Jacobians in world-aligned axes: the distance may shrink at xi [m/s] at most at
// d_i, not at all at the safety distance d_s, and must grow inside it (penetration included:
// coal's distance is then negative), at no more than xi or half what the joints' speed limits
// allow along the row. Two rows a pair: its witness now, and the latest point of a that was its
// witness, kApart or more from it, while the pair was within d_i. A pair at d_i or farther has
// free rows (0 in [-inf, inf]); the broadphase finds most such pairs without a distance query,
// from the bodies' envelopes and the distance last queried, and the rows are the same with it
// or without. A pair with a half-space is in closed form (the other shape's point lowest
// under the plane); one with a cylinder is its capsule's pair where the capsule's witness lies
// on the cylinder's side, which GJK finds exactly in a few steps.
#include <coal/distance.h>
#include <coal/shape/geometric_shapes.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>
#include <pinocchio/algorithm/jacobian.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "../bindings.hpp"

namespace prrr {
namespace {

using Vec3 = Eigen::Vector3d;
// [m] a pair's witness that moves less than this from one step to the next slides along its
// body, its row holding the old point to first order; one that jumps farther (to the other end
// of a bar) leaves the old point a row of its own
constexpr double kApart = 0.01;
// [m] a direction's component this small is taken as zero, and a point this far past a
// cylinder's end as on its side (coal's precision for its supports)
constexpr double kFlat = 1e-12;

// a body: a coal shape on joint ``joint`` (0: fixed in the world) at ``placement`` in that
// joint's frame
struct Body {
  std::shared_ptr<const coal::CollisionGeometry> shape;
  int joint;
  pinocchio::SE3 placement;
};

// what the broadphase knows of a body: its box (coal's local AABB: centre, half sides) and the
// sphere about that centre that holds the shape, in its own frame; or its plane where it is a
// half-space
struct Envelope {
  bool plane;
  Vec3 centre, half;  // or the plane's unit normal, and nothing
  double radius;      // [m], or the plane's offset: the solid is n.x <= offset
};

Envelope envelope(const coal::CollisionGeometry& shape) {
  if (const auto* half = dynamic_cast<const coal::Halfspace*>(&shape))
    return {true, half->n, Vec3::Zero(), half->d};
  const coal::AABB& box = shape.aabb_local;
  return {false, shape.aabb_center, 0.5 * (box.max_ - box.min_), shape.aabb_radius};
}

// a shape whose point least along a direction is found without coal's query, for its
// distance to a half-space: that point's height over the plane (a convex by its vertices, in
// the shape's frame); kOther for a half-space itself and the shapes left to coal
struct Profile {
  enum Kind { kOther, kSphere, kBox, kCapsule, kCylinder, kConvex } kind = kOther;
  double radius = 0.0;           // [m] a sphere's, a capsule's or a cylinder's
  Vec3 half = Vec3::Zero();      // [m] a box's half sides; a capsule's or cylinder's half
                                 // length along z
  Eigen::Matrix3Xd vertices;     // [m] a convex's
};

Profile profile(const coal::CollisionGeometry& shape) {
  Profile it;
  if (const auto* sphere = dynamic_cast<const coal::Sphere*>(&shape)) {
    it.kind = Profile::kSphere;
    it.radius = sphere->radius;
  } else if (const auto* box = dynamic_cast<const coal::Box*>(&shape)) {
    it.kind = Profile::kBox;
    it.half = box->halfSide;
  } else if (const auto* capsule = dynamic_cast<const coal::Capsule*>(&shape)) {
    it.kind = Profile::kCapsule;
    it.radius = capsule->radius;
    it.half = Vec3(0.0, 0.0, capsule->halfLength);
  } else if (const auto* cylinder = dynamic_cast<const coal::Cylinder*>(&shape)) {
    it.kind = Profile::kCylinder;
    it.radius = cylinder->radius;
    it.half = Vec3(0.0, 0.0, cylinder->halfLength);
  } else if (const auto* convex = dynamic_cast<const coal::ConvexBase*>(&shape)) {
    it.kind = Profile::kConvex;
    it.vertices.resize(3, convex->num_points);
    for (unsigned int i = 0; i < convex->num_points; ++i) it.vertices.col(i) = (*convex->points)[i];
  }
  return it;
}

// the point of the shape least along the unit u, both in the shape's frame [m]: a box's
// corner, or the middle of its edge or face where u is flat along its axes (to kFlat, as
// coal's support), a capsule's or cylinder's end likewise, a convex's first vertex of the
// least height
Vec3 lowest(const Profile& shape, const Vec3& u) {
  auto side = [&](int i) {
    return u[i] < -kFlat ? shape.half[i] : u[i] > kFlat ? -shape.half[i] : 0.0;
  };
  switch (shape.kind) {
    case Profile::kSphere:
      return -shape.radius * u;
    case Profile::kBox:
      return Vec3(side(0), side(1), side(2));
    case Profile::kCapsule:
      return Vec3(0.0, 0.0, side(2)) - shape.radius * u;
    case Profile::kCylinder: {
      const double across = u.head<2>().norm();
      Vec3 rim(0.0, 0.0, side(2));
      if (across > kFlat) rim.head<2>() = -shape.radius / across * u.head<2>();
      return rim;
    }
    case Profile::kConvex: {
      Eigen::Index least = 0;
      double height = u.dot(shape.vertices.col(0));
      for (Eigen::Index i = 1; i < shape.vertices.cols(); ++i) {
        const double h = u.dot(shape.vertices.col(i));
        if (h < height) {
          height = h;
          least = i;
        }
      }
      return shape.vertices.col(least);
    }
    case Profile::kOther:
      break;
  }
  throw std::logic_error("no lowest point for this shape");
}

// the shape of ``kind`` from its parameters [m]: sphere (r), box (x, y, z: its sides), capsule
// and cylinder (r, length along z), halfspace (n, d: the solid n.x <= d), convex (the hull of
// the points, x y z each)
std::shared_ptr<coal::CollisionGeometry> make_shape(const std::string& kind, const VectorXd& p) {
  auto needs = [&](Eigen::Index n) {
    if (p.size() != n)
      throw std::invalid_argument("a " + kind + " takes " + std::to_string(n) +
                                  " parameters, got " + std::to_string(p.size()));
  };
  if (kind == "sphere") {
    needs(1);
    return std::make_shared<coal::Sphere>(p[0]);
  }
  if (kind == "box") {
    needs(3);
    return std::make_shared<coal::Box>(p[0], p[1], p[2]);
  }
  if (kind == "capsule") {
    needs(2);
    return std::make_shared<coal::Capsule>(p[0], p[1]);
  }
  if (kind == "cylinder") {
    needs(2);
    return std::make_shared<coal::Cylinder>(p[0], p[1]);
  }
  if (kind == "halfspace") {
    needs(4);
    return std::make_shared<coal::Halfspace>(Vec3(p[0], p[1], p[2]), p[3]);
  }
  if (kind == "convex") {
    if (p.size() < 12 || p.size() % 3)
      throw std::invalid_argument("a convex takes 4 points or more, x y z each");
    auto points = std::make_shared<std::vector<coal::Vec3s>>();
    for (Eigen::Index i = 0; i < p.size(); i += 3)
      points->emplace_back(p[i], p[i + 1], p[i + 2]);
    const auto n = static_cast<unsigned int>(points->size());
    return std::shared_ptr<coal::CollisionGeometry>(
        coal::ConvexBase::convexHull(points, n, false, ""));
  }
  throw std::invalid_argument("no shape '" + kind +
                              "' (sphere, box, capsule, cylinder, halfspace, convex)");
}

// the shape, with its bounding sphere for the broadphase
std::shared_ptr<const coal::CollisionGeometry> shape(const std::string& kind,
                                                     const VectorXd& p) {
  auto made = make_shape(kind, p);
  made->computeLocalAABB();
  return made;
}

// where GJK starts a pair's query: where its last one ended (coal's defaults before the first)
struct Guess {
  coal::Vec3s direction = coal::Vec3s(1, 0, 0);
  coal::support_func_guess_t support = coal::support_func_guess_t::Zero();
};

class CollisionLimit : public RowLimit {
 public:
  CollisionLimit(std::vector<Body> bodies, std::vector<std::pair<int, int>> pairs,
                 VectorXd qdot_max, double influence_, double safety_, double gain_)
      : RowLimit(2 * static_cast<int>(pairs.size())), influence(influence_), safety(safety_),
        gain(gain_), bodies_(std::move(bodies)), pairs_(std::move(pairs)),
        qdot_max_(std::move(qdot_max)), last_(pairs_.size()), other_(pairs_.size()),
        known_(pairs_.size()), guesses_(pairs_.size()),
        point_(std::make_shared<coal::Sphere>(0.0)) {
    for (const Body& body : bodies_) {
      envelopes_.push_back(envelope(*body.shape));
      profiles_.push_back(profile(*body.shape));
      const Profile& it = profiles_.back();
      capsules_.push_back(it.kind == Profile::kCylinder
                              ? shape("capsule", Eigen::Vector2d(it.radius, 2.0 * it.half[2]))
                              : nullptr);
    }
    poses_.resize(bodies_.size());
    centres_.resize(bodies_.size());
    if (!(safety < influence))
      throw std::invalid_argument("the safety distance must be below the influence distance");
    for (const auto& [a, b] : pairs_)
      if (a < 0 || b < 0 || a >= static_cast<int>(bodies_.size()) ||
          b >= static_cast<int>(bodies_.size()) || a == b)
        throw std::invalid_argument("a pair names two different bodies of the list");
    for (const auto& [a, b] : pairs_) {
      const auto* shape_a = bodies_[a].shape.get();
      const auto* shape_b = bodies_[b].shape.get();
      Queries pair{{shape_a, shape_b}, {point_.get(), shape_b}, {}, {}};
      if (capsules_[a] || capsules_[b])
        pair.rounded.emplace(capsules_[a] ? capsules_[a].get() : shape_a,
                             capsules_[b] ? capsules_[b].get() : shape_b);
      if (capsules_[b]) pair.point_rounded.emplace(point_.get(), capsules_[b].get());
      queries_.push_back(std::move(pair));
    }
    request_.enable_signed_distance = true;
    request_.gjk_initial_guess = coal::GJKInitialGuess::CachedGuess;
    // the witness points, and so the rows, are as exact as the distance only to a tolerance
    // well below coal's default 1e-6, whatever GJK starts from (docs/benchmarks.md)
    request_.gjk_tolerance = 1e-9;
  }
  // a copy that has seen no step (a pipeline's own)
  std::unique_ptr<RowLimit> copy() const override {
    auto fresh = std::make_unique<CollisionLimit>(*this);
    for (auto& last : fresh->last_) last.reset();
    for (auto& other : fresh->other_) other.reset();
    for (auto& known : fresh->known_) known.reset();
    for (auto& guess : fresh->guesses_) guess = {};
    return fresh;
  }

  struct Witness {
    double d;
    Vec3 p_a, p_b, n;
  };

  // rows 2k and 2k + 1 for pair k: its witness now, and the latest point of body a kApart or
  // more from it that was its witness (two ends of a bar along a floor take turns as the
  // witness: held one at a time, the other would sink a step each turn); a pair's memory of its
  // witnesses lasts while it is within d_i
  void rows(State& state, const VectorXd&, double, Eigen::Ref<MatrixXd> C,
            Eigen::Ref<VectorXd> l, Eigen::Ref<VectorXd> u) override {
    for (size_t i = 0; i < bodies_.size(); ++i) {
      poses_[i] = placement(state, static_cast<int>(i));
      centres_[i] = poses_[i].act(envelopes_[i].centre);
    }
    for (size_t k = 0; k < pairs_.size(); ++k) {
      const auto [a, b] = pairs_[k];
      const pinocchio::SE3 &on_a = poses_[a], &on_b = poses_[b];
      const bool far = broadphase && surely_far(k);
      const Witness now = far ? Witness{} : witness(k, false, on_a, on_b, guesses_[k][0]);
      if (!far)
        known_[k] = Known{now.d, centres_[a], centres_[b], on_a.rotation(), on_b.rotation()};
      if (far || now.d >= influence) {
        last_[k].reset();
        other_[k].reset();
        free_row(C.row(2 * k), l[2 * k], u[2 * k]);
        free_row(C.row(2 * k + 1), l[2 * k + 1], u[2 * k + 1]);
        continue;
      }
      damper(state, a, b, now, C.row(2 * k), l[2 * k], u[2 * k]);
      const Vec3 here = on_a.actInv(now.p_a);
      if (last_[k] && !near(*last_[k], here)) other_[k] = last_[k];
      last_[k] = here;
      // a point near the witness would be a row near its row, which the solvers take badly
      if (other_[k] && !near(*other_[k], here)) {
        const pinocchio::SE3 at_point(Eigen::Matrix3d::Identity(), on_a.act(*other_[k]));
        damper(state, a, b, witness(k, true, at_point, on_b, guesses_[k][1]),
               C.row(2 * k + 1), l[2 * k + 1], u[2 * k + 1]);
      } else {
        free_row(C.row(2 * k + 1), l[2 * k + 1], u[2 * k + 1]);
      }
    }
  }

  // the pair's distance [m], witness points and normal from a to b at the state's q
  Witness witness(State& state, size_t k) {
    Guess fresh;
    const auto [a, b] = pairs_[k];
    return witness(k, false, placement(state, a), placement(state, b), fresh);
  }

  const double influence, safety, gain;  // d_i, d_s [m], xi [m/s]
  bool broadphase = true;  // skip the query of a pair surely at d_i or farther (surely_far)
  const std::vector<std::pair<int, int>>& pairs() const { return pairs_; }

  // along recorded configurations q (N+1, nq), as the step saw them, from a copy that has
  // seen no step: per sample the least distance [m] over the pairs and that pair's index, and
  // per step (the first N samples) the rows with a bound
  void along(State& state, const Eigen::Ref<const RowMatrix>& q, Eigen::Ref<VectorXd> least,
             Eigen::Ref<Eigen::VectorXi> closest, Eigen::Ref<Eigen::VectorXi> active) const {
    auto fresh = copy();
    MatrixXd C(n_rows, state.model.nv);
    VectorXd l(n_rows), u(n_rows);
    for (Eigen::Index k = 0; k < q.rows(); ++k) {
      state.update(q.row(k).transpose());
      if (k < active.size()) {
        fresh->rows(state, state.q, 0.0, C, l, u);
        active[k] = static_cast<int>((l.array() > -kInf).count());
      }
      least[k] = kInf;
      closest[k] = -1;
      for (size_t r = 0; r < pairs_.size(); ++r) {
        const double d = static_cast<CollisionLimit&>(*fresh).witness(state, r).d;
        if (d < least[k]) {
          least[k] = d;
          closest[k] = static_cast<int>(r);
        }
      }
    }
  }

 private:
  static bool near(const Vec3& p, const Vec3& q) { return (p - q).norm() <= kApart; }
  // whether pair k is at d_i or farther for sure, at this step's poses_ and centres_: its
  // envelopes' spheres lie that far apart, or the distance last queried less how far any point
  // of either body has moved since is that far, or their boxes lie that far apart along the
  // plane's normal or one of the boxes' six axes (cheapest first)
  bool surely_far(size_t k) const {
    const auto [a, b] = pairs_[k];
    const Envelope &ea = envelopes_[a], &eb = envelopes_[b];
    if (ea.plane && eb.plane) return false;
    const pinocchio::SE3 &on_a = poses_[a], &on_b = poses_[b];
    // the half-width of a box (half sides h, axes the columns of R) along the unit axis L
    auto reach = [](const Eigen::Matrix3d& R, const Vec3& h, const Vec3& L) {
      return (R.transpose() * L).cwiseAbs().dot(h);
    };
    if (ea.plane || eb.plane) {
      const auto& [plane, on_plane, box, on_box, centre] =
          ea.plane ? std::tie(ea, on_a, eb, on_b, centres_[b])
                   : std::tie(eb, on_b, ea, on_a, centres_[a]);
      const Vec3 n = on_plane.rotation() * plane.centre;
      const double offset = plane.radius + n.dot(on_plane.translation());
      return n.dot(centre) - offset - reach(on_box.rotation(), box.half, n) >= influence;
    }
    const Vec3 gap = centres_[b] - centres_[a];
    if (gap.norm() - ea.radius - eb.radius >= influence) return true;
    if (known_[k]) {
      const Known& known = *known_[k];
      if (known.d - moved(a, known.c_a, known.R_a) - moved(b, known.c_b, known.R_b) >= influence)
        return true;
    }
    const Eigen::Matrix3d &Ra = on_a.rotation(), &Rb = on_b.rotation();
    for (int i = 0; i < 3; ++i) {
      for (const Vec3& L : {Vec3(Ra.col(i)), Vec3(Rb.col(i))})
        if (std::abs(L.dot(gap)) - reach(Ra, ea.half, L) - reach(Rb, eb.half, L) >= influence)
          return true;
    }
    return false;
  }
  // how far any point of body i (not a half-space) has moved since its envelope's centre was
  // at c0 and its rotation R0 [m] at most: the centre's path plus the sphere's radius times
  // |R - R0| (the 2-norm: 2 sin(angle / 2))
  double moved(int i, const Vec3& c0, const Eigen::Matrix3d& R0) const {
    const Envelope& e = envelopes_[i];
    const Eigen::Matrix3d& R = poses_[i].rotation();
    const double trace = R0.cwiseProduct(R).sum();  // of R0^T R
    return (centres_[i] - c0).norm() + e.radius * std::sqrt(std::max(3.0 - trace, 0.0));
  }
  // pair k's witness, of body a or of a point (``at_point``: its second row's) at placement
  // ``on_first`` against body b at ``on_second``: the distance [m], the witness points and the
  // normal from the first to the second; in closed form against a half-space (over_plane),
  // else by coal's query (its solver kept), GJK starting from ``guess`` and leaving its end
  // there (a pair's answer moves little from one step to the next)
  Witness witness(size_t k, bool at_point, const pinocchio::SE3& on_first,
                  const pinocchio::SE3& on_second, Guess& guess) {
    const auto [a, b] = pairs_[k];
    const Profile& first = at_point ? point_profile_ : profiles_[a];
    if (envelopes_[b].plane && first.kind != Profile::kOther)
      return over_plane(first, on_first, envelopes_[b], on_second, false);
    if (!at_point && envelopes_[a].plane && profiles_[b].kind != Profile::kOther)
      return over_plane(profiles_[b], on_second, envelopes_[a], on_first, true);
    // a cylinder is as near as its capsule where the capsule's witness lies on the
    // cylinder's side (that point is then the cylinder's nearest); GJK ends on a capsule's
    // segment in a few steps, on a cylinder's curved side only to its tolerance
    const Queries& pair = queries_[k];
    if (const auto& rounded = at_point ? pair.point_rounded : pair.rounded) {
      const Witness w = coal_witness(*rounded, on_first, on_second, guess);
      if (w.d > 0 && (at_point || on_side(a, on_first, w.p_a)) && on_side(b, on_second, w.p_b))
        return w;
    }
    return coal_witness(at_point ? pair.point : pair.exact, on_first, on_second, guess);
  }
  // coal's answer to ``query`` at the placements of its first and second shape, GJK starting
  // from ``guess`` and leaving its end there
  Witness coal_witness(const coal::ComputeDistance& query, const pinocchio::SE3& on_first,
                       const pinocchio::SE3& on_second, Guess& guess) {
    result_.clear();
    request_.cached_gjk_guess = guess.direction;
    request_.cached_support_func_guess = guess.support;
    const double d = query(transform(on_first), transform(on_second), request_, result_);
    guess = {result_.cached_gjk_guess, result_.cached_support_func_guess};
    return {d, result_.nearest_points[0], result_.nearest_points[1], result_.normal};
  }
  // whether point p [m] of body i at placement ``on`` lies on its side, within its length,
  // where it is a cylinder (any point of another body)
  bool on_side(int i, const pinocchio::SE3& on, const Vec3& p) const {
    const Profile& it = profiles_[i];
    return it.kind != Profile::kCylinder || std::abs(on.actInv(p)[2]) <= it.half[2] + kFlat;
  }
  // a shape's witness against a half-space (``plane``: its unit normal and offset in its own
  // frame), the first of the pair where ``plane_first``: the shape's point least along the
  // plane's normal n, at its height over the plane, and its foot on the plane; the normal from
  // the first to the second is n or -n
  static Witness over_plane(const Profile& shape, const pinocchio::SE3& on_shape,
                            const Envelope& plane, const pinocchio::SE3& on_plane,
                            bool plane_first) {
    const Vec3 n = on_plane.rotation() * plane.centre;
    const double offset = plane.radius + n.dot(on_plane.translation());
    const Vec3 p = on_shape.act(lowest(shape, on_shape.rotation().transpose() * n));
    const double d = n.dot(p) - offset;
    const Vec3 foot = p - d * n;
    if (plane_first) return {d, foot, p, n};
    return {d, p, foot, -n};
  }
  // the damper's row for a pair at witness w: free beyond d_i; inside d_s the pair separates
  // at half the speed the joints' velocity limits allow along it at most, or at xi if less
  // (a start deep inside would otherwise ask more than the joints can give)
  template <class Row>
  void damper(State& state, int a, int b, const Witness& w, Row row, double& low, double& high) {
    if (w.d >= influence) return free_row(row, low, high);
    row.setZero();
    add_rate(state, b, w.p_b, w.n, 1.0, row);
    add_rate(state, a, w.p_a, w.n, -1.0, row);
    const double reach = 0.5 * row.cwiseAbs().dot(qdot_max_);
    low = std::min(-gain * (w.d - safety) / (influence - safety), std::min(gain, reach));
    high = kInf;
  }
  template <class Row>
  static void free_row(Row row, double& low, double& high) {
    row.setZero();
    low = -kInf;
    high = kInf;
  }
  pinocchio::SE3 placement(State& state, int body) const {
    const Body& it = bodies_[body];
    return it.joint ? state.data.oMi[it.joint] * it.placement : it.placement;
  }
  static coal::Transform3s transform(const pinocchio::SE3& M) {
    return coal::Transform3s(M.rotation(), M.translation());
  }
  // adds ``sign`` n^T J_p to ``row`` (nv,): the rate along the unit n of point p [m] carried
  // by the body's joint, n.(v_0 + w x p) = n.v_0 + (p x n).w for each column of the joints
  // that move it (Pinocchio's world-frame joint Jacobians, data.J: v_0 the velocity of the
  // point at the world's origin)
  template <class Row>
  void add_rate(State& state, int body, const Vec3& p, const Vec3& n, double sign, Row& row) {
    const int joint = bodies_[body].joint;
    if (!joint) return;
    const Vec3 lever = p.cross(n);
    for (const auto support : state.model.supports[joint]) {
      const int first = state.model.idx_vs[support];
      for (int c = first; c < first + state.model.nvs[support]; ++c) {
        const auto column = state.data.J.col(c);
        row[c] += sign * (n.dot(column.head<3>()) + lever.dot(column.tail<3>()));
      }
    }
  }

  std::vector<Body> bodies_;
  std::vector<Envelope> envelopes_;  // bodies_'s, for the broadphase
  std::vector<Profile> profiles_;    // bodies_'s, for a half-space's distance to them
  std::vector<std::pair<int, int>> pairs_;
  VectorXd qdot_max_;  // (nv,) the joints' speed limits [m/s or rad/s], inf where none
  // each pair's witness on a at the last step and the latest one before that elsewhere on a,
  // in a's frame
  std::vector<std::optional<Vec3>> last_, other_;
  struct Known {  // a pair's distance [m] last queried, its envelopes' centres and rotations then
    double d;
    Vec3 c_a, c_b;
    Eigen::Matrix3d R_a, R_b;
  };
  std::vector<std::optional<Known>> known_;
  std::vector<std::array<Guess, 2>> guesses_;  // each pair's, for its two rows
  // a pair's queries, each with coal's solver for its two shapes kept (coal::distance makes
  // one a call): of a against b and of a point against b; and the same with the cylinders
  // among those shapes as capsules, where there is one
  struct Queries {
    coal::ComputeDistance exact, point;
    std::optional<coal::ComputeDistance> rounded, point_rounded;
  };
  std::vector<Queries> queries_;
  // each body's capsule of the same radius and length where it is a cylinder, else null
  std::vector<std::shared_ptr<const coal::CollisionGeometry>> capsules_;
  std::vector<pinocchio::SE3> poses_;  // each body's pose at this step
  std::vector<Vec3> centres_;          // its envelope's centre in the world
  std::shared_ptr<const coal::Sphere> point_;  // a point, as coal's shape
  Profile point_profile_ = profile(*point_);
  coal::DistanceRequest request_;
  coal::DistanceResult result_;
};

const Bound python_face([](nb::module_& m) {
  nb::class_<CollisionLimit, RowLimit>(
      m, "CollisionLimit",
      "a row per pair of bodies: n^T (J_b(p_b) - J_a(p_a)) qd >= -gain (d - safety) / "
      "(influence - safety) where the pair is nearer than ``influence`` [m]")
      .def("__init__",
           [](CollisionLimit* limit, const std::vector<std::string>& kinds,
              const std::vector<VectorXd>& parameters, const std::vector<int>& joints,
              const std::vector<Eigen::Matrix4d>& placements,
              std::vector<std::pair<int, int>> pairs, VectorXd qdot_max, double influence,
              double safety, double gain) {
             const size_t n = kinds.size();
             if (parameters.size() != n || joints.size() != n || placements.size() != n)
               throw std::invalid_argument("a body needs a kind, parameters, a joint and a "
                                           "placement");
             std::vector<Body> bodies;
             for (size_t i = 0; i < n; ++i)
               bodies.push_back({shape(kinds[i], parameters[i]), joints[i],
                                 pinocchio::SE3(placements[i])});
             new (limit) CollisionLimit(std::move(bodies), std::move(pairs),
                                        std::move(qdot_max), influence, safety, gain);
           },
           nb::arg("kinds"), nb::arg("parameters"), nb::arg("joints"), nb::arg("placements"),
           nb::arg("pairs"), nb::arg("qdot_max"), nb::arg("influence"), nb::arg("safety"),
           nb::arg("gain"),
           "bodies i (a shape ``kinds[i]`` of ``parameters[i]`` on joint ``joints[i]``, 0 the "
           "world, at the (4, 4) ``placements[i]`` in its frame) and the ``pairs`` of them kept "
           "apart; ``qdot_max`` (nv,) the joints' speed limits, inf where none")
      .def_ro("influence", &CollisionLimit::influence, "d_i [m]")
      .def_ro("safety", &CollisionLimit::safety, "d_s [m]")
      .def_ro("gain", &CollisionLimit::gain, "xi [m/s]")
      .def_prop_ro("pairs", &CollisionLimit::pairs)
      .def_rw("broadphase", &CollisionLimit::broadphase,
              "skip the distance query of a pair surely at the influence distance or farther "
              "(its bounding spheres and boxes, or its last distance less the motion since; "
              "the rows are the same either way)")
      .def(
          "along",
          [](const CollisionLimit& c, State& state, const Eigen::Ref<const RowMatrix>& q) {
            const Eigen::Index n = q.rows();
            if (n < 1 || q.cols() != state.model.nq)
              throw nb::value_error("q must be (N+1, nq), N+1 >= 1");
            VectorXd least(n);
            Eigen::VectorXi closest(n), active(n - 1);
            {
              nb::gil_scoped_release free;
              c.along(state, q, least, closest, active);
            }
            return nb::make_tuple(least, closest, active);
          },
          nb::arg("state"), nb::arg("q"),
          "(least (N+1,) [m], closest (N+1,), active_rows (N,)) along recorded configurations q "
          "(N+1, nq) from a limit that has seen no step: per sample the least distance over "
          "the pairs and that pair's index, per step the rows with a bound")
      .def(
          "witnesses",
          [](CollisionLimit& c, State& state) {
            const int n = static_cast<int>(c.pairs().size());
            VectorXd d(n);
            RowMatrix p_a(n, 3), p_b(n, 3), normal(n, 3);
            for (int r = 0; r < n; ++r) {
              const auto w = c.witness(state, static_cast<size_t>(r));
              d[r] = w.d;
              p_a.row(r) = w.p_a;
              p_b.row(r) = w.p_b;
              normal.row(r) = w.n;
            }
            return nb::make_tuple(d, p_a, p_b, normal);
          },
          nb::arg("state"),
          "(d (pairs,) [m], p_a, p_b (pairs, 3) [m], n (pairs, 3)) at the state's q: each "
          "pair's signed distance, its witness points and the unit normal from a to b");
});

}  // namespace
}  // namespace prrr
