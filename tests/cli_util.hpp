// Helpers of the end-to-end tests of the command-line program.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace dexelmill::test {

struct Command {
  int status;
  std::string output;  // stdout and stderr
};

inline Command run_cli(const std::string& args) {
  const std::string cmd = std::string(DEXELMILL_CLI) + " " + args + " 2>&1";
  Command c{0, {}};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) c.output += buf.data();
  const int st = pclose(p);
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return c;
}

// A path of this test process's own under the temporary directory (CTest runs tests in parallel,
// each TEST in its process: the pid keeps two tests, or two builds' runs, from sharing one).
inline std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("dexelmill_test_" + std::to_string(static_cast<long>(getpid())) + "_" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

inline std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace dexelmill::test
