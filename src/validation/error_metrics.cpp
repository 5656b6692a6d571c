#include "dexelmill/validation/error_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace dexelmill::analysis {

ForceError force_error(const std::vector<Vec2>& simulated, const std::vector<Vec2>& exact) {
  ForceError e;
  const std::size_t n = std::min(simulated.size(), exact.size());
  double max_err = 0.0, sum_err = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double err = std::abs(norm(exact[i]) - norm(simulated[i]));  // Eq. (15)
    max_err = std::max(max_err, err);
    sum_err += err;
    e.exact_max = std::max(e.exact_max, norm(exact[i]));
  }
  e.samples = n;
  if (n > 0 && e.exact_max > 0.0) {
    e.e_max_percent = 100.0 * max_err / e.exact_max;
    e.e_mean_percent = 100.0 * (sum_err / n) / e.exact_max;
  }
  return e;
}

}  // namespace dexelmill::analysis
