// The paper's error metrics of the force magnitude (Eq. 15-17).
#pragma once

#include <cstddef>
#include <vector>

#include "dexelmill/geometry.hpp"

namespace dexelmill::analysis {

struct ForceError {
  double e_max_percent = 0.0;   // Eq. (16)
  double e_mean_percent = 0.0;  // Eq. (17)
  double exact_max = 0.0;       // N, max |F_ex| over the samples
  std::size_t samples = 0;
};

// Over paired samples of simulated and exact forces (the caller selects the window).
ForceError force_error(const std::vector<Vec2>& simulated, const std::vector<Vec2>& exact);

}  // namespace dexelmill::analysis
