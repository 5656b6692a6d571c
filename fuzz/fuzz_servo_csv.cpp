// replay's reader of servo.csv: any text is either a record whose every value is in range or a
// ConfigError naming the row; a short record it accepts is replayed (passes, onset depth,
// chatter verdicts) without a sanitizer finding.
#include <cstdint>
#include <string>

#include "dexelmill/analysis/replay.hpp"
#include "dexelmill/config/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const dexelmill::Scenario sc = [] {
    dexelmill::Scenario s = dexelmill::load_scenario(DEXELMILL_EXAMPLES "/../adapters/linuxcnc/hil.toml");
    s.model.workpiece.capacity = 4096;  // a smaller field: set-up per input stays cheap
    return s;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  dexelmill::analysis::ServoRecord rec;
  try {
    rec = dexelmill::analysis::parse_servo_csv(text, "servo.csv");
  } catch (const dexelmill::ConfigError&) {
    return 0;
  }
  if (rec.inputs.size() > 5000) return 0;
  dexelmill::analysis::replay(rec, sc);
  return 0;
}
