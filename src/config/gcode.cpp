#include "dexelmill/config/gcode.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <string_view>
#include <utility>
#include <sys/wait.h>
#include <unistd.h>

namespace dexelmill::config {

namespace {

// The programme with every line numbered by an N word (its line in the file), so that rs274's
// canonical commands say where they come from. A leading N word of the programme is replaced;
// lines that are empty, '%' or start an O-word (subroutines, loops) are left as they are.
// The text with each line (numbered from 1) replaced by rewrite(line, n).
template <class Rewrite>
std::string map_lines(const std::string& text, Rewrite rewrite) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) out << rewrite(std::move(line), n) << '\n';
  return out.str();
}

std::string number_lines(const std::string& text) {
  return map_lines(text, [](std::string line, int n) {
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
    return line;
  });
}

// The file's text; "" when it cannot be read (*ok false).
std::string read_file(const std::string& path, bool* ok = nullptr) {
  std::ifstream f(path);
  if (ok != nullptr) *ok = static_cast<bool>(f);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string read_text(const std::string& path) {
  bool ok = false;
  std::string text = read_file(path, &ok);
  if (!ok) throw ConfigError(fmt::format("{}: cannot open the G-code programme", path));
  return text;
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

namespace {
// The largest sagitta (m) of the chords that follow an arc outside the XY plane.
constexpr double kArcChordSagitta = 1e-7;
}  // namespace

namespace {

// rs274 prints coordinates with four decimals in the programme's units.
constexpr double kRs274Rounding = 0.5e-4;

// One line of rs274's canonical text, "   12 N34    STRAIGHT_FEED(1.0000, ...)": the sequence
// number, the N word, the command and its arguments; false for a line without a command.
struct CanonicalLine {
  std::string nword, name, args;
};
bool split_canonical(const std::string& raw, CanonicalLine* c) {
  const auto open = raw.find('('), close = raw.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return false;
  std::istringstream head(raw.substr(0, open));
  std::string seq;
  c->nword.clear();
  c->name.clear();
  head >> seq >> c->nword >> c->name;
  c->args = raw.substr(open + 1, close - open - 1);
  return true;
}

// The motions of rs274's canonical text in order, each with its numbers converted to programme
// units from `precise` (inches), when every one matches rs274's own within its rounding; empty
// (and *why set) otherwise.
std::vector<std::vector<double>> match_precise(const std::string& canonical, const std::vector<PreciseMove>& precise,
                                               std::string* why) {
  std::vector<std::vector<double>> out;
  double unit_per_inch = 25.4;  // programme units per inch (rs274 starts in mm, as the module's G21)
  std::size_t next = 0;
  std::istringstream in(canonical);
  std::string raw;
  CanonicalLine cl;
  while (std::getline(in, raw)) {
    if (!split_canonical(raw, &cl)) continue;
    const std::string& name = cl.name;
    const std::string& args = cl.args;
    if (name == "USE_LENGTH_UNITS") {
      unit_per_inch = args.find("INCHES") != std::string::npos ? 1.0 : args.find("CM") != std::string::npos ? 2.54 : 25.4;
      continue;
    }
    char kind = 0;
    if (name == "STRAIGHT_TRAVERSE") kind = 'T';
    else if (name == "STRAIGHT_FEED") kind = 'F';
    else if (name == "ARC_FEED") kind = 'A';
    else if (name == "STRAIGHT_PROBE") kind = 'P';
    else if (name == "RIGID_TAP") kind = 'R';
    if (kind == 0) continue;
    const std::vector<double> v = numbers(args);
    if (next >= precise.size() || precise[next].kind != kind) {
      *why = fmt::format("its move {} ({}) is not the gcode module's", next + 1, name);
      return {};
    }
    std::vector<double> p = precise[next++].v;
    const std::size_t n = std::min(v.size(), p.size());
    for (std::size_t k = 0; k < n; ++k) {
      const bool length = !(kind == 'A' && k == 4) && !((kind == 'A' ? k >= 6 : k >= 3));  // not the rotation or A B C
      if (length) p[k] *= unit_per_inch;
      const double tol = kind == 'A' && k == 4 ? 0.0 : kRs274Rounding * (1.0 + 1e-9) + 1e-12 * std::abs(v[k]);
      if (!(std::abs(p[k] - v[k]) <= tol)) {
        *why = fmt::format("its move {} ({}) has {:.17g} there, rs274 {}", next, name, p[k], v[k]);
        return {};
      }
      // Where rs274's four decimals are the whole value, they are kept as printed: the module's
      // inches, scaled back, differ from them by the conversion's rounding only.
      if (std::abs(p[k] - v[k]) <= 1e-12 * std::max(1.0, std::abs(v[k]))) p[k] = v[k];
    }
    out.push_back(std::move(p));
  }
  if (next != precise.size()) {
    *why = fmt::format("the gcode module found {} moves, rs274 {}", precise.size(), next);
    return {};
  }
  return out;
}

}  // namespace

GcodeProgram parse_canonical(const std::string& canonical, const std::string& source, const MachineMap& m,
                             const std::vector<PreciseMove>* precise) {
  GcodeProgram prog;
  prog.file = source;
  std::vector<std::vector<double>> exact;
  if (precise != nullptr) {
    std::string why;
    exact = match_precise(canonical, *precise, &why);
    prog.full_precision = why.empty();
    if (!why.empty()) {
      prog.warnings.push_back("the moves' coordinates are rs274's, rounded to four decimals of the programme's unit: "
                              "LinuxCNC's gcode module (full precision) disagreed: " + why);
    }
  }
  std::size_t exact_next = 0;
  // A motion's numbers: rs274's, or the same at full precision.
  const auto motion_numbers = [&](const std::string& a) {
    if (prog.full_precision && exact_next < exact.size()) return exact[exact_next++];
    return numbers(a);
  };
  double unit = 1e-3;               // m per programme unit
  double feed = 0.0;                // programme units per minute
  double rpm_set = 0.0;
  bool spindle_on = false;
  bool adaptive = false;  // M52 P1: LinuxCNC's motion.adaptive-feed scales these moves
  int plane = 0;  // 0: XY (G17), 1: XZ (G18), 2: YZ (G19)
  double x = 0.0, y = 0.0, z = 0.0; // machine position, programme units (rs274 starts at 0, 0, 0)
  const double rotary[3] = {0.0, 0.0, 0.0};  // A, B, C stay where rs274 starts them
  int last_line = 0;                 // the last numbered programme line seen
  const auto depth_at = [&](double zz) { return std::max(0.0, m.top_z - zz * unit); };
  const auto to_xy = [&](double xx, double yy) { return Vec2{xx * unit - m.origin.x, yy * unit - m.origin.y}; };
  prog.path.set_start(to_xy(0.0, 0.0), depth_at(0.0), 0.0);

  std::istringstream in(canonical);
  std::string raw;
  CanonicalLine cl;
  while (std::getline(in, raw)) {
    if (!split_canonical(raw, &cl) || cl.name.empty()) continue;
    const std::string& nword = cl.nword;
    const std::string& name = cl.name;
    int line = 0;
    if (nword.size() > 1 && nword[0] == 'N' && std::isdigit(static_cast<unsigned char>(nword[1]))) line = std::atoi(nword.c_str() + 1);
    // A command without an N word comes from a called subroutine file (its lines are not
    // numbered): it is named by the programme's line it follows.
    if (line > 0) last_line = line;
    const std::string& args = cl.args;
    const auto fail = [&](const std::string& why) {
      if (line > 0) return ConfigError(fmt::format("{}:{}: {}", source, line, why));
      if (last_line > 0) return ConfigError(fmt::format("{}:{}: in a called subroutine: {}", source, last_line, why));
      return ConfigError(fmt::format("{}: before its first numbered line: {}", source, why));
    };
    // Rotary axes (A, B, C; rs274 has no U, V, W) cannot be followed: the tool would turn.
    const auto check_rotary = [&](const std::vector<double>& v, std::size_t first_rotary) {
      for (std::size_t k = 0; k < 3 && first_rotary + k < v.size(); ++k) {
        if (v[first_rotary + k] != rotary[k]) {
          throw fail(fmt::format("the programme moves the rotary axis {} (to {}): the model has the axes X, Y and Z only",
                                 "ABC"[k], v[first_rotary + k]));
        }
      }
    };
    const auto add_one = [&](PathSegment seg) {
      seg.adaptive_feed = adaptive;
      try {
        prog.path.add(seg);
      } catch (const ConfigError& e) {
        throw fail(e.what());
      }
    };
    // A move from z0 to z1 (programme units) that crosses the block's top is split there: the
    // path's depth is linear along a segment, and the part above the top has none (a plunge from
    // a clearance height would otherwise go down at the rate of the whole move, 0.5 mm above a
    // 5 mm plunge: 9 % slow).
    const auto add = [&](PathSegment seg, Vec2 from, double z0, double z1) {
      const double top = m.top_z / unit;
      if (!((z0 - top) * (z1 - top) < 0.0) || seg.kind == PathSegment::Kind::dwell) {
        add_one(seg);
        return;
      }
      const double f = (top - z0) / (z1 - z0);
      PathSegment a = seg, b = seg;
      a.dz = (top - z0) * unit;
      b.dz = (z1 - top) * unit;
      a.depth_end = 0.0;
      if (seg.kind == PathSegment::Kind::arc) {
        // On the arc (a spiral where the radius changes), at the fraction f of its sweep.
        const Vec2 c = seg.centre;
        const double a0 = std::atan2(from.y - c.y, from.x - c.x), a1 = std::atan2(seg.to.y - c.y, seg.to.x - c.x);
        double sweep = seg.turn > 0 ? a1 - a0 : a0 - a1;
        while (sweep <= 1e-12) sweep += 2.0 * kPi;
        const double r0 = norm(from - c), r1 = norm(seg.to - c);
        const double angle = a0 + seg.turn * f * sweep, radius = r0 + f * (r1 - r0);
        a.to = {c.x + radius * std::cos(angle), c.y + radius * std::sin(angle)};
      } else {
        a.to = from + f * (seg.to - from);
      }
      add_one(a);
      add_one(b);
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
      plane = args.find("CANON_PLANE_XZ") != std::string::npos   ? 1
              : args.find("CANON_PLANE_YZ") != std::string::npos ? 2
                                                                  : 0;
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
      const auto v = motion_numbers(args);
      if (v.size() < 3) throw fail(name + ": expected x, y, z");
      check_rotary(v, 3);
      PathSegment s;
      s.kind = name == "STRAIGHT_FEED" ? PathSegment::Kind::feed : PathSegment::Kind::rapid;
      s.to = to_xy(v[0], v[1]);
      s.depth_end = depth_at(v[2]);
      s.rpm = rpm;
      s.line = line;
      s.speed = s.kind == PathSegment::Kind::rapid ? m.rapid_speed : feed * unit / 60.0;
      s.dz = (v[2] - z) * unit;
      if (s.kind == PathSegment::Kind::feed && !(feed > 0.0)) throw fail("a feed move without a feed rate (F)");
      s.line = line > 0 ? line : last_line;
      add(s, to_xy(x, y), z, v[2]);
      x = v[0], y = v[1], z = v[2];
    } else if (name == "ARC_FEED") {
      // ARC_FEED(first_end, second_end, first_axis, second_axis, rotation, axis_end_point, a, b, c)
      const auto v = motion_numbers(args);
      if (v.size() < 6) throw fail("ARC_FEED: expected end, centre, rotation and axis end point");
      check_rotary(v, 6);
      if (std::abs(v[4]) != 1.0) throw fail("an arc of more than one full turn (P > 1) is not supported");
      const int rotation = v[4] > 0.0 ? 1 : -1;
      if (!(feed > 0.0)) throw fail("an arc without a feed rate (F)");
      if (plane != 0) {
        // G18 / G19: the arc lies in XZ or YZ, its depth changes along it. Followed as chords
        // whose sagitta stays within kArcChordSagitta (0.1 um): the path's segments are straight
        // or XY arcs. rs274's coordinates are (first, second) = (Z, X) in XZ and (Y, Z) in YZ, the
        // third axis (Y or X) moving linearly; rotation > 0 turns from first towards second.
        const double p0[3] = {x, y, z};
        const int ax1 = plane == 1 ? 2 : 1, ax2 = plane == 1 ? 0 : 2, ax3 = plane == 1 ? 1 : 0;
        const double f0 = p0[ax1], s0 = p0[ax2], c1 = v[2], c2 = v[3];
        const double r0 = std::hypot(f0 - c1, s0 - c2), r1 = std::hypot(v[0] - c1, v[1] - c2);
        if (!(r0 > 0.0 && r1 > 0.0)) throw fail("an arc needs a radius: its start or end lies on its centre");
        if (std::abs(r1 - r0) * unit > std::max(kArcRadiusTolerance, kArcRadiusRelativeTolerance * r0 * unit)) {
          throw fail(fmt::format("the arc's end is not on its circle ({:.9g} and {:.9g} from the centre; LinuxCNC's "
                                 "tolerance: {:.3g} m or {:g} of the radius)",
                                 r1, r0, kArcRadiusTolerance, kArcRadiusRelativeTolerance));
        }
        const double a0 = std::atan2(s0 - c2, f0 - c1), a1 = std::atan2(v[1] - c2, v[0] - c1);
        double sweep = rotation > 0 ? a1 - a0 : a0 - a1;
        while (sweep <= 1e-12) sweep += 2.0 * kPi;
        const double r_min = std::min(r0, r1) * unit;
        const double chord = 2.0 * std::acos(std::max(-1.0, 1.0 - kArcChordSagitta / r_min));
        const int pieces = std::max(1, static_cast<int>(std::ceil(sweep / std::max(chord, 1e-6))));
        if (pieces > 100000) throw fail("an arc of more than 100000 chords (its radius is below a micrometre)");
        const double t0 = p0[ax3], t1 = v[5];
        double q[3] = {x, y, z};
        for (int k = 1; k <= pieces; ++k) {
          const double w = static_cast<double>(k) / pieces;
          double e[3];
          if (k == pieces) {
            e[ax1] = v[0];
            e[ax2] = v[1];
          } else {
            const double a = a0 + rotation * w * sweep, r = r0 + w * (r1 - r0);
            e[ax1] = c1 + r * std::cos(a);
            e[ax2] = c2 + r * std::sin(a);
          }
          e[ax3] = t0 + w * (t1 - t0);
          PathSegment c;
          c.kind = PathSegment::Kind::feed;
          c.to = to_xy(e[0], e[1]);
          c.depth_end = depth_at(e[2]);
          c.dz = (e[2] - q[2]) * unit;
          c.rpm = rpm;
          c.speed = feed * unit / 60.0;
          c.line = line > 0 ? line : last_line;
          add(c, to_xy(q[0], q[1]), q[2], e[2]);
          q[0] = e[0], q[1] = e[1], q[2] = e[2];
        }
        x = q[0], y = q[1], z = q[2];
        continue;
      }
      PathSegment s;
      s.kind = PathSegment::Kind::arc;
      s.to = to_xy(v[0], v[1]);
      s.centre = to_xy(v[2], v[3]);
      s.turn = rotation;
      s.depth_end = depth_at(v[5]);
      s.dz = (v[5] - z) * unit;
      s.rpm = rpm;
      s.speed = feed * unit / 60.0;
      s.line = line > 0 ? line : last_line;
      add(s, to_xy(x, y), z, v[5]);
      x = v[0], y = v[1], z = v[5];
    } else if (name == "DWELL") {
      PathSegment s;
      s.kind = PathSegment::Kind::dwell;
      s.to = to_xy(x, y);
      s.depth_end = depth_at(z);
      s.dwell = first(args);
      s.rpm = rpm;
      s.line = line > 0 ? line : last_line;
      add_one(s);
    } else if (name == "STRAIGHT_PROBE" || name == "RIGID_TAP") {
      throw fail(name + " cannot be run by the model (straight feeds, XY arcs, rapids and dwells can)");
    } else if (name == "NURBS_FEED" ||
               name.find("SPLINE") != std::string::npos) {
      throw fail(name + " cannot be run by the model (straight feeds, XY arcs, rapids and dwells can)");
    }
  }
  bool cuts = false;
  for (std::size_t i = 0; i < prog.path.size(); ++i) {
    const PathSegment::Kind k = prog.path.segment(i).kind;
    cuts = cuts || k == PathSegment::Kind::feed || k == PathSegment::Kind::arc;
  }
  if (prog.path.empty()) {
    throw ConfigError(fmt::format(
        "{}: the programme has no motion (no G0, G1, G2, G3 or G4 reaches the machine): there is nothing to "
        "simulate, and dexelmill does not run another path in its place",
        source));
  }
  if (!cuts) prog.warnings.push_back("the programme has no feed motion (G1, G2, G3): only rapids and dwells");
  return prog;
}

namespace {

// A word for the shell: in single quotes, each single quote closed, escaped and reopened.
std::string quoted(const std::string& word) {
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string directory_of(const std::string& file) {
  const std::filesystem::path p = std::filesystem::absolute(file).parent_path();
  return p.string();
}

// rs274 alone reads its tool table in inches (its canonical interface's external length unit);
// LinuxCNC's tables are in the machine's units. Lengths (X Y Z U V W, diameter D) are rescaled,
// the rest of each line is kept as written.
std::string tool_table_in_inches(const std::string& text, double units_to_m, const std::string& file) {
  const double scale = units_to_m / 0.0254;
  return map_lines(text, [&](const std::string& line, int n) {
    const auto semi = line.find(';');
    const std::string words = line.substr(0, semi);
    const std::string comment = semi == std::string::npos ? std::string() : line.substr(semi);
    std::istringstream ws(words);
    std::string w, rewritten;
    while (ws >> w) {
      const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(w[0])));
      if (std::string_view("XYZUVWD").find(c) != std::string_view::npos && w.size() > 1) {
        char* end = nullptr;
        const double v = std::strtod(w.c_str() + 1, &end);
        if (end == w.c_str() + 1 || *end != '\0' || !std::isfinite(v)) {
          throw ConfigError(fmt::format("{}:{}: tool table word {} is not a number", file, n, w));
        }
        w = fmt::format("{}{:.17g}", c, v * scale);
      }
      rewritten += (rewritten.empty() ? "" : " ") + w;
    }
    return rewritten + (comment.empty() ? "" : " ") + comment;
  });
}

// Where an interpreter error's block (as rs274 printed it) stands: "file:line", the programme's
// own line (its N word or its text) or a line of a subroutine file on the search path.
std::string locate_block(const std::string& file, const std::string& text, const std::string& block,
                         const std::vector<std::string>& dirs) {
  if (block.size() > 1 && block[0] == 'N' && std::isdigit(static_cast<unsigned char>(block[1]))) {
    return fmt::format("{}:{}", file, std::atoi(block.c_str() + 1));
  }
  if (const int line = find_line(text, block); line > 0) return fmt::format("{}:{}", file, line);
  for (const std::string& dir : dirs) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.path().extension() != ".ngc" || !entry.is_regular_file(ec)) continue;
      if (const int line = find_line(read_file(entry.path().string()), block); line > 0) return fmt::format("{}:{}", entry.path().string(), line);
    }
  }
  return block.empty() ? fmt::format("{} (after its last line)", file) : fmt::format("{} (the block \"{}\")", file, block);
}

