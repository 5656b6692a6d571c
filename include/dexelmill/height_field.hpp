// The solid block as a height field (a Z-map): over a grid of square cells, the top of the material
// at each cell's centre; the block's bottom where there is none (outside the outline, in a hole).
// A three-axis end mill is a solid of revolution about a vertical axis, open upwards, so whatever
// it cuts out of a block leaves a height field: the representation is exact up to the cell.
//
// The layered block (workpiece.z) holds one beside its planar layers (dexel_grid.hpp): the layers
// give the side edges their chips to the micrometre, the height field gives the end edges theirs
// (a plunge, a ramp, a helical entry) and the block its volume. Two things lower a cell:
//   - the periphery (sweep_side): a cell that enters the tool's disc loses what is above the tip
//     (the side edges cut it; their forces come from the layers);
//   - an end edge (sweep_end): the sector it sweeps in a step loses what is above the tip; the
//     depth it takes there is the edge's axial chip (end_chips reads it before the sweep).
// Each cell records who lowered it last and its top before, so that an edge sampled at the step's
// end sees the material as it was before its own pass (the own-pass rule of dexel_field.hpp).
// Memory is fixed at set-up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <vector>

#include "dexelmill/dexel_field.hpp"
#include "dexelmill/geometry.hpp"
#include "dexelmill/outline.hpp"
#include "dexelmill/state_io.hpp"
#include "dexelmill/tool.hpp"

namespace dexelmill {

class HeightField {
 public:
  struct Cell {
    double top = 0.0;     // m, the material's top (bottom: none)
    double before = 0.0;  // m, the top before the pass that last lowered it
    double angle = -std::numeric_limits<double>::infinity();  // that pass's spindle angle (rad)
    std::int32_t tooth = -1;  // that pass's tooth; -1: the periphery, or never lowered
  };

  // Cells of `cell` (m) over the outline's bounding box; material from z_bottom to z_top inside the
  // outline (cell centres). Allocates; throws ConfigError for more than kMaxCells cells.
  void setup(const Outline& outline, double z_bottom, double z_top, double cell);
  static constexpr std::size_t kMaxCells = std::size_t{1} << 26;  // 2 GiB of cells
  // The initial material of another outline with the same bounding box (the mirrored frame) into
  // the buffers of the set-up, and reset(); false (nothing changed) when the sizes differ.
  bool rebuild(const Outline& outline) noexcept;
  void reset() noexcept { cells_ = cells0_; }  // same size: no allocation
  // A ball- or bull-nose end mill (Tool::flat, Tool::corner; corner 0: the flat end mill, for
  // which nothing below changes): sweep_end lowers each cell to the tool's surface over the tip,
  // and profile_chips reads the chips under it.
  void set_bottom(double flat, double corner) noexcept {
    flat_ = flat;
    corner_ = corner;
  }

  // The periphery moving from the disc at c0 to the disc at c1 (radius r), the tip at height z:
  // the cells that enter the disc lose what is above z. Whether material went.
  // highest (optional): raised to the highest top of the cells that entered, after the sweep.
  bool sweep_side(Vec2 c0, Vec2 c1, double r, double z, double* highest = nullptr) noexcept;
  // The axial chip (m, >= 0) along tooth me's end edge from the centre c along dir (unit), radius
  // r, the tip at z: chips[i] at (i + 1/2) r / n (n = chips.size()), the material as the tooth
  // met it before its pass.
  void end_chips(Vec2 c, Vec2 dir, double r, double z, Observer me, std::span<double> chips) const noexcept;
  // The end edge of tooth me turning counter-clockwise by dphi (rad, >= 0) from dir0 to dir1 about
  // c, radius r, the tip at z: the cells of the sector lose what is above z. Whether material went.
  // With a corner (set_bottom), a cell at the distance rho from c is lowered to z + the tool's
  // profile at rho instead; highest (optional) is raised to the highest top of the cells swept.
  bool sweep_end(Vec2 c, Vec2 dir0, Vec2 dir1, double dphi, double r, double z, Observer me,
                 double* highest = nullptr) noexcept;
  // A ball- or bull-nose bottom (set_bottom): the axial chip (m, >= 0) under tooth me's edge from
  // the centre c along dir (unit), the tip at z, at the distances rho[i] from the axis: of the cell
  // there, its top as the tooth met it before its pass less the tool's surface at the cell's
  // centre (the chip where the top was recorded), and only what lies below the periphery's
  // height z + corner (above it the side edges cut: the layers).
  void profile_chips(Vec2 c, Vec2 dir, double z, Observer me, std::span<const double> rho,
                     std::span<double> chips) const noexcept;
  // The most by which material under the disc (centre c) rises above the tool's surface with the
  // tip at z (m; <= 0: none): a tool placed there would stand inside the block.
  double intrusion(Vec2 c, double z) const noexcept;

