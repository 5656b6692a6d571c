#include "dexelmill/config/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <set>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

#include "dexelmill/config/gcode.hpp"
#include "dexelmill/dexel_grid.hpp"
#include "dexelmill/keys.hpp"

namespace dexelmill {

namespace {

constexpr double kDeg = kPi / 180.0;


std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// Reads the keys of one table: defaults, ranges and units from the key table (keys.hpp), and
// refuses keys the table does not know.
class TableReader {
 public:
  // name: the table as shown in messages ("structure.modes[2]"); table_key: its name in the key
  // table ("structure.modes").
  TableReader(const toml::table* table, std::string name, std::string table_key = "")
      : table_(table), name_(std::move(name)), table_key_(table_key.empty() ? name_ : std::move(table_key)) {
    for (const Key& k : keys()) {
      if (k.table == table_key_) known_.emplace_back(k.name);
    }
  }

  double number(const char* key) const { return number(key, spec(key).value); }
  double number(const char* key, double fallback) const {
    const Key& k = spec(key);
    const toml::node* n = find(key);
    if (n == nullptr) return fallback;
    double v = 0.0;
    if (auto i = n->value_exact<int64_t>()) {
      v = static_cast<double>(*i);
    } else if (auto f = n->value_exact<double>()) {
      v = *f;
    } else {
      throw ConfigError(fmt::format("{} must be a number ({}), got {}", path(key), k.unit.empty() ? "a ratio" : k.unit,
                                    type_name(*n)));
    }
    check_key(k, v, path(key));
    return v;
  }

  int integer(const char* key) const { return integer(key, static_cast<int>(spec(key).value)); }
  int integer(const char* key, int fallback) const {
    const Key& k = spec(key);
    const toml::node* n = find(key);
    if (n == nullptr) return fallback;
    auto i = n->value_exact<int64_t>();
    if (!i) throw ConfigError(fmt::format("{} must be an integer, got {}", path(key), type_name(*n)));
    if (*i < k.lo || *i > k.hi) {
      throw ConfigError(fmt::format("{} = {} is out of range: allowed {}", path(key), *i, k.range_text()));
    }
    return static_cast<int>(*i);
  }

  std::string text(const char* key) const {
    spec(key);
    const toml::node* n = find(key);
    if (n == nullptr) return "";
    auto s = n->value_exact<std::string>();
    if (!s || s->empty()) throw ConfigError(fmt::format("{} must be a non-empty string, got {}", path(key), type_name(*n)));
    return *s;
  }

  // The word given, or the key's default ("" for an optional key).
  std::string choice(const char* key) const {
    const Key& k = spec(key);
    return choice(key, k.optional ? std::string() : std::string(k.shown_default));
  }
  std::string choice(const char* key, const std::string& fallback) const {
    const Key& k = spec(key);
    const toml::node* n = find(key);
    if (n == nullptr) return fallback;
    auto s = n->value_exact<std::string>();
    if (!s) throw ConfigError(fmt::format("{} must be a string, got {}", path(key), type_name(*n)));
    if (k.allows(*s)) return *s;
    std::string words(k.choices);
    for (std::size_t i = words.find('|'); i != std::string::npos; i = words.find('|', i)) words.replace(i, 1, ", ");
    throw ConfigError(fmt::format("{} = \"{}\" is not allowed: use one of {}", path(key), *s, words));
  }

  // The value a choice stands for: `values` lists them in the key table's order of the words
  // (keys.cpp), so that the words are written there only. fallback: the word when the key is absent
  // (nullptr: the key's default).
  template <class T>
  T pick(const char* key, std::initializer_list<T> values, const char* fallback = nullptr) const {
    const Key& k = spec(key);
    if (static_cast<int>(values.size()) != k.choice_count()) {
      throw std::logic_error(fmt::format("{}: {} values for the key table's {} choices", path(key), values.size(),
                                         k.choice_count()));
    }
    const std::string word = fallback != nullptr ? choice(key, fallback) : choice(key);
    return values.begin()[k.choice_index(word)];
  }

  // A pair (2 numbers) or a per-tooth array (count numbers); empty when the key is absent.
  std::vector<double> numbers(const char* key, std::size_t count = 2) const {
    const Key& k = spec(key);
    const toml::node* n = find(key);
    if (n == nullptr) return {};
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      throw ConfigError(fmt::format("{} must be an array of numbers ({}), got {}", path(key), k.unit,
                                    type_name(*n)));
    }
    if (a->size() != count) {
      throw ConfigError(fmt::format("{} has {} elements: allowed {}{}", path(key), a->size(), count,
                                    k.kind == KeyKind::per_tooth ? " (one per tooth, tool.teeth)" : ""));
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      double v = 0.0;
      if (auto iv = e.value_exact<int64_t>()) {
        v = static_cast<double>(*iv);
      } else if (auto fv = e.value_exact<double>()) {
        v = *fv;
      } else {
        throw ConfigError(fmt::format("{}[{}] must be a number ({}), got {}", path(key), i, k.unit,
                                      type_name(e)));
      }
      check_key(k, v, fmt::format("{}[{}]", path(key), i));
      out.push_back(v);
    }
    return out;
  }

  // An array of [x, y] points (m), at least `min_count`.
  std::vector<Vec2> points(const toml::node* n, const std::string& key, std::size_t min_count) const {
    const toml::array* a = n == nullptr ? nullptr : n->as_array();
    if (a == nullptr) {
      throw ConfigError(fmt::format("{} must be an array of [x, y] points (m)", key));
    }
    if (a->size() < min_count) {
      throw ConfigError(fmt::format("{} has {} points: a polygon needs at least {}", key, a->size(), min_count));
    }
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::array* p = a->get(i)->as_array();
      const std::string pk = fmt::format("{}[{}]", key, i);
      if (p == nullptr || p->size() != 2) throw ConfigError(fmt::format("{} must be a point [x, y] (m)", pk));
      double c[2] = {0.0, 0.0};
      for (std::size_t d = 0; d < 2; ++d) {
        const toml::node& e = *p->get(d);
        if (auto iv = e.value_exact<int64_t>()) {
          c[d] = static_cast<double>(*iv);
        } else if (auto fv = e.value_exact<double>()) {
          c[d] = *fv;
        } else {
          throw ConfigError(fmt::format("{}[{}] must be a number (m), got {}", pk, d, type_name(e)));
        }
        check_key(spec("outline"), c[d], fmt::format("{}[{}]", pk, d));
      }
      out.push_back({c[0], c[1]});
    }
    return out;
  }
  const toml::node* node(const char* key) const { return find(key); }

