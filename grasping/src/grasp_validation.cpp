#include "tipgrasp/grasping/grasp_validation.hpp"

#include <fcl/fcl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "tipgrasp/kinematics/fcl_geometry.hpp"
#include "tipgrasp/kinematics/forward_kinematics.hpp"

namespace tipgrasp::grasping {
namespace {

// FCL's deepest contact of `shape` at X_OS with the object, from at most `max_contacts` contacts. With few,
// a link deep in a finely meshed scan can be reported shallower than it is (rivella's palm: 8 mm for a
// 3 cm overlap with 64); validate() keeps 64 (its verdicts as before) but first rejects a link on the
// samples' bound, which catches those.
constexpr std::size_t kValidationContacts = 64, kAllContacts = std::size_t{1} << 20;
double penetration(const fcl::CollisionGeometryd* shape, const Pose& X_OS, const ObjectModel& object,
                   std::size_t max_contacts) {
  fcl::CollisionRequestd request(max_contacts, true);
  fcl::CollisionResultd result;
  if (fcl::collide(shape, X_OS, object.collisionGeometry().get(), Pose::Identity(), request, result) == 0)
    return 0.0;
  double depth = 0.0;
  for (std::size_t i = 0; i < result.numContacts(); ++i)
    depth = std::max(depth, result.getContact(i).penetration_depth);
  return std::max(depth, 1e-12);  // touching counts as (a hair of) penetration
}

// `shape` eroded so far that an object piece that misses the eroded shape could be pushed out of the whole
// shape by a translation of at most `allowance`: then FCL's contact with that piece (a triangle of the mesh,
// a voxel of a cloud's octree, each convex) is at most `allowance` deep. Why: a convex piece P that misses
// the convex eroded shape E has a separating plane, of unit normal n, with P on its far side; moving P along
// n by h_S(n) − h_E(n) (the difference of the support functions of the shape and E) then clears the shape.
// That difference is Σ s|n_i| ≤ √3 s for a box shrunk by s on every face, s (|n_xy| + |n_z|) ≤ √2 s for a
// cylinder shrunk by s in radius and half-length, and s for a sphere shrunk by s; s is chosen so that the
// bound is `allowance`. Null for a mesh shape, or when the eroded shape would be empty (no such test).
std::unique_ptr<fcl::CollisionGeometryd> erodedShape(const kinematics::CollisionShape& shape,
                                                     double allowance) {
  using Type = kinematics::CollisionShape::Type;
  std::unique_ptr<fcl::CollisionGeometryd> g;
  switch (shape.type) {
    case Type::Box: {
      const Eigen::Vector3d side = shape.size - Eigen::Vector3d::Constant(2.0 * allowance / std::sqrt(3.0));
      if (side.minCoeff() > 0) g = std::make_unique<fcl::Boxd>(side.x(), side.y(), side.z());
      break;
    }
    case Type::Cylinder: {
      const double s = allowance / std::sqrt(2.0), radius = shape.size.x() - s,
                   length = shape.size.y() - 2 * s;
      if (radius > 0 && length > 0) g = std::make_unique<fcl::Cylinderd>(radius, length);
      break;
    }
    case Type::Sphere:
      if (shape.size.x() > allowance) g = std::make_unique<fcl::Sphered>(shape.size.x() - allowance);
      break;
    case Type::Mesh:
      break;
  }
  if (g) g->computeLocalAABB();
  return g;
}

// Whether `shape` at X_OS (object frame) may penetrate the object deeper than `allowance`: false when its
// eroded shape (erodedShape) meets no piece of the object's collision geometry, which FCL decides without
// contacts (a first intersecting piece ends the search). A link whose pad touches the surface, as every
// candidate's do, otherwise needs FCL's contacts with every triangle it overlaps (64 at most), ~4x the cost.
bool mayPenetrateDeeper(const kinematics::CollisionShape& shape, const Pose& X_OS, const ObjectModel& object,
                        double allowance) {
  const auto eroded = erodedShape(shape, allowance);
  if (!eroded) return true;
  fcl::CollisionRequestd request(1, false);
  fcl::CollisionResultd result;
  return fcl::collide(eroded.get(), X_OS, object.collisionGeometry().get(), Pose::Identity(), request,
                      result) > 0;
}

// A lower bound on how deep `shape` at X_OS (object frame) is in the object: the deepest surface sample
// inside it, measured from the shape's boundary. Any point of the object inside the shape at depth d means
// the two cannot be separated by a translation shorter than d, so the penetration depth is at least d.
// 0 for a mesh shape (no bound). For a model without a mesh (a cloud) it is the penetration: the deepest
// of the cloud's points inside the shape. Stops at the first sample deeper than `stop_above`.
double sampleDepthBound(const kinematics::CollisionShape& shape, const Pose& X_OS, const ObjectModel& object,
                        double stop_above) {
  const Eigen::Matrix3d R_SO = X_OS.linear().transpose();
  const Eigen::Vector3d t = X_OS.translation();
  using Type = kinematics::CollisionShape::Type;
  switch (shape.type) {
    case Type::Box: {
      const Eigen::Vector3d half = 0.5 * shape.size;
      return object.deepestSurfaceSample(
          t, half.norm(),
          [&](const Eigen::Vector3d& p) { return (half - (R_SO * (p - t)).cwiseAbs()).minCoeff(); },
          stop_above);
    }
    case Type::Cylinder: {
      const double radius = shape.size.x(), half_length = 0.5 * shape.size.y();
      return object.deepestSurfaceSample(
          t, std::hypot(radius, half_length),
          [&](const Eigen::Vector3d& p) {
            const Eigen::Vector3d x = R_SO * (p - t);
            return std::min(radius - x.head<2>().norm(), half_length - std::abs(x.z()));
          },
          stop_above);
    }
    case Type::Sphere:
      return object.deepestSurfaceSample(
          t, shape.size.x(), [&](const Eigen::Vector3d& p) { return shape.size.x() - (p - t).norm(); },
          stop_above);
    case Type::Mesh:
      return 0.0;
  }
  return 0.0;
}

}  // namespace

Json toJson(const ValidationOptions& o) {
  return Json{{"max_position_error_m", o.max_position_error},
              {"max_normal_angle_rad", o.max_normal_angle},
              {"fingertip_link_penetration_m", o.fingertip_link_penetration},
              {"other_link_penetration_m", o.other_link_penetration},
              {"quality", toJson(o.quality)},
              {"scene_penetration_m", o.scene_penetration},
              {"min_q1", o.min_q1}};
}

const char* toString(ValidationFailure f) {
  switch (f) {
    case ValidationFailure::None:
      return "none";
    case ValidationFailure::PositionError:
      return "position_error";
    case ValidationFailure::NormalMisaligned:
      return "normal_misaligned";
    case ValidationFailure::SelfCollision:
      return "self_collision";
    case ValidationFailure::NotForceClosure:
      return "not_force_closure";
    case ValidationFailure::ObjectPenetration:
      return "object_penetration";
    case ValidationFailure::SceneCollision:
      return "scene_collision";
    case ValidationFailure::LowQuality:
      return "low_quality";
  }
  return "unknown";
}

GraspValidator::GraspValidator(const kinematics::HandModel& hand,
                               const kinematics::SelfCollisionChecker& checker)
    : hand_(&hand), checker_(&checker) {
  for (const auto& f : hand.fingertips()) {
    int link = f.link;
    while (hand.links()[link].collision.empty() && hand.links()[link].parent_joint >= 0)
      link = hand.joints()[hand.links()[link].parent_joint].parent_link;
    fingertip_links_.push_back(link);
  }
  is_fingertip_link_.assign(hand.links().size(), false);
  for (const int l : fingertip_links_) is_fingertip_link_[static_cast<std::size_t>(l)] = true;
  for (const bool tips : {false, true})
    for (std::size_t l = 0; l < hand.links().size(); ++l)
      if (!hand.links()[l].collision.empty() && is_fingertip_link_[l] == tips)
        penetration_order_.push_back(static_cast<int>(l));
  link_shapes_.resize(hand.links().size());
  for (std::size_t l = 0; l < hand.links().size(); ++l)
    for (const auto& shape : hand.links()[l].collision)
      link_shapes_[l].push_back(kinematics::makeFclGeometry(shape));
}

namespace {

using LinkShapes = std::vector<std::vector<std::shared_ptr<fcl::CollisionGeometry<double>>>>;

// The deepest depth_of(shape, its FCL geometry, X_O_shape) over link l's collision shapes, data holding the
// hand's forward kinematics and the hand at X_OH.
template <typename Depth>
double linkDeepest(const kinematics::HandModel& hand, const LinkShapes& link_shapes, std::size_t l,
                   const kinematics::HandData& data, const Pose& X_OH, const Depth& depth_of) {
  const auto& shapes = hand.links()[l].collision;
  double depth = 0.0;
  for (std::size_t k = 0; k < shapes.size(); ++k)
    depth = std::max(depth, depth_of(shapes[k], *link_shapes[l][k], X_OH * data.X_HL[l] * shapes[k].X_LS));
  return depth;
}

// linkDeepest of every link with the hand at (q, X_OH).
template <typename Depth>
std::vector<double> perLinkDeepest(const kinematics::HandModel& hand, const LinkShapes& link_shapes,
                                   const Eigen::VectorXd& q, const Pose& X_OH, const Depth& depth_of) {
  kinematics::HandData data(hand);
  kinematics::forwardKinematics(hand, q, data);
  std::vector<double> depth(hand.links().size(), 0.0);
  for (std::size_t l = 0; l < hand.links().size(); ++l)
    depth[l] = linkDeepest(hand, link_shapes, l, data, X_OH, depth_of);
  return depth;
}

}  // namespace

std::vector<double> GraspValidator::linkPenetrations(const ObjectModel& object, const Eigen::VectorXd& q,
                                                     const Pose& X_OH) const {
  return perLinkDeepest(*hand_, link_shapes_, q, X_OH,
                        [&](const kinematics::CollisionShape&, const fcl::CollisionGeometryd& geometry,
                            const Pose& X_OS) { return penetration(&geometry, X_OS, object, kAllContacts); });
}

std::vector<double> GraspValidator::linkSampleDepths(const ObjectModel& object, const Eigen::VectorXd& q,
                                                     const Pose& X_OH) const {
  return perLinkDeepest(
      *hand_, link_shapes_, q, X_OH,
      [&](const kinematics::CollisionShape& shape, const fcl::CollisionGeometryd&, const Pose& X_OS) {
        return sampleDepthBound(shape, X_OS, object, std::numeric_limits<double>::infinity());
      });
}

std::vector<bool> GraspValidator::linkMayPenetrate(const ObjectModel& object, const Eigen::VectorXd& q,
                                                   const Pose& X_OH, const ValidationOptions& o) const {
  kinematics::HandData data(*hand_);
  kinematics::forwardKinematics(*hand_, q, data);
  std::vector<bool> may(hand_->links().size(), false);
  for (std::size_t l = 0; l < hand_->links().size(); ++l) {
    const double allowance = is_fingertip_link_[l] ? o.fingertip_link_penetration : o.other_link_penetration;
    for (const auto& shape : hand_->links()[l].collision)
      if (mayPenetrateDeeper(shape, X_OH * data.X_HL[l] * shape.X_LS, object, allowance)) may[l] = true;
  }
  return may;
}

std::vector<double> GraspValidator::sceneLinkPenetrations(const SceneObstacles& scene,
                                                          const Eigen::VectorXd& q, const Pose& X_OH) const {
  return perLinkDeepest(*hand_, link_shapes_, q, X_OH,
                        [&](const kinematics::CollisionShape&, const fcl::CollisionGeometryd& geometry,
                            const Pose& X_OS) { return scene.penetration(geometry, X_OS); });
}

// Link penetration (data holds the hand's forward kinematics at q), the pad links last: a rejected hand
// mostly has a finger's middle link or the palm in the object. True if a link penetrates deeper than its
// allowance (r's deepest link and depth set). Three passes over the links' shapes, each up to the first
// link over its allowance unless all_checks (which skips the second):
// 1. Which shapes may penetrate deeper than their allowance at all: those whose eroded shape meets the
//    object (mayPenetrateDeeper, FCL without contacts). A valid grasp's shapes, pads included, mostly clear
//    it, and then cost no contacts.
// 2. Of those, the cheap bound from the surface samples (a kd-tree walk that stops at the first sample too
//    deep; far cheaper than FCL's mesh contacts on a hand deep in the object): a link it finds over its
//    allowance penetrates by at least that much, whatever FCL would add. A cleared shape has no such
//    sample (one deeper than the allowance lies inside the eroded shape, so its triangle meets it).
// 3. FCL's contacts for the rest. (FCL's depth of a mesh triangle is measured along the direction between
//    the triangle's and the shape's centres, not the shortest separation: with a large triangle it can
//    exceed the allowance for a shape whose eroded shape clears the object; such a shape passes.
//    Evidence for both bounds: bench/results/INDEX.md.)
bool GraspValidator::objectPenetrates(const ObjectModel& object, const kinematics::HandData& data,
                                      const Pose& X_OH, const ValidationOptions& o, bool all_checks,
                                      ValidationResult& r) const {
  struct Shape {
    int link;
    std::size_t index;
    Pose X_OS;
    double allowance;
  };
  std::vector<Shape> suspects;
  for (const int l : penetration_order_) {
    const auto lu = static_cast<std::size_t>(l);
    const double allowance =
        (is_fingertip_link_[lu] ? o.fingertip_link_penetration : o.other_link_penetration) +
        object.collisionMargin();
    const auto& shapes = hand_->links()[lu].collision;
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const Pose X_OS = X_OH * data.X_HL[lu] * shapes[k].X_LS;
      if (mayPenetrateDeeper(shapes[k], X_OS, object, allowance)) suspects.push_back({l, k, X_OS, allowance});
    }
  }
  const auto& links = hand_->links();
  // The samples' bounds of the first pass, each exact unless over its allowance (-1: not computed).
  std::vector<double> bounds(suspects.size(), -1.0);
  if (!all_checks)
    for (std::size_t i = 0; i < suspects.size(); ++i) {
      const auto& sh = suspects[i];
      const double bound = sampleDepthBound(links[static_cast<std::size_t>(sh.link)].collision[sh.index],
                                            sh.X_OS, object, sh.allowance);
      bounds[i] = bound;
      if (bound > sh.allowance) {
        r.max_penetration = bound;
        r.deepest_link = links[static_cast<std::size_t>(sh.link)].name;
        return true;
      }
    }
  bool penetrates = false;
  for (std::size_t i = 0; i < suspects.size(); ++i) {
    const auto& sh = suspects[i];
    // A cloud's depth is its deepest point inside the shape (an octree voxel stands up to its diagonal
    // proud of the point that occupies it), the first pass's bound where it ran; a mesh's, and a mesh
    // shape's, is FCL's.
    const auto& shape = links[static_cast<std::size_t>(sh.link)].collision[sh.index];
    const double depth = object.hasMesh() || shape.type == kinematics::CollisionShape::Type::Mesh
                             ? penetration(link_shapes_[static_cast<std::size_t>(sh.link)][sh.index].get(),
                                           sh.X_OS, object, kValidationContacts)
                         : bounds[i] >= 0.0 ? bounds[i]
                                            : sampleDepthBound(shape, sh.X_OS, object,
                                                               std::numeric_limits<double>::infinity());
    if (depth > r.max_penetration) {
      r.max_penetration = depth;
      r.deepest_link = links[static_cast<std::size_t>(sh.link)].name;
    }
    if (depth > sh.allowance) {
      penetrates = true;
      if (!all_checks) break;
    }
  }
  return penetrates;
}

