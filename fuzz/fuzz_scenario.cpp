// Scenario text with --set overrides: the input is TOML, optionally followed by a line "---" and
// one override per line. Whatever the bytes, parse_scenario either returns a checked scenario or
// throws ConfigError; a scenario it accepts must then run (a few hundred cycles) without a
// sanitizer finding and with finite outputs or a flag.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::string text = input;
  std::vector<std::string> overrides;
  if (const auto sep = input.find("\n---\n"); sep != std::string::npos) {
    text = input.substr(0, sep);
    std::string rest = input.substr(sep + 5);
    std::size_t pos = 0;
    while (pos <= rest.size()) {
      const auto nl = rest.find('\n', pos);
      const std::string line = rest.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
      if (!line.empty()) overrides.push_back(line);
      if (nl == std::string::npos) break;
      pos = nl + 1;
    }
  }
  dexelmill::Scenario sc;
  try {
    sc = dexelmill::parse_scenario(text, "fuzz.toml", overrides);
  } catch (const dexelmill::ConfigError&) {
    return 0;
  }
  // Keep a run affordable: the field's memory and the number of steps.
  if (sc.model.workpiece.capacity > 100000) return 0;
  if (sc.model.material_bytes() > 64e6) return 0;  // slices and layers: a whole workpiece each
  if (sc.model.steps_per_cycle_limit() > 64) return 0;
  dexelmill::Simulator sim(sc.model);
  dexelmill::Output out;
  const std::size_t cycles = std::min<std::size_t>(sc.cycles(), 300);
  for (std::size_t i = 0; i <= cycles; ++i) {
    const dexelmill::Result r = sim.update(sc.input_at(static_cast<double>(i) * sc.model.cycle_time()), out);
    if (r != dexelmill::Result::invalid_input &&
        !(std::isfinite(out.fx) && std::isfinite(out.fy) && std::isfinite(out.torque))) {
      std::abort();  // a non-finite force without a flag is a finding
    }
  }
  return 0;
}
