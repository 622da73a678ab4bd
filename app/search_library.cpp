#include "app/search_library.h"

#include "app/json_views.h"
#include "base/angles.h"
#include "motion/group_path.h"

namespace motionkb {

bool FactInDegrees(Fact fact) { return fact == Fact::kTurnRate || FactIsAngle(fact); }

std::optional<SearchLevel> SearchLevelFromName(std::string_view name) {
  if (name == "clips") return SearchLevel::kClips;
  if (name == "segments") return SearchLevel::kSegments;
  if (name == "all") return SearchLevel::kAll;
  return std::nullopt;
}

Result<SearchQuery> BuildSearchQuery(const SearchSettings& settings) {
  SearchQuery query;
  for (const std::string& type : settings.types) {
    auto normalized = NormalizeGroupPath(type);
    if (!normalized.ok()) {
      return Status::InvalidArgument("type '" + type + "': " + normalized.status().message());
    }
    query.types.push_back(std::move(normalized).value());
  }
  query.with_tags = settings.with_tags;
  query.without_tags = settings.without_tags;
  query.gaits = settings.gaits;
  for (int f = 0; f < kFactCount; ++f) {
    const auto fact = static_cast<Fact>(f);
    const FactSettings& s = settings.facts[static_cast<size_t>(f)];
    const double scale = FactInDegrees(fact) ? kDeg : 1.0;
    if (s.target) query.targets.push_back({fact, *s.target * scale, s.weight});
    if (s.min || s.max) {
      FactRange range;
      if (s.min) range.lo = *s.min * scale;
      if (s.max) range.hi = *s.max * scale;
      query.ranges[static_cast<size_t>(f)] = range;
    }
  }
  query.text = settings.text;
  query.level = settings.level;
  query.limit = settings.limit;
  MOTIONKB_RETURN_IF_ERROR(ValidateQuery(query));
  return query;
}

Result<SearchAnswer> SearchLibrary(Library* library, const ClipIndex& index,
                                   const SearchQuery& query) {
  MOTIONKB_RETURN_IF_ERROR(ValidateQuery(query));
  if (library == nullptr && !query.text.empty()) {
    return Status::InvalidArgument("a search with text needs the library's full-text index");
  }
  auto result = library != nullptr ? Search(*library, index, query) : Search(index, query);
  if (!result.ok()) return result.status();
  SearchAnswer answer;
  answer.no_type_known = !query.types.empty() && result->unknown_types.size() == query.types.size();
  answer.result = std::move(result).value();
  answer.entries = index.entry_count();
  return answer;
}

nlohmann::json SearchAnswerJson(const SearchAnswer& answer) {
  nlohmann::json out = SearchResultJson(answer.result);
  out["entries"] = answer.entries;
  return out;
}

}  // namespace motionkb