  void finish() const {
    if (table_ == nullptr) return;
    for (const auto& [k, v] : *table_) {
      bool ok = false;
      for (const auto& name : known_) ok = ok || name == k.str();
      if (!ok) {
        throw ConfigError(fmt::format("unknown key {}.{}: [{}] knows {}", name_, k.str(), name_,
                                      join(known_)));
      }
    }
  }

 private:
  const toml::node* find(const char* key) const {
    return table_ == nullptr ? nullptr : table_->get(key);
  }
  std::string path(const char* key) const { return name_ + "." + key; }
  const Key& spec(const char* k) const { return dexelmill::key(table_key_ + "." + k); }
  static std::string type_name(const toml::node& n) {
    std::ostringstream s;
    s << n.type();
    return s.str();
  }

  const toml::table* table_;
  std::string name_;
  std::string table_key_;
  std::vector<std::string> known_;
};

// [[path.segment]]: to = [x, y] (m), optional arc_center = [x, y] with turn = "ccw" | "cw", and
// feed (m/s), rpm and depth (m) that default to path.feed, spindle.rpm and cutting.depth; with
// depth_to (m) the segment ramps from its depth (default: where the one before ended) to it; z and
// z_to give the tool tip's height instead (depth = workpiece.z[1] - z).
void read_segments(const toml::array& segments, Scenario& sc) {
  sc.program.set_start(sc.start, sc.depth, sc.rpm);
  double depth = sc.depth;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const toml::table* t = segments.get(i)->as_table();
    const std::string name = fmt::format("path.segment[{}]", i);
    if (t == nullptr) throw ConfigError(fmt::format("{} must be a table {{to = [x, y], ...}}", name));
    TableReader r(t, name, "path.segment");
    const auto to = r.numbers("to");
    if (to.empty()) throw ConfigError(fmt::format("{}.to is missing: the end point [x, y] in m", name));
    const auto centre = r.numbers("arc_center");
    const std::string turn = r.choice("turn");
    if (!centre.empty() && turn.empty()) throw ConfigError(fmt::format("{}: an arc needs turn = \"ccw\" or \"cw\"", name));
    if (centre.empty() && !turn.empty()) throw ConfigError(fmt::format("{}.turn needs arc_center", name));
    PathSegment s;
    s.line = static_cast<int>(i) + 1;
    s.speed = r.number("feed", sc.feed);
    s.rpm = r.number("rpm", sc.rpm);
    // The tool tip's height z instead of the depth: depth = top - z, the top being workpiece.z[1]
    // (0 without workpiece.z); the tip above the top cuts nothing.
    const double top = sc.model.workpiece.layered ? sc.model.workpiece.z_top : 0.0;
    for (const auto& [zk, dk] : {std::pair{"z", "depth"}, std::pair{"z_to", "depth_to"}}) {
      if (r.node(zk) != nullptr && r.node(dk) != nullptr) {
        throw ConfigError(fmt::format("{}.{} and {}.{} exclude each other: the depth is workpiece.z[1] - z", name, zk, name, dk));
      }
    }
    const auto depth_of = [&](const char* zk, const char* dk, double fallback) {
      if (r.node(zk) != nullptr) return std::max(0.0, top - r.number(zk));
      return r.number(dk, fallback);
    };
    const bool ramp = r.node("depth_to") != nullptr || r.node("z_to") != nullptr;
    const double d = depth_of("z", "depth", ramp ? depth : sc.depth);
    // A ramp: the depth runs from the segment's start (its `depth`, else the previous segment's
    // end) to depth_to along it.
    const double d_end = depth_of("z_to", "depth_to", d);
    if (d > 1.0 || d_end > 1.0) throw ConfigError(fmt::format("{}: a depth of cut beyond 1 m (z = top - depth)", name));
    r.finish();
    if (d != depth) {  // the depth steps at the segment's start
      PathSegment step;
      step.kind = PathSegment::Kind::dwell;
      step.to = sc.program.empty() ? sc.start : sc.program.segment(sc.program.size() - 1).to;
      step.depth_end = d;
      step.rpm = s.rpm;
      step.line = s.line;
      sc.program.add(step);
      depth = d;
    }
    s.depth_end = d_end;
    s.dz = d - d_end;  // the tip's travel in z: the feed is along the path in space, as G1's
    depth = d_end;
    s.to = {to[0], to[1]};
    if (!centre.empty()) {
      s.kind = PathSegment::Kind::arc;
      s.centre = {centre[0], centre[1]};
      s.turn = turn == "cw" ? -1 : 1;
    }
    try {
      sc.program.add(s);
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("{}: {}", name, e.what()));
    }
  }
}

void apply_override(toml::table& root, const std::string& item) {
  const auto eq = item.find('=');
  const auto dot = item.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq) {
    throw ConfigError(fmt::format("--set {}: expected table.key=value, e.g. simulation.dt=5e-4", item));
  }
  for (char c : item) {
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t') {
      throw ConfigError(fmt::format(
          "--set {}: contains a control character (a line break?): give one table.key=value per --set",
          item.substr(0, item.find_first_of("\r\n"))));
    }
  }
  const std::string table = item.substr(0, dot);
  const std::string key = item.substr(dot + 1, eq - dot - 1);
  const std::string value = item.substr(eq + 1);
  if (table.empty() || key.empty()) {
    throw ConfigError(fmt::format("--set {}: expected table.key=value", item));
  }
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", value}};  // a bare word: take it as a string
  }
  if (!root.contains(table)) root.insert(table, toml::table{});
  toml::table* t = root[table].as_table();
  if (t == nullptr) throw ConfigError(fmt::format("--set {}: {} is not a table", item, table));
  t->insert_or_assign(key, *parsed.get("v"));
}

}  // namespace

std::size_t Scenario::cycles() const noexcept {
  return static_cast<std::size_t>(std::llround(duration / model.cycle_time()));
}

