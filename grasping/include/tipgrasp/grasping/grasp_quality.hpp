#pragma once
/// The Ferrari–Canny grasp quality Q1 (paper Sec. III-A; docs/design.md "Conventions").
///
/// Each contact's friction cone is a pyramid of k edges f_ij = −n_i + μ (cos φ_j t1 + sin φ_j t2), n_i the
/// OUTWARD surface normal (the force pushes into the object). The wrench of an edge is w = [f; λ (p − c) ×
/// f], c the centre (the object's centre of mass). Q1 is the distance from the origin to the nearest facet of
/// the convex hull of all wrenches when the origin is strictly inside, else 0 and not force closure.
///
/// Defaults (the one place they are stated; every result prints the values it used):
///   μ = 1.0 (the HFTS reference while searching; it validates with μ = 2), k = 8 edges,
///   λ = 1 (HFTS reference; GraspIt uses 1/r_max — the planner can set that per object),
///   edges unnormalized (unit normal component, as in the HFTS reference).

#include <Eigen/Core>
#include <span>
#include <vector>

#include "tipgrasp/core/json.hpp"
#include "tipgrasp/core/types.hpp"

namespace tipgrasp::grasping {

struct GraspQualityOptions {
  /// Coulomb friction coefficient μ ≥ 0.
  double friction_coefficient = 1.0;
  /// Number of friction-pyramid edges k ≥ 3.
  int cone_edges = 8;
  /// Torque scale λ (1/m) > 0: torques are λ (p − c) × f.
  double torque_scale = 1.0;
  /// false: every edge has unit normal component (length sqrt(1 + μ²)); true: every edge has unit length.
  bool normalize_edges = false;
};

struct GraspQuality {
  /// Distance from the origin to the nearest facet of the wrench hull; 0 unless force closure.
  double q1 = 0.0;
  /// The origin lies strictly inside the hull.
  bool force_closure = false;
  /// Unit outward normals of the (up to kWeakDirections) nearest facets, nearest first; empty unless force
  /// closure: the wrench directions the grasp resists worst. For any other wrench set W', max_i u·w'_i over
  /// each such u bounds its Q1 from above (used to prune a search).
  static constexpr int kWeakDirections = 6;
  std::vector<Eigen::Matrix<double, 6, 1>> weakest_directions;
};

/// Q1 of point contacts with friction (three contacts: the polygon enumeration below, else qhull).
/// Thread-safe (reentrant qhull). Contacts and centre share one frame.
/// Throws InvalidArgument for non-finite input, fewer than 1 contact, or invalid options.
GraspQuality computeQ1(std::span<const Contact> contacts, const Eigen::Vector3d& centre,
                       const GraspQualityOptions& options = {});

/// The 6 × (k·f) wrenches used by computeQ1 (for tests and diagnostics).
Eigen::Matrix<double, 6, Eigen::Dynamic> contactWrenches(std::span<const Contact> contacts,
                                                         const Eigen::Vector3d& centre,
                                                         const GraspQualityOptions& options = {});

/// Q1 of given wrenches (the columns of W, e.g. from contactWrenches), by qhull's general 6-D hull.
GraspQuality computeQ1(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W);

/// Q1 of wrenches laid out as contactWrenches lays them out, `edges_per_contact` columns per contact in order
/// around each pyramid. Three contacts take an exact enumeration of the facets of the hull of three planar
/// polygons (each contact's wrenches are a polygon in a 3-D subspace of wrench space) instead of a general
/// hull; any other count, or a W without that structure (μ = 0, collinear contacts), takes qhull. Both give
/// the same Q1 and force closure up to rounding; the nearest facets' normals may come in another order
/// when two facets are equally near.
GraspQuality computeQ1(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W, int edges_per_contact);

/// A cheap upper bound of Q1 (no hull): Q1 = min over unit u of max_i u·w_i, so the 12 axis directions ±e_k
/// bound it from above; 0 when some axis has every wrench on one side. Exact pruning for searches that only
/// accept improvements.
double q1UpperBound(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W);

struct FacetAlongRay {
  /// max_i û·w_i for the unit direction û below: an upper bound of Q1 (0 when every wrench lies on one side).
  double bound = 0.0;
  /// The unit direction û. When the search ended at a vertex of the polar polytope it is the outward normal
  /// of the hull facet that the ray from the origin along u0 crosses, and bound is that facet's distance.
  Eigen::Matrix<double, 6, 1> direction = Eigen::Matrix<double, 6, 1>::Zero();
  /// The ray along u0 never leaves the hull's polar: the origin is not strictly inside, Q1 = 0 exactly.
  bool outside = false;
  int pivots = 0;
};

/// A tight upper bound of Q1 without a hull: maximizes u0·y over the polar {y : w_i·y ≤ 1} by a small
/// simplex method (Bland's rule, at most `max_pivots` pivots) from y = 0; at its optimum y*, the facet with
/// normal y*/|y*| at distance 1/|y*| is the one the ray along u0 crosses. Whatever y it stops at, the bound
/// it returns is recomputed as max_i û·w_i, so it is a valid bound even when stopped early. From W's own
/// weakest facet normal it returns Q1 itself. u0 need not be unit; a zero or non-finite u0 gives no bound
/// (∞). When the pivots meet a singular basis (linearly dependent wrenches) it stops at the vertex reached,
/// or returns u0's own bound, max_i û0·w_i.
FacetAlongRay q1UpperBoundAlong(const Eigen::Matrix<double, 6, Eigen::Dynamic>& W,
                                const Eigen::Matrix<double, 6, 1>& u0, int max_pivots = 24);

/// {"friction_coefficient", "cone_edges", "torque_scale", "normalize_edges"}
Json toJson(const GraspQualityOptions& options);

}  // namespace tipgrasp::grasping
