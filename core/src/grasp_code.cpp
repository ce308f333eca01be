#include "tipgrasp/core/grasp_code.hpp"

#include <cmath>
#include <string>

#include "tipgrasp/core/error.hpp"

namespace tipgrasp {

std::size_t GraspCode::numFingertips() const {
  // size = f(f-1)  =>  f = (1 + sqrt(1 + 4 size)) / 2
  const double f = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * static_cast<double>(size())));
  return static_cast<std::size_t>(std::lround(f));
}

std::vector<std::pair<int, int>> graspCodePairs(int num_fingertips) {
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < num_fingertips; ++i)
    for (int j = i + 1; j < num_fingertips; ++j) pairs.emplace_back(i, j);
  return pairs;
}

GraspCode computeGraspCode(std::span<const Contact> contacts, const GraspCodeOptions& options) {
  const int f = static_cast<int>(contacts.size());
  if (f < 2)
    throw InvalidArgument(describeMismatch("computeGraspCode", "at least 2 contacts", std::to_string(f)));
  if (!std::isfinite(options.position_weight) || options.position_weight <= 0.0)
    throw InvalidArgument(describeMismatch("computeGraspCode", "a finite position_weight > 0",
                                           std::to_string(options.position_weight)));
  for (int i = 0; i < f; ++i) {
    if (!contacts[i].p.allFinite() || !contacts[i].n.allFinite())
      throw InvalidArgument(describeMismatch("computeGraspCode", "finite contact positions and normals",
                                             "a non-finite value in contact " + std::to_string(i)));
  }
  const int num_pairs = f * (f - 1) / 2;
  GraspCode code;
  code.values.resize(2 * num_pairs);
  int k = 0;
  for (int i = 0; i < f; ++i) {
    for (int j = i + 1; j < f; ++j, ++k) {
      code.values[k] = options.position_weight * (contacts[i].p - contacts[j].p).norm();
      code.values[num_pairs + k] = (contacts[i].n - contacts[j].n).norm();
    }
  }
  return code;
}

}  // namespace tipgrasp
