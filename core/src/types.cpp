#include "tipgrasp/core/types.hpp"

namespace tipgrasp {

Contact transform(const Pose& X_AB, const Contact& c_B) {
  return Contact{X_AB * c_B.p, X_AB.linear() * c_B.n};
}

}  // namespace tipgrasp