  // Material volume (m^3): the block's initial volume (the outline's exact area times its height)
  // less what the cells lost.
  double volume() const noexcept;
  // The material's top at the cell containing p (the bottom outside the grid), m.
  double top_at(Vec2 p) const noexcept;
  int nx() const noexcept { return nx_; }
  int ny() const noexcept { return ny_; }
  double cell() const noexcept { return d_; }
  Vec2 origin() const noexcept { return {x0_, y0_}; }  // the grid's lower-left corner
  double bottom() const noexcept { return z_bottom_; }
  double top_of(int i, int j) const noexcept { return cells_[static_cast<std::size_t>(j) * nx_ + i].top; }

  void save(StateWriter& w) const noexcept { w.vector(cells_); }
  void load(StateReader& r) noexcept { r.vector(cells_); }
  std::size_t max_state_bytes() const noexcept { return sizeof(std::uint64_t) + cells_.size() * sizeof(Cell); }
  void copy_state_from(const HeightField& o) noexcept { cells_ = o.cells_; }
  std::size_t bytes() const noexcept { return (cells_.capacity() + cells0_.capacity()) * sizeof(Cell); }

 private:
  bool fill(const Outline& outline) noexcept;
  // The cell holding the point p of an end edge from c along dir (r2: the disc's radius squared),
  // stepping in while the cell's centre lies outside the disc (the wall's); nullptr off the grid.
  const Cell* cell_under(Vec2 c, Vec2 p, Vec2 dir, double r2, int* i, int* j) const noexcept;
  // A cell's top as tooth me met it: before its own pass (the own-pass rule).
  static double seen_top(const Cell& cl, Observer me) noexcept {
    const bool own = cl.tooth == me.tooth && me.angle - cl.angle < std::numbers::pi;
    return own ? cl.before : cl.top;
  }
  // Lowers cell (i, j) to z (it must be above); the record names `by` (tooth -1: the periphery).
  void lower(Cell& c, double z, Observer by) noexcept;
  // Cells of row j whose centres lie in [xa, xb], as column indices [*i0, *i1); empty when i0 >= i1.
  void columns(double xa, double xb, int* i0, int* i1) const noexcept;
  // The part of a sector (apex c, radius r, from d0 counter-clockwise to d1, at most pi/2) on the
  // row at height y: [*xa, *xb]; false when the row misses it.
  static bool sector_row(Vec2 c, Vec2 d0, Vec2 d1, double r2, double y, double* xa, double* xb) noexcept;
  bool sweep_sector(Vec2 c, Vec2 d0, Vec2 d1, double r, double z, Observer me, double* highest) noexcept;
  double surface(double rho2) const noexcept {  // the profile at rho = sqrt(rho2)
    return rho2 <= flat_ * flat_ ? 0.0 : bottom_profile(flat_, corner_, std::sqrt(rho2));
  }

  double x0_ = 0.0, y0_ = 0.0, d_ = 1.0, inv_d_ = 1.0;
  int nx_ = 0, ny_ = 0;
  double z_bottom_ = 0.0, z_top_ = 0.0;
  double volume0_ = 0.0;  // m^3, exact
  double flat_ = 0.0, corner_ = 0.0;  // the tool's bottom (set_bottom)
  std::vector<Cell> cells_;   // row-major, row j at y0 + (j + 1/2) d
  std::vector<Cell> cells0_;  // the initial block, for reset()
  std::vector<LineCrossing> cross_;  // scratch of fill(), reserved at set-up
};

}  // namespace dexelmill
