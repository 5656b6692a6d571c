// A validation of the `dexelmill validate paths | tool` kind: cases, each with its reference, error
// and bound, written as JSON and as a markdown table.
#pragma once

#include <string>
#include <vector>

namespace dexelmill::analysis {

struct ValidationCase {
  std::string group;      // e.g. directions, helix
  std::string id;         // e.g. "slot_030deg"
  std::string what;       // one line: set-up and reference
  double error_percent = 0.0;
  double bound_percent = 0.0;
  bool pass = false;
  std::string detail;     // the figures behind the error
};

// A case that passes when error < bound.
ValidationCase make_case(std::string group, std::string id, std::string what, double error_percent,
                         double bound_percent, std::string detail);

struct ValidationReport {
  std::vector<ValidationCase> cases;
  bool pass() const noexcept;  // every case passes (and there is one)
};

// Writes DIR/<json_name> (the cases and "pass") and DIR/report.md: the title, the introduction, the
// table of cases and the images (file names in DIR) below it.
void write_validation_report(const ValidationReport& report, const std::string& dir, const std::string& json_name,
                             const std::string& title, const std::string& introduction,
                             const std::vector<std::string>& images);

}  // namespace dexelmill::analysis
