// What the frequency-domain stability solvers (zoa, sdm; dexelmill/analysis/stability.hpp) work
// on: the model (tool, force law, structure, workpiece, spindle direction) and one straight cut
// into the workpiece, whose engagement the lobes are for. A plain value, apart from any scenario
// file or programme (config's Scenario::straight_cut() makes one).
#pragma once

#include "dexelmill/geometry.hpp"
#include "dexelmill/model.hpp"

namespace dexelmill {

struct StabilityProblem {
  Model model;
  Vec2 start{-0.01, 0.0};       // m, the cut's start (commanded tool centre)
  double feed = 0.01;           // m/s along the cut
  double feed_direction = 0.0;  // rad from +x
};

}  // namespace dexelmill
