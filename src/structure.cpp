#include "dexelmill/structure.hpp"

namespace dexelmill {

void Structure::setup(const StructureParams& params, double dt) noexcept {
  params_ = params;
  dt_ = dt;
}

void Structure::reset(Vec2 u) noexcept {
  last_u_ = u;
  velocity_ = {};
}

Vec2 Structure::position(Vec2 u) const noexcept { return u; }

void Structure::advance(Vec2 u, Vec2 /*force*/) noexcept {
  velocity_ = (1.0 / dt_) * (u - last_u_);
  last_u_ = u;
}

}  // namespace dexelmill
