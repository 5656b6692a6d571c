// Writes an FMU's modelDescription.xml (FMI 2 or 3) to stdout: `dexelmill_fmu_describe 2 [source files...]`
// (the files, relative to sources/, are listed in FMI 2's SourceFiles).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "dexelmill/status.hpp"
#include "fmu.hpp"

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "markdown") == 0) {  // the README's table of the FMU's variables
    using namespace dexelmill::fmu;
    std::string md = "| variable | causality | type | unit | start | meaning |\n|---|---|---|---|---|---|\n";
    std::string params;
    int n = 0;
    for (const Variable& v : variables()) {
      const char* type = v.type == Type::real ? "Real" : v.type == Type::integer ? "Integer" : v.type == Type::boolean ? "Boolean" : "String";
      if (v.causality == Causality::parameter && v.key != nullptr) {
        params += (params.empty() ? "`" : ", `") + v.name + "`";
        ++n;
        continue;
      }
      const char* causality = v.causality == Causality::input         ? "input"
                              : v.causality == Causality::output      ? "output"
                              : v.causality == Causality::independent ? "independent"
                                                                      : "parameter";
      std::string start;
      if (v.causality == Causality::parameter || v.causality == Causality::input) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%g", v.start);
        start = v.type == Type::string ? "\"" + v.start_text + "\"" : v.type == Type::boolean ? (v.start != 0.0 ? "true" : "false") : buf;
      }
      md += "| `" + v.name + "` | " + causality + " | " + type + " | " + v.unit + " | " + start + " | " + v.description + " |\n";
    }
    md += "\nand " + std::to_string(n) + " parameters, one per scalar key of the key table (start = the key's default; "
          "a pair as `[0]`, `[1]`): " + params + ".\n";
    // The values of `result` and the bits of `flags`, from the code's tables (dexelmill/status.hpp).
    md += "\n`result` (the Result of the step's last cycle):\n\n| value | name | meaning |\n|---|---|---|\n";
    for (const dexelmill::ResultText& r : dexelmill::result_texts()) {
      md += "| " + std::to_string(static_cast<int>(r.result)) + " | `" + r.name + "` | " + r.meaning + " |\n";
    }
    md += "\n`flags` (the sum of the bits of the step's last cycle):\n\n| bit | name | meaning |\n|---|---|---|\n";
    for (const dexelmill::FlagText& f : dexelmill::flag_texts()) {
      md += "| " + std::to_string(f.bit) + " | `" + f.name + "` | " + f.meaning + " |\n";
    }
    std::fputs(md.c_str(), stdout);
    return 0;
  }
  if (argc < 2 || (std::strcmp(argv[1], "2") != 0 && std::strcmp(argv[1], "3") != 0)) {
    std::fprintf(stderr, "usage: dexelmill_fmu_describe 2|3 [source files] | markdown\n");
    return 2;
  }
  const int version = std::atoi(argv[1]);
  std::string xml = dexelmill::fmu::model_description(version);
  if (version == 2 && argc > 2) {  // FMI 2: the sources an importer compiles, inside <CoSimulation>
    std::string files = ">\n    <SourceFiles>\n";
    for (int i = 2; i < argc; ++i) files += std::string("      <File name=\"") + argv[i] + "\"/>\n";
    files += "    </SourceFiles>\n  </CoSimulation>";
    const std::string tag = "<CoSimulation ";
    const auto b = xml.find(tag);
    const auto e = xml.find("/>", b);
    xml = xml.substr(0, e) + files + xml.substr(e + 2);
  }
  std::fputs(xml.c_str(), stdout);
  return 0;
}
