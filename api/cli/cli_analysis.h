#pragma once
// The analysis and search subcommands of the `motionkb` command line: `analyze`, `feet`,
// `query search`, and the gait section of `show`.
// docs/analysis.md and docs/search.md describe what they print.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "db/library.h"
#include "query/search.h"

namespace CLI {
class App;
}

namespace motionkb {

struct AnalysisCommands;  // the parsed arguments; keep it alive until `run` has run

// Adds `analyze`, `feet` and `query search` to `app`.
// `library` and `json` are the global --library and --json values; a chosen subcommand sets
// `run`.
std::shared_ptr<AnalysisCommands> AddAnalysisCommands(CLI::App& app, const std::string& library,
                                                      bool& json, std::function<int()>& run);

// `show`'s gait and orientation lines for a clip (text); its JSON is app/clip_views.h
// ClipDetailJson's analysis and feet.
void PrintClipAnalysis(Library& library, const ClipInfo& info, const Skeleton& skeleton);

// The flags of `query search`, as typed. Numeric flags take a number (a ranking target) or a
// range LO..HI with either end optional (a filter), and may be given twice (one of each);
// the *_deg flags are in degrees (per second for the turn rate).
struct SearchFlags {
  std::vector<std::string> types;         // --type, repeatable, commas allowed
  std::vector<std::string> tags;          // --tag k=v or k
  std::vector<std::string> without_tags;  // --without-tag k=v or k
  std::vector<std::string> gaits;         // --gait, repeatable, commas allowed
  std::vector<std::string> speed, stride, cadence, turn_rate_deg,
      heading_deg,  // --travel-heading-deg (or --heading-deg)
      travel_dir_deg, duration;
  std::vector<std::string> weights;  // --weight FACT=W
  std::string text;
  std::string level = "clips";
  int limit = 10;
};

// The query the flags ask for; kInvalidArgument naming the flag and the value otherwise.
Result<SearchQuery> QueryFromFlags(const SearchFlags& flags);

}  // namespace motionkb
