// Shared helpers of the command-line program: progress bar, plotting, errors.
#pragma once

#include <string>
#include <vector>

namespace dexelmill::cli {

// Progress on stderr with an estimate of the time left: a bar redrawn in place when stderr is a
// terminal, otherwise one line every 10 s (only for work that takes that long).
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  void operator()(double fraction);

 private:
  std::string label_;
  bool tty_;
  int last_ = -1;
  double start_ = 0.0;       // s, monotonic clock
  double last_line_ = 0.0;   // s, when the last line was printed (no terminal)
};

// The data the program reads beside its own files (tools/ plotting scripts, scripts/dexelmill-hil,
// adapters/linuxcnc/ scenario and programmes, examples/): DEXELMILL_DATA_DIR when set, else
// <the program's directory>/../share/dexelmill, which `cmake --install` fills and the build tree
// links to the checkout. Nothing of the checkout's path is compiled in.
const std::string& data_dir();

// Runs tools/<script> with Debian's python3 (which sees python3-matplotlib). Returns false, after
// a warning, when plotting is not possible; plots are never a reason to fail a run.
bool plot(const std::string& script, const std::vector<std::string>& args);
// Several plots at once: one python3 process imports matplotlib, then draws each in a child of
// its own, side by side (tools/plot_when_ready.py); waits for all. False, after a warning, when
// one could not be drawn.
struct PlotJob {
  std::string script;
  std::vector<std::string> args;
};
bool plots(const std::vector<PlotJob>& jobs);

// Plot scripts started before a run: one process (tools/plot_when_ready.py) imports matplotlib
// and numpy at once, while the run goes on, and draws every script, each in a child of its own,
// when draw() says the files are written. Destroyed without draw() (the run failed), it exits
// without drawing.
class Plotter {
 public:
  explicit Plotter(const std::vector<PlotJob>& jobs);
  ~Plotter() { finish(false); }
  Plotter(const Plotter&) = delete;
  Plotter& operator=(const Plotter&) = delete;
  // Draws and waits for all; false (with a warning) where one failed.
  bool draw() { return finish(true); }

 private:
  bool finish(bool go);
  int pid_ = -1;
  int fd_ = -1;           // its stdin
  std::string scripts_;   // the scripts' names, for the warning
  bool ok_ = true;
};


}  // namespace dexelmill::cli