// The programme's moves at full precision through LinuxCNC's Python gcode module (the one AXIS's
// preview uses): a canon that prints each motion with 17 digits. The module reports inches; the
// tool table is the one written for rs274 (in inches too).
constexpr const char* kPreciseMoves = R"(import ctypes
import gcode

# LinuxCNC 2.9's interpreter looks tools up in the tool memory map that rs274 left in HOME
# (.tool.mmap, rs274 ran here just before): attach to it as its user, as a GUI does.
try:
    ctypes.CDLL("libtooldata.so.0")._Z14tool_mmap_userv()
except (OSError, AttributeError):
    pass

tools = {}
for line in open("tool.tbl"):
    words = line.split(";")[0].split()
    w = {x[0].upper(): x[1:] for x in words if len(x) > 1}
    if "P" in w:
        tools[int(w["P"])] = (int(w.get("T", w["P"])), float(w.get("Z", 0)), float(w.get("D", 0)))


class Canon:
    def __init__(self):
        self.parameter_file = "precise.var"
        for a in "xyzabcuvw":
            setattr(self, "g5x_offset_" + a, 0.0)
            setattr(self, "g92_offset_" + a, 0.0)

    def put(self, kind, *v):
        print(kind + "".join(" %r" % float(x) for x in v))

    def straight_traverse(self, x, y, z, a, b, c, u, v, w):
        self.put("T", x, y, z, a, b, c)

    def straight_feed(self, x, y, z, a, b, c, u, v, w):
        self.put("F", x, y, z, a, b, c)

    def arc_feed(self, fe, se, fa, sa, rot, aep, a, b, c, u, v, w):
        self.put("A", fe, se, fa, sa, rot, aep, a, b, c)

    def straight_probe(self, *v):
        self.put("P")

    def rigid_tap(self, *v):
        self.put("R")

    def get_tool(self, pocket):
        t, z, d = tools.get(pocket, (pocket, 0.0, 0.0))
        return (t, 0.0, 0.0, z, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, d, 0.0, 0.0, 0)

    def get_external_length_units(self):
        return 1.0 / 25.4

    def get_external_angular_units(self):
        return 1.0

    def get_external_angle_units(self):
        return 1.0

    def get_axis_mask(self):
        return 7

    def get_block_delete(self):
        return False

    def check_abort(self):
        return False

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        return lambda *a: None


