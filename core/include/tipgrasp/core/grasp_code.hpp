#pragma once
/// The grasp code C of the paper (Eq. 1), generalized to f fingertips.
///
/// C = (w·‖p_i − p_j‖ for all i<j in lexicographic order, then ‖n_i − n_j‖ for all i<j in the same order).
/// For f = 3 the pair order is (1,2), (1,3), (2,3). The code is invariant to rigid transforms of all contacts
/// and to flipping every normal. The position weight w (1/m) is the only place where positions are scaled
/// against normals; w = 1 reproduces Eq. 1 with positions in metres.

#include <Eigen/Core>
#include <span>
#include <utility>
#include <vector>

#include "tipgrasp/core/types.hpp"

namespace tipgrasp {

struct GraspCodeOptions {
  /// Multiplies every position distance (units 1/m, so the code is dimensionless). Default 1: Eq. 1 as
  /// printed.
  double position_weight = 1.0;
};

/// A grasp code: 2·f(f−1)/2 = f(f−1) entries, positions first, then normals.
struct GraspCode {
  Eigen::VectorXd values;

  std::size_t size() const { return static_cast<std::size_t>(values.size()); }
  /// Number of fingertips f the code was computed for.
  std::size_t numFingertips() const;
};

/// The pairs (i, j), i<j, in the order the code lists them.
std::vector<std::pair<int, int>> graspCodePairs(int num_fingertips);

/// Computes C for f ≥ 2 contacts (throws InvalidArgument for fewer, or for non-finite input).
GraspCode computeGraspCode(std::span<const Contact> contacts, const GraspCodeOptions& options = {});

inline GraspCode computeGraspCode(const FingertipGrasp& grasp, const GraspCodeOptions& options = {}) {
  return computeGraspCode(std::span<const Contact>(grasp.contacts), options);
}

}  // namespace tipgrasp
