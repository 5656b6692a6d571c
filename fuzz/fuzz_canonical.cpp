// The reader of rs274's canonical commands (the G-code import): any text is either a Path of
// valid segments or a ConfigError naming the line; a path it accepts can be sampled anywhere.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "dexelmill/config/gcode.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  dexelmill::config::GcodeProgram g;
  try {
    g = dexelmill::config::parse_canonical(text, "fuzz.ngc", dexelmill::MachineMap{});
  } catch (const dexelmill::ConfigError&) {
    return 0;
  }
  const double d = g.path.duration();
  if (!(d >= 0.0) || std::isnan(d)) std::abort();
  for (int k = 0; k <= 16; ++k) {
    const dexelmill::Input in = g.path.at(std::isfinite(d) ? d * k / 16.0 : 0.0);
    if (std::isfinite(d) && !(std::isfinite(in.u_x) && std::isfinite(in.u_y) && std::isfinite(in.depth))) std::abort();
  }
  return 0;
}