open("precise.var", "w").close()
gcode.parse("program.ngc", Canon(), "G21", "")
)";

// Runs kPreciseMoves in dir (rs274's, after it); empty with *why set where Debian's python3 or
// its gcode module is not there or fails (also by a signal: it is LinuxCNC's own code).
std::vector<PreciseMove> precise_moves(const std::string& dir, std::string* why) {
  std::ofstream(dir + "/precise_moves.py") << kPreciseMoves;
  const std::string cmd = fmt::format("cd {} && HOME={} INI_FILE_NAME={} /usr/bin/python3 precise_moves.py 2>precise.err </dev/null",
                                      quoted(dir), quoted(dir), quoted(dir + "/rs274.ini"));
  std::vector<PreciseMove> moves;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) {
    *why = "cannot run /usr/bin/python3";
    return moves;
  }
  std::string out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = pclose(p);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    if (WIFEXITED(status) && WEXITSTATUS(status) > 128) {  // the shell's code for a signal
      *why = fmt::format("/usr/bin/python3 with LinuxCNC's gcode module stopped by signal {}", WEXITSTATUS(status) - 128);
      return {};
    }
    std::string err = read_file(dir + "/precise.err");
    const auto last = err.find_last_not_of('\n');
    err = last == std::string::npos ? std::string("no message") : err.substr(err.rfind('\n', last) + 1, std::string::npos);
    *why = fmt::format("/usr/bin/python3 with LinuxCNC's gcode module failed ({})", err.substr(0, err.find('\n')));
    return {};
  }
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    PreciseMove m;
    ls >> m.kind;
    double x = 0.0;
    while (ls >> x) m.v.push_back(x);
    moves.push_back(std::move(m));
  }
  return moves;
}

}  // namespace

