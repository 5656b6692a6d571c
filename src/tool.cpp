#include "dexelmill/tool.hpp"

#include <algorithm>
#include <cmath>

namespace dexelmill {

Tool Tool::compile(const ToolParams& params) noexcept {
  Tool tool;
  tool.radius = params.radius;
  tool.teeth = params.teeth;
  const bool uniform = params.uniform_pitch();
  double a = params.start_angle;
  tool.min_pitch = 2.0 * kPi;
  for (int j = 0; j < params.teeth; ++j) {
    if (j > 0) {
      const double p = uniform ? 2.0 * kPi / params.teeth : params.pitch[j];
      a += p;
      tool.min_pitch = std::min(tool.min_pitch, p);
    }
    tool.angle[j] = a;
    tool.cos_angle[j] = std::cos(a);
    tool.sin_angle[j] = std::sin(a);
  }
  tool.runout = params.has_runout();
  tool.period_angle = uniform && !tool.runout ? 2.0 * kPi / params.teeth : 2.0 * kPi;
  tool.tan_helix_over_radius = std::tan(params.helix) / params.radius;
  for (int j = 0; j < params.teeth; ++j) tool.runout_radial[j] = params.runout[j];
  const double ea = params.start_angle + params.runout_angle;
  tool.eccentric = {params.runout_offset * std::cos(ea), params.runout_offset * std::sin(ea)};
  tool.corner = std::clamp(params.corner_radius, 0.0, params.radius);
  tool.flat = params.radius - tool.corner;
  if (params.teeth > 1) {
    // The pitch from the last tooth back to tooth 0 closes the circle.
    tool.min_pitch = std::min(tool.min_pitch, 2.0 * kPi - (a - params.start_angle));
  }
  return tool;
}

}  // namespace dexelmill