Input Scenario::input_at(double t) const noexcept {
  if (!program.empty()) return program.at(t);
  Input in;
  in.u_x = start.x + feed * t * std::cos(feed_direction);
  in.u_y = start.y + feed * t * std::sin(feed_direction);
  in.spindle_rpm = rpm;
  in.depth = depth;
  return in;
}

namespace {

// The largest depth of cut of the run (m): the straight path's, or the programme's deepest point.
double largest_depth(const Scenario& sc) {
  if (sc.program.empty()) return sc.depth;
  double d = 0.0;
  for (std::size_t i = 0; i < sc.program.size(); ++i) {
    d = std::max({d, sc.program.segment(i).depth_end, sc.program.depth_from(i)});
  }
  return d;
}

// tool.slices (0: automatic) into Model::tool.slices, and the layers of a 2.5D workpiece.
// Automatic: as many slices as make a slice's lag (its height times tan(helix) / radius) no more
// than the spindle's turn in one process step, so that the helical edge enters the cut step by
// step rather than slice by slice; one for a straight tool.
}  // namespace

namespace {
// path.feed_override and path.spindle_override: the programmed feeds (not rapids or dwells) and
// spindle speeds times the factors, as a CNC's overrides apply them; the programme's times follow.
void apply_overrides(Scenario& sc, double feed, double spindle) {
  if (feed == 1.0 && spindle == 1.0) return;
  const auto rpm_of = [&](double rpm, const std::string& where) {
    const double r = rpm * spindle;
    if (r > kMaxInputRpm) {
      throw ConfigError(fmt::format("path.spindle_override = {:g} makes the spindle speed of {} {:g} rev/min: allowed "
                                    "at most {:g} rev/min", spindle, where, r, kMaxInputRpm));
    }
    return r;
  };
  sc.feed *= feed;
  sc.rpm = rpm_of(sc.rpm, "spindle.rpm");
  if (sc.program.empty()) return;
  Path scaled;
  scaled.set_start(sc.program.start(), sc.program.start_depth(), rpm_of(sc.program.start_rpm(), "the start"));
  for (std::size_t i = 0; i < sc.program.size(); ++i) {
    PathSegment s = sc.program.segment(i);
    if (s.kind == PathSegment::Kind::feed || s.kind == PathSegment::Kind::arc) s.speed *= feed;
    s.rpm = rpm_of(s.rpm, fmt::format("{} line {}", sc.program_source, s.line));
    scaled.add(s);
  }
  sc.program = std::move(scaled);
}
}  // namespace

namespace {

// The general workpiece's capacity from the programme (issue 26): each dexel line's material is
// followed through the programme's moves, the disc swept along each (a stadium; arcs as chords
// with a sagitta of a quarter line spacing; on the layered block each layer by the moves whose
// tip goes below its top, clipped there), and the most pieces a line holds at once is counted.
// The tooth-by-tooth cut differs from the swept disc by a feed per tooth at its front, which can
// hold one more piece for a moment: kCapacityMargin.
constexpr int kCapacityMargin = 2;

struct Chord {
  Vec2 a, b;
  double depth_a, depth_b;  // m
  int line;
};

// The x extent of the stadium (segment a-b buffered by r) on the line at `v` of family f (f = 0:
// lines along x at y = v; 1: along y at x = v, with the coordinates swapped); false if it misses.
bool stadium_on_line(Vec2 a, Vec2 b, double r, double v, double* lo, double* hi) {
  double x0 = 1e300, x1 = -1e300;
  const auto disc = [&](Vec2 c) {
    const double dy = v - c.y;
    if (std::abs(dy) > r) return;
    const double w = std::sqrt(r * r - dy * dy);
    x0 = std::min(x0, c.x - w);
    x1 = std::max(x1, c.x + w);
  };
  disc(a);
  disc(b);
  const Vec2 d = b - a;
  const double len = norm(d);
  if (len > 0.0 && d.y != 0.0) {
    const Vec2 n{-d.y / len, d.x / len};
    for (double side : {-1.0, 1.0}) {
      const double t = (v - a.y - side * r * n.y) / d.y;
      if (t >= 0.0 && t <= 1.0) {
        const double x = a.x + side * r * n.x + t * d.x;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
      }
    }
  }
  if (!(x0 <= x1)) return false;
  *lo = x0;
  *hi = x1;
  return true;
}

}  // namespace

