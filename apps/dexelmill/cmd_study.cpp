// dexelmill study: the parameter study of the Python module (python/dexelmill/study.py, on Dask's
// distributed scheduler), run by Debian's /usr/bin/python3 with the module beside this program
// (build/python in the build tree) or wherever Python finds it (pip install). Every argument after
// `study` is the study's own (`dexelmill study --help`).
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"

namespace dexelmill::cli {

void add_study(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "study",
      "A parameter study on Dask: SCENARIO --vary KEY=V1,V2,... | KEY=START:STOP:N [--gcode PROG] [--scheduler "
      "ADDRESS] [--workers N] --out DIR (`dexelmill study --help`)");
  cmd->prefix_command();
  cmd->set_help_flag();  // --help goes to the study itself
  cmd->callback([cmd, &exit_code] {
    const std::string python = "/usr/bin/python3";
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    // The build tree's module (build/python), or the one installed beside the data.
    auto beside = exe.parent_path().parent_path() / "python";
    if (ec || !std::filesystem::exists(beside / "dexelmill" / "study.py")) beside = std::filesystem::path(data_dir()) / "python";
    if (std::filesystem::exists(beside / "dexelmill" / "study.py")) {
      const char* old = std::getenv("PYTHONPATH");
      const std::string path = beside.string() + (old != nullptr && *old != 0 ? std::string(":") + old : "");
      setenv("PYTHONPATH", path.c_str(), 1);
    }
    std::vector<std::string> args = {python, "-m", "dexelmill.study"};
    for (const auto& a : cmd->remaining()) args.push_back(a);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(python.c_str(), argv.data());
    fmt::print(stderr, "error: cannot run {} for the study: {} (apt-get install python3 python3-distributed "
               "python3-xarray python3-netcdf4 python3-tqdm, or run scripts/setup.sh)\n", python, std::strerror(errno));
    exit_code = 2;
  });
}

}  // namespace dexelmill::cli