ValidationResult GraspValidator::validate(const ObjectModel& object, const Eigen::VectorXd& q,
                                          const Pose& X_OH, const std::vector<Contact>& contacts,
                                          const ValidationOptions& o, const SceneObstacles* scene,
                                          bool all_checks) const {
  ValidationResult r;
  auto fail = [&](ValidationFailure f) {
    if (r.failure == ValidationFailure::None) r.failure = f;
    return !all_checks;
  };
  kinematics::HandData data(*hand_);
  const auto tips_H = kinematics::fingertipContacts(*hand_, q, data);
  double e2 = 0, worst_angle = 0;
  for (std::size_t i = 0; i < tips_H.size(); ++i) {
    const Contact t = transform(X_OH, tips_H[i]);
    e2 += (t.p - contacts[i].p).squaredNorm();
    worst_angle = std::max(worst_angle, std::acos(std::clamp(-t.n.dot(contacts[i].n), -1.0, 1.0)));
    // Achieved contact: the surface sample nearest the fingertip.
    const Eigen::Index best = object.nearestSurfaceSample(t.p);
    r.achieved_contacts.push_back(
        Contact{object.surfacePoints().col(best), object.surfaceNormals().col(best)});
  }
  r.epsilon = std::sqrt(e2);
  if (r.epsilon > o.max_position_error && fail(ValidationFailure::PositionError)) return r;
  if (worst_angle > o.max_normal_angle && fail(ValidationFailure::NormalMisaligned)) return r;
  if (checker_->inCollision(data) && fail(ValidationFailure::SelfCollision)) return r;
  if (objectPenetrates(object, data, X_OH, o, all_checks, r) && fail(ValidationFailure::ObjectPenetration))
    return r;
  if (scene && !scene->empty()) {
    const auto scene_depth = sceneLinkPenetrations(*scene, q, X_OH);
    for (std::size_t l = 0; l < scene_depth.size(); ++l)
      if (scene_depth[l] > r.max_scene_penetration) {
        r.max_scene_penetration = scene_depth[l];
        r.deepest_scene_link = hand_->links()[l].name;
      }
    if (r.max_scene_penetration > o.scene_penetration && fail(ValidationFailure::SceneCollision)) return r;
  }
  // Q1 last (8 edges, ~30 µs by the polygon enumeration, bench_planner BM_Q1ForceClosure). With a floor,
  // first its upper bound over the 12 axis directions (~0.1 µs): below the floor decides LowQuality exactly.
  // (The facets that rays along the axes cross bound it tighter, but 12 rays cost as much as Q1 itself.)
  const auto W = contactWrenches(r.achieved_contacts, object.centerOfMass(), o.quality);
  if (!all_checks && o.min_q1 > 0.0 && q1UpperBound(W) < o.min_q1) {
    fail(ValidationFailure::LowQuality);
    return r;
  }
  r.quality = computeQ1(W, o.quality.cone_edges);
  if (!r.quality.force_closure)
    fail(ValidationFailure::NotForceClosure);
  else if (r.quality.q1 < o.min_q1)
    fail(ValidationFailure::LowQuality);
  return r;
}

}  // namespace tipgrasp::grasping
