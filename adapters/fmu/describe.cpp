// Writes an FMU's modelDescription.xml (FMI 2 or 3) to stdout: `dexelmill_fmu_describe 2 [source files...]`
// (the files, relative to sources/, are listed in FMI 2's SourceFiles).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fmu.hpp"

int main(int argc, char** argv) {
  if (argc < 2 || (std::strcmp(argv[1], "2") != 0 && std::strcmp(argv[1], "3") != 0)) {
    std::fprintf(stderr, "usage: dexelmill_fmu_describe 2|3 [source files]\n");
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
