// Simulator::update with arbitrary inputs: the bytes choose the model (structure, scheme, teeth,
// substeps, the single field or the general workpiece, a straight disc or an end mill) and then give the inputs of each cycle as
// four raw doubles (any bits: NaN, inf, huge, negative). update() must never crash, and every
// output it does not flag as refused must be finite.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

namespace {
dexelmill::Model model_from(std::uint8_t a, std::uint8_t b) {
  using namespace dexelmill;
  Model m = table1_scenario().model;
  m.tool.teeth = 1 + (a & 7);
  m.scheme = (a >> 3) % 3 == 0 ? Scheme::arc : (a >> 3) % 3 == 1 ? Scheme::instant : Scheme::paper;
  m.substeps = 1 + (b & 3);
  m.workpiece.capacity = 4096;
  if (b & 4) m.max_angle_per_step = 0.05;
  switch ((b >> 3) % 3) {
    case 1:
      m.structure.kind = StructureKind::sdof_x;
      m.structure.omega0 = 500.0;
      m.structure.damping = 0.1;
      m.structure.stiffness = 1e7;
      break;
    case 2:
      m.structure.kind = StructureKind::modal;
      m.structure.mode_count = 2;
      m.structure.modes[0] = {0, 600.0, 0.03, 2e7};
      m.structure.modes[1] = {1, 700.0, 0.03, 3e7};
      break;
    default: break;
  }
  if (b & 0x40) {  // the general workpiece, with a hole, coarse lines (set-up per input stays cheap)
    m.scheme = Scheme::arc;
    m.workpiece.general = true;
    m.workpiece.spacing = 1e-3;
    m.workpiece.intervals = 1 + (a >> 6);
    m.workpiece.outline = Outline::rectangle(0.0, 0.2, -0.05, 0.05);
    if (m.workpiece.intervals >= 2) m.workpiece.outline.holes = {{{0.1, -0.01}, {0.12, -0.01}, {0.11, 0.01}}};
  }
  if (b & 0x80) {  // the end mill: helical slices, runout, Kienzle's law, an axial force
    m.tool.helix = 0.5;
    m.tool.slices = 3;
    m.tool.runout[0] = 1e-5;
    m.tool.runout_offset = 5e-6;
    m.cutting.mt = 0.25;
    m.cutting.mr = 0.3;
    m.cutting.ka = 1e7;
  }
  return m;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  dexelmill::Simulator sim(model_from(data[0], data[1]));
  dexelmill::Output out;
  for (std::size_t pos = 2; pos + 32 <= size; pos += 32) {
    double v[4];
    std::memcpy(v, data + pos, sizeof v);
    const dexelmill::Result r = sim.update({v[0], v[1], v[2], v[3]}, out);
    if (r == dexelmill::Result::invalid_input) continue;
    if (!(std::isfinite(out.fx) && std::isfinite(out.fy) && std::isfinite(out.x) && std::isfinite(out.y))) {
      std::abort();
    }
  }
  return 0;
}
