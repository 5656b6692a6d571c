#include "common.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

namespace dexelmill::cli {

Progress::Progress(std::string label) : label_(std::move(label)), tty_(isatty(2) != 0) {}

Progress::~Progress() {
  if (tty_ && last_ >= 0) std::fputs("\n", stderr);
}

void Progress::operator()(double fraction) {
  if (!tty_) return;
  const int pct = static_cast<int>(fraction * 100.0 + 0.5);
  if (pct == last_) return;
  last_ = pct;
  const int width = 30;
  const int filled = pct * width / 100;
  fmt::print(stderr, "\r{} [{}{}] {:3d}%", label_, std::string(filled, '#'),
             std::string(width - filled, ' '), pct);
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

bool plot(const std::string& script, const std::vector<std::string>& args) {
  const std::string python = "/usr/bin/python3";
  const std::string path = std::string(DEXELMILL_SOURCE_DIR) + "/tools/" + script;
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

void ensure_dir(const std::string& dir) { std::filesystem::create_directories(dir); }

}  // namespace dexelmill::cli
