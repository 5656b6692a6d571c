// dexelmill keys: the scenario keys from the one key table (keys.hpp), as docs/keys.md's Markdown
// table, as JSON (for tools: the FMU description, the Python docstrings) or as plain text.
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "dexelmill/analysis/output.hpp"
#include "dexelmill/keys.hpp"
#include "dexelmill/output_fields.hpp"

namespace dexelmill::cli {

namespace {

const char* kind_name(KeyKind k) {
  switch (k) {
    case KeyKind::number: return "number";
    case KeyKind::integer: return "integer";
    case KeyKind::choice: return "choice";
    case KeyKind::text: return "text";
    case KeyKind::pair: return "pair";
    case KeyKind::per_tooth: return "per_tooth";
    case KeyKind::polygon: return "polygon";
    case KeyKind::tables: return "tables";
  }
  return "?";
}

}  // namespace

void add_keys(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("keys", "List every scenario key: name, default, allowed range, unit, meaning");
  auto format = std::make_shared<std::string>("text");
  cmd->add_option("--format", *format, "text, markdown (docs/keys.md's table) or json")
      ->check(CLI::IsMember({"text", "markdown", "json"}));
  cmd->callback([format, &exit_code] {
    if (*format == "markdown") {
      fmt::print("{}", keys_markdown());
    } else if (*format == "json") {
      nlohmann::json out = nlohmann::json::array();
      for (const Key& k : keys()) {
        nlohmann::json j;
        j["key"] = k.dotted();
        j["table"] = std::string(k.table);
        j["name"] = std::string(k.name);
        j["kind"] = kind_name(k.kind);
        j["unit"] = std::string(k.unit);
        j["default"] = k.default_text();
        j["allowed"] = k.range_text();
        if (k.kind != KeyKind::choice && k.kind != KeyKind::text && k.kind != KeyKind::tables) {
          j["lo"] = k.lo;
          j["hi"] = k.hi;
          j["lo_open"] = k.lo_open;
          j["hi_open"] = k.hi_open;
        }
        j["meaning"] = std::string(k.meaning);
        j["fmu_parameter"] = k.fmu;
        out.push_back(j);
      }
      fmt::print("{}\n", out.dump(1));
    } else {
      for (const Key& k : keys()) {
        fmt::print("{:<40} {:<18} {:<26} {}\n", k.dotted(), k.default_text().empty() ? "-" : k.default_text(),
                   k.range_text(), k.meaning);
      }
    }
    exit_code = 0;
  });
}

void add_outputs(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("outputs", "List every output field of a cycle: name, unit, type, the interfaces "
                                            "that carry it, meaning (dexelmill/output_fields.hpp)");
  auto format = std::make_shared<std::string>("text");
  cmd->add_option("--format", *format, "text, markdown (docs/outputs.md's table) or hal (dexelmill.comp's pins)")
      ->check(CLI::IsMember({"text", "markdown", "hal"}));
  cmd->callback([format, &exit_code] {
    if (*format == "markdown") {
      fmt::print("{}", analysis::outputs_markdown());
    } else if (*format == "hal") {
      fmt::print("{}", analysis::hal_pin_declarations());
    } else {
      const auto line = [](const char* name, const char* unit, const char* meaning) {
        fmt::print("{:<20} {:<8} {}\n", name, unit[0] != 0 ? unit : "-", meaning);
      };
      for (const OutputField& f : kOutputFields) line(f.name, f.unit, f.meaning);
      for (const ProcessField& f : kProcessFields) line(f.name, f.unit, f.meaning);
    }
    exit_code = 0;
  });
}

}  // namespace dexelmill::cli