CapacityNeed intervals_needed(const Scenario& sc) {
  CapacityNeed need;
  const Model& m = sc.model;
  if (!m.workpiece.general || sc.program.empty()) return need;
  // A grid the model refuses (more than kMaxGridBytes: Model::validate says why and what to change)
  // is not counted line by line: that took minutes for a 8 m outline at 1 um (fuzz_scenario).
  if (!(m.grid_bytes() <= kMaxGridBytes)) return need;
  const double r = m.tool.radius, spacing = m.workpiece.spacing;
  const Path& p = sc.program;
  // The moves as chords, in order.
  std::vector<Chord> chords;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const PathSegment& s = p.segment(i);
    if (s.kind == PathSegment::Kind::dwell) continue;  // rapids count: they cut where they pass (a warning says so)
    int n = 1;
    if (s.kind == PathSegment::Kind::arc) {
      const double radius = std::max(norm(p.from(i) - s.centre), norm(s.to - s.centre));
      const double length = s.speed * (p.t_end(i) - p.t_begin(i));
      const double chord = std::sqrt(8.0 * radius * 0.25 * spacing);
      n = std::clamp(static_cast<int>(std::ceil(length / std::max(chord, 1e-9))), 1, 100000);
    }
    Input prev = p.at(p.t_begin(i));
    prev.u_x = p.from(i).x;
    prev.u_y = p.from(i).y;
    prev.depth = p.depth_from(i);
    for (int k = 1; k <= n; ++k) {
      const Input e = k == n ? Input{s.to.x, s.to.y, 0.0, s.depth_end}
                             : p.at(p.t_begin(i) + (p.t_end(i) - p.t_begin(i)) * k / n);
      chords.push_back({{prev.u_x, prev.u_y}, {e.u_x, e.u_y}, prev.depth, e.depth, s.line});
      prev = e;
    }
  }
  const Outline outline = m.workpiece.shape();
  double bx0 = outline.outer[0].x, bx1 = bx0, by0 = outline.outer[0].y, by1 = by0;
  for (const Vec2& q : outline.outer) {
    bx0 = std::min(bx0, q.x);
    bx1 = std::max(bx1, q.x);
    by0 = std::min(by0, q.y);
    by1 = std::max(by1, q.y);
  }
  // Layers: the depth below which a move cuts layer k (its top), as depth of cut: the top of the
  // block less the layer's top (and the corner: the side edges' reach starts there). One layer
  // otherwise, cut wherever the depth is positive.
  std::vector<double> reach;  // depth of cut at which each layer starts to be cut (m)
  if (m.workpiece.layered) {
    for (std::size_t k = 0; k + 1 < m.workpiece.layers.size(); ++k) {
      reach.push_back(m.workpiece.z_top - m.workpiece.layers[k + 1]);
    }
  } else {
    reach.push_back(0.0);
  }
  std::vector<LineCrossing> cross;
  using Pieces = std::vector<std::pair<double, double>>;
  Pieces scratch;
  for (int f = 0; f < 2; ++f) {
    const double lo = f == 0 ? by0 : bx0, hi = f == 0 ? by1 : bx1;
    const int lines = std::max(1, static_cast<int>(std::ceil((hi - lo) / spacing - 1e-9)));
    const double dv = (hi - lo) / lines;
    for (double depth0 : reach) {
      std::vector<Pieces> material(static_cast<std::size_t>(lines));
      for (int k = 0; k < lines; ++k) {
        cross.clear();
        line_crossings(outline, f, lo + (k + 0.5) * dv, &cross);
        for (std::size_t q = 0; q + 1 < cross.size(); q += 2) material[k].push_back({cross[q].u, cross[q + 1].u});
      }
      const auto swap = [f](Vec2 v) { return f == 0 ? v : Vec2{v.y, v.x}; };
      for (const Chord& c : chords) {
        // The part of the chord that cuts this layer (depth beyond depth0), depth linear along it.
        const double da = c.depth_a - depth0, db = c.depth_b - depth0;
        if (!(da > 0.0 || db > 0.0)) continue;
        double t0 = 0.0, t1 = 1.0;
        if (da <= 0.0) t0 = da / (da - db);
        if (db <= 0.0) t1 = da / (da - db);
        const Vec2 a = swap(c.a + t0 * (c.b - c.a)), b = swap(c.a + t1 * (c.b - c.a));
        const int k0 = std::max(0, static_cast<int>(std::floor((std::min(a.y, b.y) - r - lo) / dv - 0.5)));
        const int k1 = std::min(lines - 1, static_cast<int>(std::ceil((std::max(a.y, b.y) + r - lo) / dv - 0.5)));
        for (int k = k0; k <= k1; ++k) {
          double x0 = 0.0, x1 = 0.0;
          if (!stadium_on_line(a, b, r, lo + (k + 0.5) * dv, &x0, &x1)) continue;
          Pieces& line = material[static_cast<std::size_t>(k)];
          bool meets = false;  // most moves pass over material already cut: nothing to do
          for (const auto& [u0, u1] : line) meets = meets || (u1 > x0 && u0 < x1);
          if (!meets) continue;
          scratch.clear();
          for (const auto& [u0, u1] : line) {
            if (u1 <= x0 || u0 >= x1) {
              scratch.push_back({u0, u1});
              continue;
            }
            if (u0 < x0) scratch.push_back({u0, x0});
            if (u1 > x1) scratch.push_back({x1, u1});
          }
          line.swap(scratch);
          if (static_cast<int>(line.size()) + kCapacityMargin > need.intervals) {
            need.intervals = static_cast<int>(line.size()) + kCapacityMargin;
            need.line = c.line;
            need.family = f;
            need.at = lo + (k + 0.5) * dv;
          }
        }
      }
    }
  }
  return need;
}

bool follow_any_path(Scenario& sc) {
  if (!sc.material_auto || sc.model.workpiece.general) return false;
  sc.model.workpiece.general = true;  // its spacing and intervals were read with the rest
  sc.model.validate();
  return true;
}

void resolve_slices(Scenario& sc) {
  const int given = sc.slices_given;
  Model& m = sc.model;
  const double depth = m.workpiece.layered ? std::min(largest_depth(sc), m.workpiece.z_top - m.workpiece.z_bottom)
                                           : largest_depth(sc);
  int n = given;
  if (n == 0) {
    n = 1;
    double rpm = sc.rpm;
    for (std::size_t i = 0; i < sc.program.size(); ++i) rpm = std::max(rpm, sc.program.segment(i).rpm);
    double turn = rpm * 2.0 * kPi / 60.0 * m.dt;
    if (m.max_angle_per_step > 0.0) turn = std::min(turn, m.max_angle_per_step);
    const double lag = depth * std::tan(m.tool.helix) / m.tool.radius;
    if (lag > 0.0 && turn > 0.0) {
      n = static_cast<int>(std::clamp(std::ceil(lag / turn - 1e-9), 1.0, static_cast<double>(kAutoSlices)));
      // Within half the memory allowed: a slice holds a whole workpiece.
      Model one = m;
      one.tool.slices = 1;
      one.workpiece.layered = false;
      const double per_slice = one.material_bytes();
      n = std::max(1, std::min(n, static_cast<int>(0.5 * kMaxGridBytes / per_slice)));
    }
  }
  m.tool.slices = n;
  if (!m.workpiece.layered) return;
  // Layers: boundaries at the bottom, the top and every depth the programme cuts at (so that
  // passes at different depths meet at a boundary), each gap above the deepest cut divided into
  // layers no thicker than the deepest cut over the slices.
  const double bottom = m.workpiece.z_bottom, top = m.workpiece.z_top;
  std::vector<double> levels = {bottom, top};
  const auto level = [&](double d) {
    const double zz = top - d;
    if (zz > bottom + 1e-9 && zz < top - 1e-9) levels.push_back(zz);
  };
  level(sc.depth);
  for (std::size_t i = 0; i < sc.program.size(); ++i) {
    level(sc.program.segment(i).depth_end);
    level(sc.program.depth_from(i));
  }
  std::sort(levels.begin(), levels.end());
  const double thickest = (depth > 0.0 ? depth : top - bottom) / n;
  std::vector<double> layers = {levels[0]};
  for (std::size_t i = 1; i < levels.size(); ++i) {
    const double gap = levels[i] - layers.back();
    if (gap <= 1e-9) continue;
    // Below the deepest cut the material is never reached: one layer (the gap is reached when
    // its lower end lies above the deepest tip).
    const bool reached = layers.back() > top - depth - 1e-9;
    const int parts = reached ? static_cast<int>(std::ceil(gap / thickest - 1e-9)) : 1;
    if (static_cast<int>(layers.size()) - 1 + parts > kMaxSlices) {
      throw ConfigError(fmt::format(
          "workpiece.z = [{:g}, {:g}] m with tool.slices = {} and the programme's depths needs more than {} "
          "layers; use fewer tool.slices or a thinner workpiece",
          bottom, top, n, kMaxSlices));
    }
    const double z0 = layers.back();
    for (int p = 1; p <= parts; ++p) layers.push_back(p == parts ? levels[i] : z0 + gap * p / parts);
  }
  m.workpiece.layers = std::move(layers);
}

