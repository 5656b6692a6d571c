// The structure stage of the step pipeline: where the tool centre is, given the commanded position
// and the cutting force. A rigid structure puts it at the command.
#pragma once

#include "dexelmill/geometry.hpp"

namespace dexelmill {

enum class StructureKind { rigid };

struct StructureParams {
  StructureKind kind = StructureKind::rigid;
};

class Structure {
 public:
  void setup(const StructureParams& params, double dt) noexcept;
  // At rest at the commanded position u.
  void reset(Vec2 u) noexcept;
  // Tool-centre position for the cutting stage of this step.
  Vec2 position(Vec2 u) const noexcept;
  // Advances one step under the commanded position u and the cutting force on the tool (N).
  void advance(Vec2 u, Vec2 force) noexcept;
  Vec2 velocity() const noexcept { return velocity_; }

 private:
  StructureParams params_;
  double dt_ = 0.0;
  Vec2 last_u_{};
  Vec2 velocity_{};
};

}  // namespace dexelmill
