#include "common.hpp"

#include <cerrno>
#include <csignal>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

namespace dexelmill::cli {

namespace {
double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string duration_text(double s) {
  if (s < 90.0) return fmt::format("{:.0f} s", s);
  if (s < 5400.0) return fmt::format("{:.0f} min", s / 60.0);
  return fmt::format("{:.1f} h", s / 3600.0);
}
}  // namespace

Progress::Progress(std::string label) : label_(std::move(label)), tty_(isatty(2) != 0), start_(now_s()) {
  last_line_ = start_;
}

Progress::~Progress() {
  if (tty_ && last_ >= 0) std::fputs("\n", stderr);
}

void Progress::operator()(double fraction) {
  if (!(fraction >= 0.0)) fraction = 0.0;
  if (fraction > 1.0) fraction = 1.0;
  const double t = now_s();
  const double elapsed = t - start_;
  // The time left, once there is something to extrapolate from.
  const std::string left = fraction > 0.01 && fraction < 1.0 && elapsed > 1.0
                               ? fmt::format(", about {} left", duration_text(elapsed * (1.0 - fraction) / fraction))
                               : std::string();
  if (!tty_) {
    if (t - last_line_ < 10.0 || fraction >= 1.0) return;
    last_line_ = t;
    fmt::print(stderr, "{}: {:.0f} % after {}{}\n", label_, 100.0 * fraction, duration_text(elapsed), left);
    return;
  }
  const int pct = static_cast<int>(fraction * 100.0 + 0.5);
  if (pct == last_ && t - last_line_ < 1.0) return;
  last_ = pct;
  last_line_ = t;
  const int width = 30;
  const int filled = pct * width / 100;
  fmt::print(stderr, "\r{} [{}{}] {:3d}%{}\033[K", label_, std::string(filled, '#'),
             std::string(width - filled, ' '), pct, left);
  std::fflush(stderr);
}

static std::string quote(const std::string& s) {
  std::string q;
  q.reserve(s.size() + 2);
  q.push_back('\'');
  for (char c : s) {
    if (c == '\'') {
      q.append("'\\''");
    } else {
      q.push_back(c);
    }
  }
  q.push_back('\'');
  return q;
}

const std::string& data_dir() {
  static const std::string dir = [] {
    if (const char* env = std::getenv("DEXELMILL_DATA_DIR"); env != nullptr && *env != 0) return std::string(env);
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::string("share/dexelmill") : (exe.parent_path().parent_path() / "share" / "dexelmill").string();
  }();
  return dir;
}

Plotter::Plotter(const std::vector<PlotJob>& jobs) {
  std::signal(SIGPIPE, SIG_IGN);  // a plotter that died is a warning, not the end of the run
  const std::string python = "/usr/bin/python3";
  const std::string launcher = data_dir() + "/tools/plot_when_ready.py";
  if (!std::filesystem::exists(python) || !std::filesystem::exists(launcher)) {
    fmt::print(stderr, "warning: plots skipped ({} or {} not found)\n", python, launcher);
    ok_ = false;
    return;
  }
  // One process for all: it imports matplotlib once and forks a child per script to draw.
  std::vector<std::string> argv_s = {python, launcher};
  for (const PlotJob& j : jobs) {
    const std::string path = data_dir() + "/tools/" + j.script;
    if (!std::filesystem::exists(path)) {
      fmt::print(stderr, "warning: plot skipped ({} not found)\n", path);
      ok_ = false;
      continue;
    }
    if (argv_s.size() > 2) argv_s.push_back("--");
    argv_s.push_back(path);
    argv_s.insert(argv_s.end(), j.args.begin(), j.args.end());
    scripts_ += (scripts_.empty() ? "" : ", ") + j.script;
  }
  if (argv_s.size() == 2) return;
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  int pipe_fd[2];
  if (pipe2(pipe_fd, O_CLOEXEC) != 0) {
    fmt::print(stderr, "warning: could not start {} for the plots (no pipe)\n", python);
    ok_ = false;
    return;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fd[1]);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fd[0]);
  if (rc != 0) {
    close(pipe_fd[1]);
    fmt::print(stderr, "warning: could not start {} for the plots\n", python);
    ok_ = false;
    return;
  }
  pid_ = pid;
  fd_ = pipe_fd[1];
}

bool Plotter::finish(bool go) {
  if (pid_ < 0) return ok_;
  const char* word = go ? "go\n" : "stop\n";
  if (write(fd_, word, std::char_traits<char>::length(word)) < 0 && go) ok_ = false;
  close(fd_);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  if (go && (!WIFEXITED(status) || WEXITSTATUS(status) != 0)) {
    // The launcher names each script that failed; its status counts them.
    fmt::print(stderr, "warning: plotting ({}) failed (exit {}); is python3-matplotlib installed?\n", scripts_,
               WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    ok_ = false;
  }
  pid_ = -1;
  fd_ = -1;
  return ok_;
}

bool plots(const std::vector<PlotJob>& jobs) { return Plotter(jobs).draw(); }

bool plot(const std::string& script, const std::vector<std::string>& args) {
  const std::string python = "/usr/bin/python3";
  const std::string path = data_dir() + "/tools/" + script;
  if (!std::filesystem::exists(python) || !std::filesystem::exists(path)) {
    fmt::print(stderr, "warning: plots skipped ({} or {} not found)\n", python, path);
    return false;
  }
  std::string cmd = quote(python) + " " + quote(path);
  for (const auto& a : args) {
    cmd.push_back(' ');
    cmd.append(quote(a));
  }
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    fmt::print(stderr, "warning: plotting with {} failed (exit {}); is python3-matplotlib installed?\n",
               script, rc);
    return false;
  }
  return true;
}

}  // namespace dexelmill::cli
