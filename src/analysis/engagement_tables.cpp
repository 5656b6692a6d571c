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

// The rounding's grid: an engagement is its key, three whole numbers of steps.
EngagementTables::Key EngagementTables::key_of(const Engagement& e) noexcept {
  return {std::lround(e.entry / kAngleStep), std::lround(e.exit / kAngleStep),
          std::lround(std::remainder(e.feed_angle, 2.0 * std::numbers::pi) / kFeedStep)};
}

Engagement EngagementTables::engagement_of(const Key& k) noexcept {
  return {static_cast<double>(std::get<0>(k)) * kAngleStep, static_cast<double>(std::get<1>(k)) * kAngleStep,
          static_cast<double>(std::get<2>(k)) * kFeedStep};
}

Engagement EngagementTables::rounded(const Engagement& e) noexcept { return engagement_of(key_of(e)); }

std::uint64_t EngagementTables::pack(const Engagement& e) noexcept {
  const Key k = key_of(e);
  const auto field = [](long v) { return static_cast<std::uint64_t>(static_cast<std::uint16_t>(static_cast<std::int16_t>(v))); };
  return field(std::get<0>(k)) | field(std::get<1>(k)) << 16 | field(std::get<2>(k)) << 32 | std::uint64_t{1} << 48;
}

Engagement EngagementTables::unpack(std::uint64_t w) noexcept {
  const auto field = [w](int shift) { return static_cast<long>(static_cast<std::int16_t>(static_cast<std::uint16_t>(w >> shift))); };
  return engagement_of({field(0), field(16), field(32)});
}

const StabilityTable* EngagementTables::get(const Engagement& e, std::string* note, const std::atomic<bool>* cancel) {
  const Key key = key_of(e);
  const Engagement r = engagement_of(key);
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
