// Shared helpers of the command-line program: progress bar, plotting, errors.
#pragma once

#include <string>
#include <vector>

namespace dexelmill::cli {

// A progress bar on stderr, drawn only when stderr is a terminal.
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  void operator()(double fraction);

 private:
  std::string label_;
  bool tty_;
  int last_ = -1;
};

// Runs tools/<script> with Debian's python3 (which sees python3-matplotlib). Returns false, after
// a warning, when plotting is not possible; plots are never a reason to fail a run.
bool plot(const std::string& script, const std::vector<std::string>& args);

void ensure_dir(const std::string& dir);

}  // namespace dexelmill::cli
