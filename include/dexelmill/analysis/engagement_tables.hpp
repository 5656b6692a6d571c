// The stability tables of the engagements a run meets: the chatter control asks for the lobes of
// the engagement it measured in the cut (Controller::Out::table_request); this computes each one
// once (sdm over the machine's speeds: seconds, outside the real-time loop) and keeps it at a
// stable address for Process::adopt_table. The engagement is rounded first (entry and exit to
// 0.01 rad, the feed direction to 1 deg: far inside the controller's tolerance,
// dexelmill/engagement.hpp), so that the same cut met again finds its table.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "dexelmill/analysis/stability.hpp"
#include "dexelmill/process.hpp"

namespace dexelmill::analysis {

class EngagementTables {
 public:
  EngagementTables(StabilityProblem problem, ControlParams control, unsigned jobs)
      : problem_(std::move(problem)), control_(control), jobs_(jobs) {}

  // The table of engagement e (rounded), computed now when not held yet; null when it cannot be
  // computed (the reason in the notes; not tried again). *note, when given, says what was done.
  // cancel: as LobeOptions::cancel (LobesCancelled is thrown, nothing is kept).
  const StabilityTable* get(const Engagement& e, std::string* note = nullptr, const std::atomic<bool>* cancel = nullptr);
  // Between two cycles of a loop that may wait (run --control, Python): the table the controller
  // asked for in `out` (if it did) computed now and handed to the process.
  void serve(const ProcessOutput& out, Process& process) {
    if (!out.control.table_request.valid) return;
    if (const StabilityTable* t = get(out.control.table_request.e)) process.adopt_table(t);
  }
  static Engagement rounded(const Engagement& e) noexcept;
  // The rounded engagement as one word (never 0) and back: a request passed from a real-time loop
  // to the thread that computes the tables through one atomic (c_api.cpp). No allocation.
  static std::uint64_t pack(const Engagement& e) noexcept;
  static Engagement unpack(std::uint64_t word) noexcept;
  std::size_t computed() const noexcept { return tables_.size(); }
  // What each computation said, in order.
  const std::vector<std::string>& notes() const noexcept { return notes_; }

 private:
  using Key = std::tuple<long, long, long>;
  static Key key_of(const Engagement& e) noexcept;
  static Engagement engagement_of(const Key& key) noexcept;
  StabilityProblem problem_;
  ControlParams control_;
  unsigned jobs_ = 1;
  std::map<Key, std::unique_ptr<StabilityTable>> tables_;  // null: could not be computed
  std::vector<std::string> notes_;
};

}  // namespace dexelmill::analysis
