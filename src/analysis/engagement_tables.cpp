#include "dexelmill/analysis/engagement_tables.hpp"

#include <cmath>
#include <exception>
#include <numbers>

#include <fmt/format.h>

namespace dexelmill::analysis {

namespace {
constexpr double kAngleStep = 0.01;                           // rad: entry and exit
constexpr double kFeedStep = std::numbers::pi / 180.0;        // rad: the feed direction
}  // namespace

Engagement EngagementTables::rounded(const Engagement& e) noexcept {
  Engagement r;
  r.entry = std::round(e.entry / kAngleStep) * kAngleStep;
  r.exit = std::round(e.exit / kAngleStep) * kAngleStep;
  double feed = std::remainder(e.feed_angle, 2.0 * std::numbers::pi);
  feed = std::round(feed / kFeedStep) * kFeedStep;
  r.feed_angle = feed;
  return r;
}

std::uint64_t EngagementTables::pack(const Engagement& e) noexcept {
  const Key k = key_of(rounded(e));
  const auto field = [](long v) { return static_cast<std::uint64_t>(static_cast<std::uint16_t>(static_cast<std::int16_t>(v))); };
  return field(std::get<0>(k)) | field(std::get<1>(k)) << 16 | field(std::get<2>(k)) << 32 | std::uint64_t{1} << 48;
}

Engagement EngagementTables::unpack(std::uint64_t w) noexcept {
  const auto field = [w](int shift) { return static_cast<double>(static_cast<std::int16_t>(static_cast<std::uint16_t>(w >> shift))); };
  Engagement e;
  e.entry = field(0) * kAngleStep;
  e.exit = field(16) * kAngleStep;
  e.feed_angle = field(32) * kFeedStep;
  return e;
}

EngagementTables::Key EngagementTables::key_of(const Engagement& r) noexcept {
  return {std::lround(r.entry / kAngleStep), std::lround(r.exit / kAngleStep), std::lround(r.feed_angle / kFeedStep)};
}

const StabilityTable* EngagementTables::get(const Engagement& e, std::string* note, const std::atomic<bool>* cancel) {
  const Engagement r = rounded(e);
  const Key key = key_of(r);
  if (const auto it = tables_.find(key); it != tables_.end()) return it->second.get();
  std::string said;
  std::unique_ptr<StabilityTable> table;
  try {
    table = std::make_unique<StabilityTable>(stability_table(problem_, control_, &said, jobs_, cancel, &r));
    if (table->empty()) table.reset();
  } catch (const LobesCancelled&) {
    throw;
  } catch (const std::exception& ex) {
    said = fmt::format("stability table for the engagement {:.1f} to {:.1f} deg (feed at {:.0f} deg) failed: {}",
                       r.entry * 180.0 / std::numbers::pi, r.exit * 180.0 / std::numbers::pi,
                       r.feed_angle * 180.0 / std::numbers::pi, ex.what());
    table.reset();
  }
  notes_.push_back(said);
  if (note != nullptr) *note = said;
  const StabilityTable* out = table.get();
  tables_.emplace(key, std::move(table));
  return out;
}

}  // namespace dexelmill::analysis
