// The scenario keys, written once: name, kind, unit, default, allowed range and meaning of every key
// of a scenario file. The TOML reader and Model::validate take their defaults and ranges from here,
// and docs/keys.md's key table (`dexelmill keys --format markdown`), the FMU's modelDescription.xml and the
// Python docstrings are generated from it.
#pragma once

// dexelmill is C++20 (std::numbers, std::span, designated initializers): say so at once to a build
// that uses an older standard (an FMU importer's default).
#if __cplusplus < 202002L
#error "dexelmill needs C++20: compile with -std=c++20 (g++ 12 or later, clang 14 or later)"
#endif

#include <span>
#include <string>
#include <string_view>

namespace dexelmill {

enum class KeyKind {
  number,    // a real number in [lo, hi] (open ends where marked)
  integer,   // a whole number in [lo, hi]
  choice,    // one of the words in `choices`
  text,      // a non-empty string (a file name)
  pair,      // two numbers, each in [lo, hi]
  per_tooth, // tool.teeth numbers, each in [lo, hi]
  polygon,   // [[x, y], ...] in m, or a list of polygons
  tables,    // an array of tables ([[path.segment]], structure.modes)
};

struct Key {
  std::string_view table;    // "tool", or "path.segment" for the keys of an array of tables
  std::string_view name;     // "radius"
  bool optional = false;     // no default: absent means "not given"
  KeyKind kind = KeyKind::number;
  std::string_view unit;     // SI unit ("" for ratios and counts)
  double value = 0.0;        // default (number, integer; pair: first element)
  double value2 = 0.0;       // pair: default of the second element
  // The default as a person reads it when it is not the number above ("tool.radius / 50",
  // "path.feed"), the choice's default word, or "" (no default: the key is optional).
  std::string_view shown_default;
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;
  std::string_view choices;  // choice: the allowed words, separated by '|'
  std::string_view meaning;
  // A scalar parameter of the FMU (pairs give two: name[0], name[1]); other kinds are read from
  // the FMU's scenario file only.
  bool fmu = false;
  // Keys in degrees are held in radians by the model.
  bool degrees = false;

  std::string dotted() const { return std::string(table) + "." + std::string(name); }
  bool in_range(double v) const noexcept;
  // A choice: whether `word` is one of the allowed words.
  bool allows(std::string_view word) const noexcept;
  // choice: the position of `word` in `choices` (0 for the first), -1 when it is not one; and how
  // many words there are.
  int choice_index(std::string_view word) const noexcept;
  int choice_count() const noexcept;
  // "[1e-06, 1] m", "[0, 80) deg", "ccw | cw".
  std::string range_text() const;
  // The default as docs/keys.md shows it: "0.01", "[0, 0.2]", "\"arc\"", "tool.radius / 50".
  std::string default_text() const;
};

// Every key, in the order of docs/keys.md's table.
std::span<const Key> keys() noexcept;
// The key "table.name" (e.g. "tool.radius", "structure.modes.damping"); a name not in the table is a
// programming error (std::logic_error).
const Key& key(std::string_view dotted);
const Key* find_key(std::string_view dotted) noexcept;
// The tables of a scenario file, in order.
std::span<const std::string_view> key_tables() noexcept;

// Throws ConfigError "<shown> = <v> is out of range: allowed <range> <unit><extra>" unless v is
// finite and within the key's range; shown defaults to the key's dotted name (give e.g.
// "structure.modes[2].damping" or "workpiece.x[1]").
void check_key(const Key& k, double v, std::string_view shown = {}, std::string_view extra = {});

// docs/keys.md's table of keys (Markdown).
std::string keys_markdown();

}  // namespace dexelmill
