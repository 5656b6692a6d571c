#include "dexelmill/validation/validation_cases.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dexelmill/analysis/output.hpp"

namespace dexelmill::analysis {

ValidationCase make_case(std::string group, std::string id, std::string what, double error, double bound,
                         std::string detail) {
  return {std::move(group), std::move(id), std::move(what), error, bound, error < bound, std::move(detail)};
}

bool ValidationReport::pass() const noexcept {
  for (const auto& c : cases) {
    if (!c.pass) return false;
  }
  return !cases.empty();
}

namespace {
// A table cell: a '|' in the text (|F|) would end the cell.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}
}  // namespace

void write_validation_report(const ValidationReport& rep, const std::string& dir, const std::string& json_name,
                             const std::string& title, const std::string& introduction,
                             const std::vector<std::string>& images) {
  make_directories(dir);
  nlohmann::json j;
  for (const auto& c : rep.cases) {
    j["cases"].push_back({{"group", c.group},
                          {"id", c.id},
                          {"what", c.what},
                          {"error_percent", c.error_percent},
                          {"bound_percent", c.bound_percent},
                          {"pass", c.pass},
                          {"detail", c.detail}});
  }
  j["pass"] = rep.pass();
  write_file(dir + "/" + json_name, j.dump(1));
  std::ostringstream md;
  md << "# " << title << "\n\n" << introduction << " Error and bound in percent; every case must be below its bound.\n\n"
     << "| group | case | reference | error % | bound % | result | detail |\n|---|---|---|---:|---:|---|---|\n";
  for (const auto& c : rep.cases) {
    md << fmt::format("| {} | {} | {} | {:.3f} | {:.3g} | {} | {} |\n", c.group, c.id, cell(c.what), c.error_percent,
                      c.bound_percent, c.pass ? "pass" : "FAIL", cell(c.detail));
  }
  md << "\n" << (rep.pass() ? "All cases pass." : "SOME CASES FAIL.") << "\n";
  for (const auto& image : images) md << "\n![" << image << "](" << image << ")\n";
  write_file(dir + "/report.md", md.str());
}

}  // namespace dexelmill::analysis