GcodeProgram import_gcode(const std::string& file, const MachineMap& machine, const GcodeOptions& options) {
  const std::string text = read_text(file);
  const std::string rs274 = find_rs274();
  // rs274 runs in a private temporary directory, which is also its HOME (it writes its tool
  // memory map, .tool.mmap, there) and holds its INI, tool table, parameter file and messages:
  // imports at the same time share no file.
  char dir_template[] = "/tmp/dexelmill-gcode-XXXXXX";
  const char* dir_c = mkdtemp(dir_template);
  if (dir_c == nullptr) throw ConfigError("cannot create a temporary directory for rs274");
  const std::string dir = dir_c;
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  } cleanup{dir};
  std::vector<std::string> search{directory_of(file)};
  for (const std::string& d : options.subroutine_path) search.push_back(std::filesystem::absolute(d).string());
  {
    std::ofstream(dir + "/program.ngc") << number_lines(text);
    std::ofstream ini(dir + "/rs274.ini");
    ini << "[RS274NGC]\nPARAMETER_FILE = " << dir << "/rs274.var\nSUBROUTINE_PATH = ";
    for (std::size_t i = 0; i < search.size(); ++i) ini << (i ? ":" : "") << search[i];
    ini << "\n";
    std::ofstream table(dir + "/tool.tbl");
    if (!options.tool_table.empty()) {
      table << tool_table_in_inches(read_text(options.tool_table), machine.units_to_m, options.tool_table);
    } else {
      // Any tool number a programme names (T1-T1000: LinuxCNC's pockets) is the scenario's tool.
      const double d_inch = options.tool_diameter / 0.0254;
      for (int t = 1; t <= 1000; ++t) table << fmt::format("T{} P{} D{:.17g} ;dexelmill: the scenario's tool\n", t, t, d_inch);
    }
  }
  const std::string cmd = fmt::format("cd {} && HOME={} {} -i rs274.ini -t tool.tbl -v rs274.var -g program.ngc 2>rs274.err </dev/null",
                                      quoted(dir), quoted(dir), quoted(rs274));
  std::string canonical;
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) throw ConfigError(fmt::format("{}: cannot run {}", file, rs274));
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) canonical += buf;
  const int status = pclose(p);
  const std::string err = read_file(dir + "/rs274.err");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    // rs274 prints the message, then the offending block as it read it (with our N word).
    std::istringstream es(err);
    std::string l, message, block;
    while (std::getline(es, l)) {
      if (l == "executing" || l.empty() || l.rfind("link (updating variable file)", 0) == 0) continue;
      if (message.empty()) message = l;
      else block = l;
    }
    std::string hint;
    if (message.find("Requested tool") != std::string::npos) {
      hint = options.tool_table.empty() ? " (the default tool table holds T1-T1000; path.tool_table names another)"
                                        : fmt::format(" (not in path.tool_table = {})", options.tool_table);
    } else if (message.find("cutter compensation") != std::string::npos || message.find("with comp") != std::string::npos) {
      hint = options.tool_table.empty()
                 ? fmt::format(" (cutter compensation with the scenario's tool, {:g} mm across; path.tool_table gives "
                               "the programme's own tools)", options.tool_diameter * 1e3)
                 : fmt::format(" (cutter compensation with the tools of {})", options.tool_table);
    } else if (message.find("Bad character 'u'") != std::string::npos || message.find("Bad character 'v'") != std::string::npos ||
               message.find("Bad character 'w'") != std::string::npos) {
      hint = " (LinuxCNC's rs274 reads the axes X, Y, Z, A, B, C: U, V, W words cannot be run)";
    } else if (message.find("Unable to open file") != std::string::npos) {
      std::string where;
      for (std::size_t i = 0; i < search.size(); ++i) where += (i ? ", " : "") + search[i];
      hint = fmt::format(" (subroutine files are searched in {}; path.subroutine_path adds directories)", where);
    }
    throw ConfigError(fmt::format("{}: G-code error: {}{}", locate_block(file, text, block, search),
                                  message.empty() ? std::string("rs274 failed") : message, hint));
  }
  std::string why;
  const std::vector<PreciseMove> precise = precise_moves(dir, &why);
  GcodeProgram prog = parse_canonical(canonical, file, machine, why.empty() ? &precise : nullptr);
  if (!why.empty()) {
    prog.warnings.push_back("the moves' coordinates are rs274's, rounded to four decimals of the programme's unit: " +
                            why);
  }
  return prog;
}

}  // namespace dexelmill::config
