#include "dexelmill/config/gcode.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace dexelmill::config {

namespace {

// The programme with every line numbered by an N word (its line in the file), so that rs274's
// canonical commands say where they come from. A leading N word of the programme is replaced;
// lines that are empty, '%' or start an O-word (subroutines, loops) are left as they are.
std::string number_lines(const std::string& text) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::size_t i = line.find_first_not_of(" \t");
    const bool skip = i == std::string::npos || line[i] == '%' || line[i] == 'o' || line[i] == 'O' || line[i] == '/';
    if (!skip) {
      if ((line[i] == 'N' || line[i] == 'n') && i + 1 < line.size() && std::isdigit(static_cast<unsigned char>(line[i + 1]))) {
        std::size_t j = i + 1;
        while (j < line.size() && (std::isdigit(static_cast<unsigned char>(line[j])) || line[j] == '.')) ++j;
        line = line.substr(j);
      }
      line = fmt::format("N{} {}", n, line);
    }
    out << line << '\n';
  }
  return out.str();
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw ConfigError(fmt::format("{}: cannot open the G-code programme", path));
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Line of the file whose text (trimmed) is `wanted`, 0 when none is.
int find_line(const std::string& text, const std::string& wanted) {
  const auto trim = [](std::string s) {
    const auto a = s.find_first_not_of(" \t\r");
    const auto b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  const std::string w = trim(wanted);
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!w.empty() && trim(line) == w) return n;
  }
  return 0;
}

std::string find_rs274() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin"}) {
    const std::string p = std::string(dir) + "/rs274";
    if (access(p.c_str(), X_OK) == 0) return p;
  }
  throw ConfigError("G-code needs LinuxCNC's interpreter rs274 (Debian package linuxcnc-uspace; scripts/setup.sh installs it)");
}

std::vector<double> numbers(const std::string& args) {
  std::vector<double> v;
  std::stringstream s(args);
  std::string item;
  while (std::getline(s, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    v.push_back(end == item.c_str() ? std::nan("") : d);
  }
  return v;
}

}  // namespace

