// A straightforward sorted-array implementation of the paper's model, as a yardstick for speed:
// dexels in a sorted std::vector, one fresh binary search per query, chords between steps, Eq. (4)
// per candidate dexel, the mean chip of Eq. (6), insertion where a chord crosses no dexel. It is
// what one writes first; `dexelmill bench rtf` times it next to the simulator. Rigid tool only;
// not for accuracy (it interpolates the boundary linearly and has none of the fixes of docs/paper-notes.md).
#pragma once

#include <vector>

#include "dexelmill/geometry.hpp"
#include "dexelmill/config/scenario.hpp"

namespace dexelmill::analysis {

class BaselineSimulator {
 public:
  explicit BaselineSimulator(const Scenario& scenario);
  // One step to commanded position u; returns the force.
  Vec2 step(Vec2 u) noexcept;
  std::size_t dexels() const noexcept { return y_.size(); }

 private:
  double boundary(double y) const noexcept;

  Scenario sc_;
  std::vector<double> y_, x_start_;
  std::vector<Vec2> edge_prev_;
  std::vector<double> chip_prev_;
  double theta_ = 0.0;
  bool placed_ = false;
};

}  // namespace dexelmill::analysis
