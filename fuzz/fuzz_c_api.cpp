// The C interface of the HAL component: dexelmill_update with arbitrary machine positions, speeds
// and enable bits (five raw values per cycle), on the LinuxCNC scenario. Never a crash; the
// output either flags the cycle as refused or is finite.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "dexelmill/c_api.h"

namespace {
// hil.toml without machine.spindle_rpm: no stability table (sdm at every speed takes minutes
// under the fuzzing build, and the handle is opened again every 64 inputs); the override and the
// adaptive feed (control.force_limit) still run every cycle.
const std::string& scenario() {
  static const std::string path = [] {
    std::ifstream f(DEXELMILL_EXAMPLES "/../adapters/linuxcnc/hil.toml");
    std::stringstream text;
    text << f.rdbuf();
    std::string s = text.str();
    const std::string key = "spindle_rpm = [";
    const auto at = s.find(key);
    if (at == std::string::npos) std::abort();
    s.insert(at, "# ");
    char name[] = "/tmp/dexelmill-fuzz-c_api-XXXXXX";
    const int fd = mkstemp(name);
    if (fd < 0 || write(fd, s.data(), s.size()) != static_cast<ssize_t>(s.size())) std::abort();
    close(fd);
    return std::string(name);
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static dexelmill_handle* h = [] {
    char error[512];
    dexelmill_handle* p = dexelmill_open(scenario().c_str(), error, sizeof error);
    if (p == nullptr) {
      std::fprintf(stderr, "fuzz_c_api: %s\n", error);
      std::abort();
    }
    return p;
  }();
  // A fresh simulator per input would cost 10 MB of set-up; one handle, closed and opened again
  // every 64 inputs, keeps runs independent enough and fast.
  static int uses = 0;
  if (++uses % 64 == 0) {
    dexelmill_close(h);
    char error[512];
    h = dexelmill_open(scenario().c_str(), error, sizeof error);
    if (h == nullptr) std::abort();
  }
  for (std::size_t pos = 0; pos + 33 <= size; pos += 33) {
    double v[4];
    std::memcpy(v, data + pos, sizeof v);
    // The programmed speed is the commanded one: the control's override path is taken too; the
    // programmed feed any bytes (the adaptive feed's reference: negative, huge, non-finite).
    dexelmill_input in{v[0], v[1], v[2], v[3], data[pos + 32] & 1, v[3], v[0] - v[1]};
    dexelmill_output out{};
    const int r = dexelmill_update(h, &in, &out);
    if (r == 2) continue;  // refused input
    if (!(std::isfinite(out.fx) && std::isfinite(out.fy) && std::isfinite(out.x_fb) && std::isfinite(out.y_fb))) {
      std::abort();
    }
  }
  return 0;
}