namespace {

// The refusals of flag::path_not_representable, decided before the run for the straight path of a
// scenario (the simulator would halt on the same conditions).
void check_path(const Scenario& sc) {
  // A programme, or the general workpiece: update() halts where the model cannot follow.
  if (!sc.straight() || sc.model.workpiece.general) return;
  if (!(sc.depth > 0.0)) return;  // nothing is cut
  const WorkpieceParams& w = sc.model.workpiece;
  const double r = sc.model.tool.radius;
  const Vec2 a = sc.start;
  const Vec2 b{a.x + sc.feed * sc.duration * std::cos(sc.feed_direction),
               a.y + sc.feed * sc.duration * std::sin(sc.feed_direction)};
  const bool over = std::max(a.x, b.x) + r > w.x_begin && std::min(a.x, b.x) - r < w.x_end &&
                    std::max(a.y, b.y) + r > w.y_begin && std::min(a.y, b.y) - r < w.y_end;
  if (!over) return;  // the tool never comes near the workpiece
  if (sc.feed_direction != 0.0 && sc.feed_direction != kPi) {
    throw ConfigError(fmt::format(
        "path.direction_deg = {:g} crosses the workpiece: the present material model (one "
        "interval per dexel, entered from the -x face) follows cuts along x only "
        "(path.direction_deg = 0 or 180); other directions are refused rather than answered with "
        "wrong forces",
        sc.feed_direction * 180.0 / kPi));
  }
  // The disc at the start must stand in front of the face in every row of the workpiece it covers.
  const double dy = a.y < w.y_begin ? w.y_begin - a.y : a.y > w.y_end ? a.y - w.y_end : 0.0;
  if (dy >= r) return;
  const double reach = a.x + std::sqrt(r * r - dy * dy);
  if (reach > w.x_begin + kEntryMarginOfRadius * r + sc.model.tolerance) {
    throw ConfigError(fmt::format(
        "path.start = [{:g}, {:g}] m puts the tool inside or past the workpiece (its disc reaches "
        "x = {:g} m, the face workpiece.x[0] is at {:g} m): the present model enters material "
        "from the -x face only; start with path.start[0] <= {:g} m",
        a.x, a.y, reach, w.x_begin, w.x_begin - std::sqrt(r * r - dy * dy)));
  }
}

}  // namespace

void Scenario::validate() const {
  model.validate();
  check_path(*this);
  if (model.workpiece.layered) {
    // A 2.5D workpiece: the tip (z_top - depth) stays within it.
    const double thickness = model.workpiece.z_top - model.workpiece.z_bottom;
    const auto below = [&](double d, const std::string& where) {
      if (d > thickness + 1e-9) {
        throw ConfigError(fmt::format(
            "{}: the tool tip at z = {:g} m (depth {:g} m below the top) is below the workpiece's bottom "
            "workpiece.z[0] = {:g} m; the model holds the material between workpiece.z[0] and workpiece.z[1]",
            where, model.workpiece.z_top - d, d, model.workpiece.z_bottom));
      }
    };
    if (program.empty()) below(depth, "cutting.depth");
    for (std::size_t i = 0; i < program.size(); ++i) {
      const PathSegment& sg = program.segment(i);
      const std::string where = program_source == "[[path.segment]]"
                                    ? fmt::format("path.segment[{}]", sg.line - 1)
                                    : fmt::format("{} line {}", program_source, sg.line);
      below(sg.depth_end, where);
    }
  }
  if (cycles() < 1) {
    throw ConfigError(fmt::format(
        "simulation.duration = {} s is shorter than one cycle (dt * substeps = {} s)", duration,
        model.cycle_time()));
  }
  if (cycles() > 100'000'000) {
    throw ConfigError(fmt::format(
        "simulation.duration = {} s is {} cycles: allowed at most 1e8 cycles", duration, cycles()));
  }
}

