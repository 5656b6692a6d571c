// Example 1: the paper's Table 2 from C++, one cycle at a time, as an adapter drives it.
//
//   build/bin/example_01_table2 [examples/table2.toml] [depth_m]
//
// Reads the scenario (the key table's reader: units SI, ranges checked), builds the Simulator (all
// memory allocated here), then calls Simulator::update once per cycle with the commanded position,
// spindle speed and depth of cut, as the HAL component, the FMU and the CLI do. update() never
// allocates, throws, locks or prints: problems come back as a Result and as Output::flags.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "dexelmill/config/scenario.hpp"
#include "dexelmill/simulator.hpp"

int main(int argc, char** argv) {
  const char* file = argc > 1 ? argv[1] : "examples/table2.toml";
  try {
    std::vector<std::string> sets;
    if (argc > 2) sets.push_back(std::string("cutting.depth=") + argv[2]);
    const dexelmill::Scenario sc = dexelmill::load_scenario(file, sets);
    dexelmill::Simulator sim(sc.model);
    dexelmill::Output out;
    const double cycle = sc.model.cycle_time();
    double fx_sum = 0.0, lo = INFINITY, hi = -INFINITY;  // deflection x - u_x over the last quarter
    int n = 0;
    for (std::size_t k = 0; k <= sc.cycles(); ++k) {
      // The command at the end of the cycle: here the scenario's straight path (a CNC gives its own).
      const dexelmill::Input in = sc.input_at(static_cast<double>(k) * cycle);
      const dexelmill::Result r = sim.update(in, out);
      if (r == dexelmill::Result::invalid_input || r == dexelmill::Result::halted) {
        std::printf("cycle %zu: %s (flags 0x%x)\n", k, dexelmill::to_string(r), static_cast<unsigned>(out.flags));
        return 2;
      }
      if (out.t >= 0.75 * sc.duration) {  // the last quarter: the tool is fully in the slot
        fx_sum += out.fx;
        lo = std::fmin(lo, out.x - out.u_x);
        hi = std::fmax(hi, out.x - out.u_x);
        ++n;
      }
    }
    // Table 2 at a = 10 mm after full immersion: Fx = a v tau k_r / 4 ... = -300 N (the paper's
    // Fig. 13); at 30 mm the tool chatters and leaves the cut (Fig. 14).
    std::printf("%s: %zu cycles of %g s; last quarter: mean Fx %.1f N, vibration %.2f um peak to peak\n",
                sc.source.c_str(), sc.cycles(), cycle, fx_sum / n, (hi - lo) * 1e6);
    return 0;
  } catch (const std::exception& e) {  // the reader and the constructor report bad input by exception
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
