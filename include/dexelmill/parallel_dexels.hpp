// The paper's workpiece (a Workpiece, workpiece.hpp): parallel dexels along x at positions y, each
// one interval of material from its recorded boundary to the workpiece's end (DexelField), and
// the kernels that cut it: the tooth's edge on its arc (split at its apex), the chord of the
// paper's scheme, steps of a quarter turn or more, and the adaptive insertion of a dexel where the
// edge runs between two (docs/paper-notes.md items 1-4).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dexelmill/dexel_field.hpp"
#include "dexelmill/model.hpp"
#include "dexelmill/tool.hpp"
#include "dexelmill/workpiece.hpp"

namespace dexelmill {

namespace edge {
struct Piece;  // src/edge_sweep.hpp
}

class ParallelDexels {
 public:
  // Allocates all memory (the field's capacity).
  void setup(const WorkpieceParams& params, double tool_radius, double tolerance, Scheme scheme);
  void reset() noexcept { field_.reset(); }
  // The initial dexels of other parameters of the same capacity (the mirrored extent), reset to
  // them; no allocation.
  void rebuild(const WorkpieceParams& params) noexcept { field_.setup(params, radius_); }
  // The tool was (re)placed: the searches start afresh.
  void place() noexcept { hint_.fill(0); }

  // The per-step path is inlined into the simulator's tooth loop (src/parallel_dexels_sweep.hpp):
  // as calls, their prologues and argument passing cost a fifth of a step. cut_wide is the same
  // as a call (the end mill's pipeline).
  [[gnu::always_inline]] inline double cut(const StepContext& ctx, const ToothSweep& t, double held_chip,
                                           CutReport* report) noexcept;
  double cut_wide(const StepContext& ctx, const ToothSweep& t, double held_chip, CutReport* report) noexcept;
  double chip_before(Vec2 tcp, Vec2 e0, Vec2 e, Vec2 dir, Observer me) const noexcept;
  double entry_reach(Vec2 c, double r) const noexcept { return field_.contact(c.x, c.y, r).ahead_by; }
  double overlap(Vec2 c, double r) const noexcept { return field_.contact(c.x, c.y, r).overlap; }
  double area() const noexcept { return field_.area(); }
  std::size_t dexel_count() const noexcept { return field_.size(); }
  std::size_t bytes() const noexcept { return field_.bytes(); }

  // State: the dexels and each tooth's search hint.
  std::size_t max_state_bytes() const noexcept { return field_.max_state_bytes() + sizeof(hint_); }
  void save(StateWriter& w) const noexcept {
    field_.save(w);
    w.value(hint_);
  }
  void load(StateReader& r) noexcept {
    field_.load(r);
    r.value(hint_);
  }
  void copy_state_from(const ParallelDexels& o) noexcept {
    field_.copy_state_from(o.field_);
    hint_ = o.hint_;
  }

  const DexelField& field() const noexcept { return field_; }

 private:
  // Is an edge at x in material, the boundary (start of the material) on its dexel being
  // `boundary`? Material lies between the boundary and the workpiece's end, and an edge past the
  // end is in air whatever the boundary behind it says.
  bool in_material(double boundary, double x) const noexcept {
    const double x_end = field_.x_end();
    return boundary < x_end && x > boundary + tolerance_ && x < x_end;
  }
  std::uint32_t remove_along_chord(const StepContext& ctx, Vec2 e0, Vec2 e1, Observer me, std::size_t hint,
                                   double* chip_sum) noexcept;
  [[gnu::always_inline]] inline std::uint32_t arc_piece(const StepContext& ctx, const edge::Piece& piece, Observer me,
                                                        DexelRange r) noexcept;
  std::uint32_t remove_along_arc_wide(const StepContext& ctx, double phi0, Observer me) noexcept;

  DexelField field_;
  std::array<std::size_t, kMaxTeeth> hint_{};  // dexel index near each edge, for O(1) searches
  double radius_ = 0.0, tolerance_ = 0.0;
  Scheme scheme_ = Scheme::arc;
};

static_assert(Workpiece<ParallelDexels>);

}  // namespace dexelmill