namespace {

// The values as TOML's in-memory tables, the one form the reader reads.
void put(toml::table& t, const std::string& key, const Value& v, const std::string& where);
toml::array array_of(const Value& v, const std::string& where) {
  toml::array a;
  for (std::size_t i = 0; i < v.items.size(); ++i) {
    const Value& e = v.items[i];
    const std::string at = fmt::format("{}[{}]", where, i);
    switch (e.kind) {
      case Value::Kind::boolean: a.push_back(e.boolean); break;
      case Value::Kind::integer: a.push_back(static_cast<int64_t>(e.integer)); break;
      case Value::Kind::number: a.push_back(e.number); break;
      case Value::Kind::text: a.push_back(e.text); break;
      case Value::Kind::array: a.push_back(array_of(e, at)); break;
      case Value::Kind::table: {
        toml::table t;
        for (const auto& [k, f] : e.fields) put(t, k, f, at + "." + k);
        a.push_back(std::move(t));
        break;
      }
    }
  }
  return a;
}
void put(toml::table& t, const std::string& key, const Value& v, const std::string& where) {
  switch (v.kind) {
    case Value::Kind::boolean: t.insert_or_assign(key, v.boolean); break;
    case Value::Kind::integer: t.insert_or_assign(key, static_cast<int64_t>(v.integer)); break;
    case Value::Kind::number: t.insert_or_assign(key, v.number); break;
    case Value::Kind::text: t.insert_or_assign(key, v.text); break;
    case Value::Kind::array: t.insert_or_assign(key, array_of(v, where)); break;
    case Value::Kind::table: {
      toml::table* inner = nullptr;
      if (toml::node* n = t.get(key); n != nullptr && n->is_table()) {
        inner = n->as_table();
      } else {
        t.insert_or_assign(key, toml::table{});
        inner = t.get(key)->as_table();
      }
      for (const auto& [k, f] : v.fields) put(*inner, k, f, where + "." + k);
      break;
    }
  }
}
// The keys of `tables` into root, replacing root's.
void merge(toml::table& root, const Value& tables) {
  if (tables.kind != Value::Kind::table) throw ConfigError("a scenario's values must be a table of tables");
  for (const auto& [name, table] : tables.fields) {
    if (table.kind != Value::Kind::table) throw ConfigError(fmt::format("{} must be a table of keys", name));
    put(root, name, table, name);
  }
}

// settings (optional): values replacing the tables' keys after the overrides.
Scenario read_tables(toml::table root, const std::string& source, const std::vector<std::string>& overrides,
                     const Value* settings = nullptr);

}  // namespace

void Value::set(const std::string& table, const std::string& key, Value value) {
  for (auto& [name, t] : fields) {
    if (name != table) continue;
    for (auto& [k, v] : t.fields) {
      if (k == key) {
        v = std::move(value);
        return;
      }
    }
    t.fields.push_back({key, std::move(value)});
    return;
  }
  Value t;
  t.fields.push_back({key, std::move(value)});
  fields.push_back({table, std::move(t)});
}

Scenario read_scenario(const Value& tables, const std::string& source, const std::vector<std::string>& overrides,
                       const Value* settings) {
  toml::table root;
  try {
    merge(root, tables);
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", source, e.what()));
  }
  return read_tables(std::move(root), source, overrides, settings);
}

namespace {

toml::table parse_text(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& r = e.source().begin;
    throw ConfigError(fmt::format("{}:{}:{}: {}", source, r.line, r.column, e.description()));
  }
}

}  // namespace

Scenario parse_scenario(std::string_view text, const std::string& source,
                        const std::vector<std::string>& overrides) {
  return read_tables(parse_text(text, source), source, overrides);
}