GcodeProgram parse_canonical(const std::string& canonical, const std::string& source, const MachineMap& m) {
  GcodeProgram prog;
  prog.file = source;
  double unit = 1e-3;               // m per programme unit
  double feed = 0.0;                // programme units per minute
  double rpm_set = 0.0;
  bool spindle_on = false;
  bool adaptive = false;  // M52 P1: LinuxCNC's motion.adaptive-feed scales these moves
  bool xy_plane = true;
  double x = 0.0, y = 0.0, z = 0.0; // machine position, programme units (rs274 starts at 0, 0, 0)
  const auto depth_at = [&](double zz) { return std::max(0.0, m.top_z - zz * unit); };
  const auto to_xy = [&](double xx, double yy) { return Vec2{xx * unit - m.origin.x, yy * unit - m.origin.y}; };
  prog.path.set_start(to_xy(0.0, 0.0), depth_at(0.0), 0.0);

  std::istringstream in(canonical);
  std::string raw;
  while (std::getline(in, raw)) {
    // "   12 N34    STRAIGHT_FEED(1.0000, ...)": sequence number, the N word, the command.
    const auto open = raw.find('('), close = raw.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close < open) continue;
    std::istringstream head(raw.substr(0, open));
    std::string seq, nword, name;
    head >> seq >> nword >> name;
    if (name.empty()) continue;
    int line = 0;
    if (nword.size() > 1 && nword[0] == 'N' && std::isdigit(static_cast<unsigned char>(nword[1]))) line = std::atoi(nword.c_str() + 1);
    const std::string args = raw.substr(open + 1, close - open - 1);
    const auto fail = [&](const std::string& why) {
      return ConfigError(fmt::format("{}:{}: {}", source, line, why));
    };
    const auto add = [&](PathSegment seg) {
      seg.adaptive_feed = adaptive;
      try {
        prog.path.add(seg);
      } catch (const ConfigError& e) {
        throw fail(e.what());
      }
    };
    const auto first = [&](const std::string& a) {
      const auto v = numbers(a);
      if (v.empty() || !std::isfinite(v[0])) throw fail(name + ": expected a number");
      return v[0];
    };
    const double rpm = spindle_on ? rpm_set : 0.0;
    if (name == "USE_LENGTH_UNITS") {
      unit = args.find("INCHES") != std::string::npos ? 0.0254 : args.find("CM") != std::string::npos ? 0.01 : 1e-3;
    } else if (name == "SET_FEED_RATE") {
      feed = first(args);
    } else if (name == "SET_FEED_MODE") {
      const auto v = numbers(args);
      if (v.size() >= 2 && v[1] != 0.0) throw fail("only feed per minute (G94) is supported, not inverse time (G93) or per revolution (G95)");
    } else if (name == "SELECT_PLANE") {
      xy_plane = args.find("CANON_PLANE_XY") != std::string::npos;
    } else if (name == "SET_SPINDLE_SPEED") {
      const auto v = numbers(args);
      rpm_set = v.size() >= 2 ? std::abs(v[1]) : 0.0;
    } else if (name == "START_SPINDLE_CLOCKWISE" || name == "START_SPINDLE_COUNTERCLOCKWISE") {
      spindle_on = true;
      const int direction = name == "START_SPINDLE_CLOCKWISE" ? -1 : 1;
      if (prog.direction != 0 && prog.direction != direction) {
        throw fail("the programme turns the spindle both ways (M3 and M4): the spindle direction is fixed for a run");
      }
      prog.direction = direction;
    } else if (name == "STOP_SPINDLE_TURNING") {
      spindle_on = false;
    } else if (name == "ENABLE_ADAPTIVE_FEED" || name == "DISABLE_ADAPTIVE_FEED") {
      adaptive = name == "ENABLE_ADAPTIVE_FEED";
    } else if (name == "STRAIGHT_TRAVERSE" || name == "STRAIGHT_FEED") {
      const auto v = numbers(args);
      if (v.size() < 3) throw fail(name + ": expected x, y, z");
      PathSegment s;
      s.kind = name == "STRAIGHT_FEED" ? PathSegment::Kind::feed : PathSegment::Kind::rapid;
      s.to = to_xy(v[0], v[1]);
      s.depth_end = depth_at(v[2]);
      s.rpm = rpm;
      s.line = line;
      s.speed = s.kind == PathSegment::Kind::rapid ? m.rapid_speed : feed * unit / 60.0;
      s.dz = (v[2] - z) * unit;
      if (s.kind == PathSegment::Kind::feed && !(feed > 0.0)) throw fail("a feed move without a feed rate (F)");
      add(s);
      x = v[0], y = v[1], z = v[2];
    } else if (name == "ARC_FEED") {
      // ARC_FEED(first_end, second_end, first_axis, second_axis, rotation, axis_end_point, a, b, c)
      const auto v = numbers(args);
      if (v.size() < 6) throw fail("ARC_FEED: expected end, centre, rotation and axis end point");
      if (!xy_plane) throw fail("arcs outside the XY plane (G18, G19) cannot be run: the model is planar in XY");
      if (std::abs(v[4]) != 1.0) throw fail("an arc of more than one full turn (P > 1) is not supported");
      const int rotation = v[4] > 0.0 ? 1 : -1;
      if (!(feed > 0.0)) throw fail("an arc without a feed rate (F)");
      PathSegment s;
      s.kind = PathSegment::Kind::arc;
      s.to = to_xy(v[0], v[1]);
      s.centre = to_xy(v[2], v[3]);
      s.turn = rotation;
      s.depth_end = depth_at(v[5]);
      s.dz = (v[5] - z) * unit;
      s.rpm = rpm;
      s.speed = feed * unit / 60.0;
      s.line = line;
      add(s);
      x = v[0], y = v[1], z = v[5];
    } else if (name == "DWELL") {
      PathSegment s;
      s.kind = PathSegment::Kind::dwell;
      s.to = to_xy(x, y);
      s.depth_end = depth_at(z);
      s.dwell = first(args);
      s.rpm = rpm;
      s.line = line;
      add(s);
    } else if (name == "STRAIGHT_PROBE" || name == "RIGID_TAP" || name == "NURBS_FEED" ||
               name.find("SPLINE") != std::string::npos) {
      throw fail(name + " cannot be run by the model (straight feeds, XY arcs, rapids and dwells can)");
    }
  }
  return prog;
}

GcodeProgram import_gcode(const std::string& file, const MachineMap& machine) {
  const std::string text = read_text(file);
  const std::string rs274 = find_rs274();
  // The numbered copy and rs274's messages live in a private temporary directory.
  char dir_template[] = "/tmp/dexelmill-gcode-XXXXXX";
  const char* dir = mkdtemp(dir_template);
  if (dir == nullptr) throw ConfigError("cannot create a temporary directory for rs274");
  const std::string numbered = std::string(dir) + "/program.ngc";
  const std::string errors = std::string(dir) + "/rs274.err";
  {
    std::ofstream f(numbered);
    f << number_lines(text);
  }
  const std::string cmd = fmt::format("'{}' -g '{}' 2>'{}' </dev/null", rs274, numbered, errors);
  std::string canonical;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) {
    std::filesystem::remove_all(dir);
    throw ConfigError(fmt::format("{}: cannot run {}", file, rs274));
  }
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) canonical += buf;
  const int status = pclose(p);
  const std::string err = read_text(errors);
  std::filesystem::remove_all(dir);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    // rs274 prints the message, then the offending block as it read it (with our N word).
    std::istringstream es(err);
    std::string l, message, block;
    while (std::getline(es, l)) {
      if (l == "executing" || l.empty()) continue;
      if (message.empty()) message = l;
      else block = l;
    }
    int line = 0;
    if (block.size() > 1 && block[0] == 'N') line = std::atoi(block.c_str() + 1);
    if (line == 0) line = find_line(text, block);
    throw ConfigError(fmt::format("{}:{}: G-code error: {}", file, line,
                                  message.empty() ? std::string("rs274 failed") : message));
  }
  return parse_canonical(canonical, file, machine);
}

}  // namespace dexelmill::config
