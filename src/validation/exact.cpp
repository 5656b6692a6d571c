#include "dexelmill/validation/exact.hpp"

#include <cmath>

namespace dexelmill::analysis {

double ExactSlot::chip(int j, double theta) const noexcept {
  const double phi = theta + tool.angle[j];
  const double c = std::cos(phi);  // g(phi) of Eq. (11): in cut while cos(phi) > 0
  if (c <= 0.0) return 0.0;
  // The pitch in front: tooth j + 1 (at the larger angle) passed here first, one pitch earlier.
  const double pitch = tool.teeth == 1 ? 2.0 * kPi
                       : j + 1 < tool.teeth ? tool.angle[j + 1] - tool.angle[j]
                                            : tool.angle[0] + 2.0 * kPi - tool.angle[tool.teeth - 1];
  const double tau_rev = 60.0 / rpm;
  return feed * tau_rev * pitch / (2.0 * kPi) * c;  // Eq. (10)
}

Vec2 ExactSlot::force(double theta) const noexcept {
  Vec2 f{};
  for (int j = 0; j < tool.teeth; ++j) {
    const double phi = theta + tool.angle[j];
    f = f + to_xy({std::cos(phi), std::sin(phi)}, tooth_force(law, depth, chip(j, theta)));  // Eq. (12)
  }
  return f;
}

}  // namespace dexelmill::analysis