namespace {

// The one reader: a scenario's tables (from TOML text, or values of any other source).
Scenario read_tables(toml::table root, const std::string& source, const std::vector<std::string>& overrides,
                     const Value* settings) {
  try {
    for (const auto& o : overrides) apply_override(root, o);
    if (settings != nullptr) merge(root, *settings);

    std::vector<std::string> tables;
    for (std::string_view t : key_tables()) tables.emplace_back(t);
    for (const auto& [k, v] : root) {
      bool ok = false;
      for (const auto& t : tables) ok = ok || t == k.str();
      if (!ok) throw ConfigError(fmt::format("unknown table [{}]: known tables are {}", k.str(), join(tables)));
      if (!v.is_table()) throw ConfigError(fmt::format("{} must be a table", k.str()));
    }
    auto table = [&](const char* name) { return root[name].as_table(); };

    Scenario sc;
    Model& m = sc.model;
    sc.source = source;

    TableReader tool(table("tool"), "tool");
    m.tool.radius = tool.number("radius");
    m.tool.teeth = tool.integer("teeth");
    m.tool.start_angle = tool.number("start_angle_deg") * kDeg;
    const auto pitch = tool.numbers("pitch_deg", static_cast<std::size_t>(m.tool.teeth));
    if (!pitch.empty()) {
      double sum = 0.0;
      for (double p : pitch) sum += p;
      if (std::abs(sum - 360.0) > 1e-6) {
        throw ConfigError(fmt::format("tool.pitch_deg adds up to {} deg: it must add up to 360 deg "
                                      "(element j is the angle from tooth j to tooth j+1)", sum));
      }
      for (int j = 1; j < m.tool.teeth; ++j) m.tool.pitch[j] = pitch[j - 1] * kDeg;
    }
    m.tool.helix = tool.number("helix_deg") * kDeg;
    const int slices_given = tool.integer("slices");
    const auto runout = tool.numbers("runout", static_cast<std::size_t>(m.tool.teeth));
    for (std::size_t j = 0; j < runout.size(); ++j) m.tool.runout[j] = runout[j];
    m.tool.runout_offset = tool.number("runout_offset");
    m.tool.runout_angle = tool.number("runout_angle_deg") * kDeg;
    m.tool.corner_radius = tool.number("corner_radius");
    tool.finish();

    TableReader cutting(table("cutting"), "cutting");
    m.cutting.kt = cutting.number("kt");
    m.cutting.kr = cutting.number("kr");
    m.cutting.kte = cutting.number("kte");
    m.cutting.kre = cutting.number("kre");
    sc.depth = cutting.number("depth");
    m.cutting.mt = cutting.number("mt");
    m.cutting.mr = cutting.number("mr");
    m.cutting.ka = cutting.number("ka");
    m.cutting.kt_end = cutting.number("kt_end");
    m.cutting.kr_end = cutting.number("kr_end");
    cutting.finish();

    TableReader spindle(table("spindle"), "spindle");
    sc.rpm = spindle.number("rpm");
    const std::string direction = spindle.choice("direction", "");  // "": not given (ccw, or the machine's)
    m.clockwise = direction == "cw";
    sc.direction_given = !direction.empty();
    spindle.finish();

    TableReader path(table("path"), "path");
    const auto start = path.numbers("start");
    sc.start = start.empty() ? Vec2{key("path.start").value, key("path.start").value2} : Vec2{start[0], start[1]};
    sc.feed = path.number("feed");
    const double path_feed_override = path.number("feed_override");
    const double path_spindle_override = path.number("spindle_override");
    // Taken modulo 360 deg: 360 and -360 are +x, -90 is 270.
    double direction_deg = std::fmod(path.number("direction_deg"), 360.0);
    if (direction_deg < 0.0) direction_deg += 360.0;
    sc.feed_direction = direction_deg == 180.0 ? kPi : direction_deg * kDeg;
    const std::string gcode = path.text("gcode");
    const std::string tool_table = path.text("tool_table");
    const std::string subroutine_path = path.text("subroutine_path");
    if (gcode.empty() && (!tool_table.empty() || !subroutine_path.empty())) {
      throw ConfigError(fmt::format("path.{} belongs to a G-code programme (path.gcode or run --gcode)",
                                    tool_table.empty() ? "subroutine_path" : "tool_table"));
    }
    const toml::array* segments = nullptr;
    if (const toml::table* pt = table("path"); pt != nullptr && pt->contains("segment")) {
      segments = pt->get("segment")->as_array();
      if (segments == nullptr || segments->empty()) {
        throw ConfigError("path.segment must be an array of tables: [[path.segment]] to = [x, y] ...");
      }
      if (!gcode.empty()) throw ConfigError("path.gcode and [[path.segment]] exclude each other: give one programme");
    }
    if ((segments != nullptr || !gcode.empty()) && table("path")->contains("direction_deg")) {
      throw ConfigError("path.direction_deg belongs to the straight path: a programme (path.gcode or [[path.segment]]) gives its own directions");
    }
    path.finish();

    TableReader wp(table("workpiece"), "workpiece");
    const auto x = wp.numbers("x");
    if (!x.empty()) {
      m.workpiece.x_begin = x[0];
      m.workpiece.x_end = x[1];
    }
    const auto y = wp.numbers("y");
    if (!y.empty()) {
      m.workpiece.y_begin = y[0];
      m.workpiece.y_end = y[1];
    }
    m.workpiece.initial_dexels = wp.integer("dexels");
    m.workpiece.capacity = static_cast<std::size_t>(wp.integer("capacity"));
    if (const toml::node* o = wp.node("outline")) {
      if (wp.node("x") != nullptr || wp.node("y") != nullptr) {
        throw ConfigError("workpiece.outline and workpiece.x / workpiece.y exclude each other: the "
                          "rectangle is the outline's shorthand");
      }
      Outline out;
      out.outer = wp.points(o, "workpiece.outline", 3);
      if (const toml::node* h = wp.node("holes")) {
        const toml::array* ha = h->as_array();
        if (ha == nullptr) throw ConfigError("workpiece.holes must be an array of polygons [[[x, y], ...], ...]");
        for (std::size_t i = 0; i < ha->size(); ++i) {
          out.holes.push_back(wp.points(ha->get(i), fmt::format("workpiece.holes[{}]", i), 3));
        }
      }
      check_outline(out, "workpiece.outline");
      // The bounding box stands for the extent everywhere the rectangle did.
      m.workpiece.set_outline(out);
    } else if (wp.node("holes") != nullptr) {
      throw ConfigError("workpiece.holes needs workpiece.outline (the polygon the holes lie in)");
    }
    const auto z = wp.numbers("z");
    if (!z.empty()) {
      if (!(z[1] > z[0])) {
        throw ConfigError(fmt::format("workpiece.z = [{:g}, {:g}] m: the top (z[1]) must lie above the bottom (z[0])", z[0], z[1]));
      }
      m.workpiece.layered = true;
      m.workpiece.z_bottom = z[0];
      m.workpiece.z_top = z[1];
    }
    const std::string material = wp.choice("model");
    const bool programme = segments != nullptr || !gcode.empty();
    const bool paper_geometry = m.workpiece.outline.empty() && !programme && sc.feed_direction == 0.0 &&
                                !m.workpiece.layered;
    if (material == "single" && m.workpiece.layered) {
      throw ConfigError("workpiece.model = \"single\" has one layer of the depth of cut; workpiece.z (a 2.5D "
                        "workpiece in layers) needs workpiece.model = \"general\" (or \"auto\")");
    }
    m.workpiece.general = material == "general" || (material == "auto" && !paper_geometry);
    sc.material_auto = material == "auto";
    if (material == "single" && !m.workpiece.outline.empty()) {
      throw ConfigError("workpiece.model = \"single\" takes the rectangle workpiece.x / workpiece.y only; "
                        "an outline needs workpiece.model = \"general\" (or \"auto\")");
    }
    m.workpiece.spacing = wp.number("spacing", m.tool.radius / kDefaultSpacingPerRadius);
    m.workpiece.intervals = wp.integer("intervals");
    wp.finish();

    TableReader st(table("structure"), "structure");
    StructureParams& sp = m.structure;
    sp.kind = st.pick("model", {StructureKind::rigid, StructureKind::sdof_x, StructureKind::modal});
    sp.omega0 = st.number("omega0");
    sp.damping = st.number("damping");
    sp.stiffness = st.number("stiffness");
    sp.damping_reference = st.pick("damping_reference", {DampingReference::absolute, DampingReference::relative});
    sp.integrator = st.pick("integrator", {Integrator::exact, Integrator::double_shot});
    // Not given: first-order with the exact integrator, the paper's zero-order with the double shot.
    sp.force_hold = st.pick("force_hold", {ForceHold::first_order, ForceHold::zero_order},
                            sp.integrator == Integrator::exact ? "first-order" : "zero-order");
    sp.mode_count = 0;
    if (const toml::table* stt = table("structure"); stt != nullptr && stt->contains("modes")) {
      const toml::array* modes = stt->get("modes")->as_array();
      if (modes == nullptr) throw ConfigError("structure.modes must be an array of tables {direction, frequency_hz, damping, stiffness}");
      if (modes->size() < 1 || modes->size() > static_cast<std::size_t>(kMaxModes)) {
        throw ConfigError(fmt::format("structure.modes has {} modes: allowed 1 to {}", modes->size(), kMaxModes));
      }
      for (std::size_t i = 0; i < modes->size(); ++i) {
        const toml::table* mt = modes->get(i)->as_table();
        const std::string name = fmt::format("structure.modes[{}]", i);
        if (mt == nullptr) throw ConfigError(fmt::format("{} must be a table {{direction, frequency_hz, damping, stiffness}}", name));
        TableReader mr(mt, name, "structure.modes");
        Mode& mode = sp.modes[i];
        mode.direction = mr.pick("direction", {0, 1});  // x, y
        mode.frequency_hz = mr.number("frequency_hz");
        mode.damping = mr.number("damping");
        mode.stiffness = mr.number("stiffness");
        mr.finish();
      }
      sp.mode_count = static_cast<int>(modes->size());
    }
    if (sp.kind == StructureKind::modal && sp.mode_count == 0) {
      throw ConfigError("structure.model = \"modal\" needs structure.modes = [{direction = \"x\", frequency_hz = ..., damping = ..., stiffness = ...}, ...]");
    }
    st.finish();

    TableReader sim(table("simulation"), "simulation");
    m.dt = sim.number("dt");
    sc.duration = sim.number("duration");
    m.substeps = sim.integer("substeps");
    m.scheme = sim.pick("scheme", {Scheme::arc, Scheme::instant, Scheme::paper});
    m.resolve_contact = sim.pick("contact", {true, false});  // resolved, step
    m.tolerance = sim.number("tolerance");
    m.max_angle_per_step = sim.number("max_angle_per_step_deg") * kDeg;
    m.max_substeps = sim.integer("max_substeps");
    sim.finish();

    TableReader mach(table("machine"), "machine");
    const auto origin = mach.numbers("origin");
    if (!origin.empty()) sc.machine.origin = {origin[0], origin[1]};
    sc.machine.top_z = mach.number("top_z");
    sc.machine.units_to_m = mach.pick("units", {1e-3, 1.0, 0.0254});  // mm, m, inch: metres per unit
    sc.machine.rapid_speed = mach.number("rapid_speed");
    const auto speed_range = mach.numbers("spindle_rpm");
    if (!speed_range.empty()) {
      if (!(speed_range[1] > speed_range[0])) {
        throw ConfigError(fmt::format("{}: machine.spindle_rpm = [{:g}, {:g}]: the maximum must exceed the minimum",
                                      source, speed_range[0], speed_range[1]));
      }
      sc.control.rpm_min = speed_range[0];
      sc.control.rpm_max = speed_range[1];
    }
    mach.finish();

    TableReader ctl(table("control"), "control");
    sc.control.avoidance = ctl.pick("avoidance", {true, false});  // on, off
    sc.control.margin = ctl.number("margin");
    sc.control.force_limit = ctl.number("force_limit", 0.0);
    sc.control.kp = ctl.number("kp");
    sc.control.ki = ctl.number("ki");
    sc.control.min_feed = ctl.number("min_feed");
    sc.control.spindle_rate = ctl.number("spindle_rate");
    sc.control.speeds = ctl.integer("speeds");
    ctl.finish();

    if (segments != nullptr) {
      read_segments(*segments, sc);
      sc.program_source = "[[path.segment]]";
    } else if (!gcode.empty()) {
      // Relative to the scenario file's directory.
      const auto slash = source.find_last_of('/');
      const auto relative = [&](const std::string& f) {
        return f[0] != '/' && slash != std::string::npos ? source.substr(0, slash + 1) + f : f;
      };
      const std::string file = relative(gcode);
      config::GcodeOptions options;
      options.tool_diameter = 2.0 * m.tool.radius;
      if (!tool_table.empty()) options.tool_table = relative(tool_table);
      std::stringstream dirs(subroutine_path);
      for (std::string d; std::getline(dirs, d, ':');) {
        if (!d.empty()) options.subroutine_path.push_back(relative(d));
      }
      config::GcodeProgram g = config::import_gcode(file, sc.machine, options);
      sc.program = std::move(g.path);
      sc.program_source = file;
      sc.program_warnings = std::move(g.warnings);
      sc.program_full_precision = g.full_precision;
      if (g.direction != 0) {
        if (!direction.empty() && (direction == "cw") != (g.direction < 0)) {
          throw ConfigError(fmt::format("spindle.direction = \"{}\" contradicts {}, which turns the spindle {} ({})",
                                        direction, file, g.direction < 0 ? "clockwise" : "counter-clockwise",
                                        g.direction < 0 ? "M3" : "M4"));
        }
        m.clockwise = g.direction < 0;
        sc.direction_given = true;
      }
    }
    apply_overrides(sc, path_feed_override, path_spindle_override);
    if (!sc.program.empty()) {
      const toml::table* simulation_table = table("simulation");
      const bool explicit_duration = simulation_table != nullptr && simulation_table->contains("duration");
      sc.duration = explicit_duration ? std::min(sc.duration, sc.program.duration()) : sc.program.duration();
    }

    sc.slices_given = slices_given;
    resolve_slices(sc);
    // The general workpiece's intervals per line from the programme: raised where it needs more,
    // refused before the run where no set-up can hold it.
    if (const CapacityNeed need = intervals_needed(sc); need.intervals > m.workpiece.intervals) {
      const std::string where = fmt::format("the dexel line {} = {:.6g} m after {} line {}", need.family == 0 ? "y" : "x",
                                            need.at, sc.program_source, need.line);
      if (need.intervals > kMaxIntervals) {
        throw ConfigError(fmt::format("the programme leaves up to {} pieces of material on {}: more than "
                                      "workpiece.intervals can hold ({}, with a margin of {}); coarser lines "
                                      "(workpiece.spacing) do not help, fewer separate passes across a line do",
                                      need.intervals - kCapacityMargin, where, kMaxIntervals, kCapacityMargin));
      }
      sc.program_warnings.push_back(fmt::format(
          "workpiece.intervals raised from {} to {}: the programme leaves up to {} pieces of material on {} "
          "(a margin of {} for the tooth-by-tooth cut)",
          m.workpiece.intervals, need.intervals, need.intervals - kCapacityMargin, where, kCapacityMargin));
      m.workpiece.intervals = need.intervals;
    }
    sc.validate();
    return sc;
  } catch (const ConfigError& e) {
    throw ConfigError(fmt::format("{}: {}", source, e.what()));
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot open scenario file", path));
  std::stringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  return parse_scenario(read_text(path), path, overrides);
}

Scenario load_scenario(const std::string& path, const Value& settings, const std::vector<std::string>& overrides) {
  return read_tables(parse_text(read_text(path), path), path, overrides, &settings);
}

Scenario table1_scenario() {
  Scenario sc;  // the defaults are Table 1 with the geometry of docs/paper-notes.md
  sc.source = "<built-in Table 1>";
  return sc;
}

}  // namespace dexelmill
