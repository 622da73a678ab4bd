#include "api/cli/cli_analysis.h"

#include <CLI/CLI.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "api/cli/cli_support.h"
#include "app/clip_views.h"
#include "app/json_views.h"
#include "app/manage_skeletons.h"
#include "app/search_library.h"
#include "base/angles.h"
#include "base/format.h"
#include "db/clip_index.h"

namespace motionkb {

struct AnalysisCommands {
  SearchFlags search;
  std::vector<std::string> analyze_clips;
  std::string feet_target;
  FeetOverride feet;
  bool feet_clear = false;
};

namespace {

using nlohmann::json;

json Number(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

// "1.30" or "-" for a missing fact; `scale` converts units (1/kDeg for degrees).
std::string Figure(double value, const char* format, double scale = 1.0) {
  if (!std::isfinite(value)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, format, value * scale);
  return text;
}

std::optional<double> ParseNumber(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::vector<std::string> SplitCommas(const std::vector<std::string>& values) {
  std::vector<std::string> out;
  for (const std::string& value : values) {
    size_t start = 0;
    while (start <= value.size()) {
      const size_t comma = std::min(value.find(',', start), value.size());
      std::string part = value.substr(start, comma - start);
      if (!part.empty()) out.push_back(std::move(part));
      start = comma + 1;
    }
  }
  return out;
}

// One numeric flag's values into a target and/or a range of `fact`, in the flag's units (the
// answer's: app/search_library.h turns degrees into the index's radians).
Status ParseFactFlag(const std::string& flag, const std::vector<std::string>& values, Fact fact,
                     FactSettings& setting) {
  bool have_target = false, have_range = false;
  for (const std::string& value : values) {
    const std::string label = flag + " '" + value + "'";
    const size_t dots = value.find("..");
    if (dots == std::string::npos) {
      auto number = ParseNumber(value);
      if (!number) return Status::InvalidArgument(label + ": not a number (or a range LO..HI)");
      if (have_target) return Status::InvalidArgument(flag + " has two targets; give one");
      have_target = true;
      setting.target = *number;
      continue;
    }
    const std::string lo_text = value.substr(0, dots), hi_text = value.substr(dots + 2);
    if (lo_text.empty() && hi_text.empty()) {
      return Status::InvalidArgument(label + ": give a number on at least one side of '..'");
    }
    std::optional<double> lo, hi;
    if (!lo_text.empty()) {
      lo = ParseNumber(lo_text);
      if (!lo) return Status::InvalidArgument(label + ": '" + lo_text + "' is not a number");
    }
    if (!hi_text.empty()) {
      hi = ParseNumber(hi_text);
      if (!hi) return Status::InvalidArgument(label + ": '" + hi_text + "' is not a number");
    }
    if (FactIsAngle(fact) && (lo_text.empty() || hi_text.empty())) {
      return Status::InvalidArgument(label +
                                     ": an angle range needs both ends (FROM..TO, "
                                     "counter-clockwise)");
    }
    if (!FactIsAngle(fact) && lo && hi && *lo > *hi) {
      return Status::InvalidArgument(label +
                                     ": the range is empty (its low end is above its "
                                     "high end)");
    }
    if (have_range) return Status::InvalidArgument(flag + " has two ranges; give one");
    have_range = true;
    setting.min = lo;
    setting.max = hi;
  }
  return Status::Ok();
}

struct FactFlag {
  const char* flag;          // as errors name it
  const char* weight;        // the name --weight uses
  const char* weight_alias;  // an older name --weight also takes, or nullptr
  Fact fact;
  std::vector<std::string> SearchFlags::*values;
};

// The travel heading is --travel-heading-deg (weight name travel-heading), as the search
// answer's travel_heading_deg names it; --heading-deg (weight name heading) is its older
// spelling, still taken.
const FactFlag kFactFlags[] = {
    {"--speed", "speed", nullptr, Fact::kSpeed, &SearchFlags::speed},
    {"--stride", "stride", nullptr, Fact::kStride, &SearchFlags::stride},
    {"--cadence", "cadence", nullptr, Fact::kCadence, &SearchFlags::cadence},
    {"--turn-rate-deg", "turn-rate", nullptr, Fact::kTurnRate, &SearchFlags::turn_rate_deg},
    {"--travel-heading-deg", "travel-heading", "heading", Fact::kTravelHeading,
     &SearchFlags::heading_deg},
    {"--travel-dir-deg", "travel-dir", nullptr, Fact::kTravelDirection,
     &SearchFlags::travel_dir_deg},
    {"--duration", "duration", nullptr, Fact::kDuration, &SearchFlags::duration},
};

Result<TagFilter> ParseTagFilter(const std::string& flag, const std::string& text) {
  const size_t eq = text.find('=');
  TagFilter tag;
  tag.key = text.substr(0, eq);
  if (eq != std::string::npos) tag.value = text.substr(eq + 1);
  if (tag.key.empty()) {
    return Status::InvalidArgument(flag + " '" + text + "' has no key (use key=value or key)");
  }
  return tag;
}

const char* KindName(EntryKind kind) { return kind == EntryKind::kClip ? "clip" : "segment"; }

// ------------------------------------------------------------------ query search

int CmdSearch(const std::string& library_path, bool as_json, const SearchFlags& flags) {
  auto query = QueryFromFlags(flags);
  if (!query.ok()) return Fail(query.status());
  auto library = OpenExisting(library_path, true);
  if (!library.ok()) return Fail(library.status());
  const auto start = std::chrono::steady_clock::now();
  auto index = ClipIndex::Load(**library);
  if (!index.ok()) return Fail(index.status());
  const auto loaded = std::chrono::steady_clock::now();
  auto answer = SearchLibrary(library->get(), *index, *query);
  if (!answer.ok()) return Fail(answer.status());
  const auto searched = std::chrono::steady_clock::now();
  const SearchResult* result = &answer->result;
  // A type no group has is a mistake (a typo, a group named otherwise): say which groups come
  // nearest, and fail when no type of the query exists, since nothing can then match.
  for (const UnknownType& unknown : result->unknown_types) {
    std::fprintf(stderr, "motionkb: %s\n", UnknownTypeMessage(unknown).c_str());
  }
  const int exit_code = answer->no_type_known ? 1 : 0;
  if (as_json) {
    json out = SearchAnswerJson(*answer);
    out["index_seconds"] = std::chrono::duration<double>(loaded - start).count();
    out["search_seconds"] = std::chrono::duration<double>(searched - loaded).count();
    PrintJson(out);
    return exit_code;
  }
  std::printf("%3s %7s %-7s %-36s %-9s %-10s %5s %6s %7s %7s %6s %6s %6s\n", "#", "SCORE", "KIND",
              "CLIP", "FRAMES", "GAIT", "SPEED", "STRIDE", "CADENCE", "TURN/S", "HEAD", "DIR",
              "DUR");
  for (size_t i = 0; i < result->hits.size(); ++i) {
    const SearchHit& h = result->hits[i];
    const auto& f = h.facts;
    const std::string frames = std::to_string(h.first_frame) + "-" + std::to_string(h.last_frame);
    std::printf("%3zu %7.3f %-7s %-36s %-9s %-10s %5s %6s %7s %7s %6s %6s %6s\n", i + 1, h.score,
                KindName(h.kind), h.clip_name.c_str(), frames.c_str(), GaitClassName(h.gait),
                Figure(f[0], "%.2f").c_str(), Figure(f[1], "%.2f").c_str(),
                Figure(f[2], "%.1f").c_str(), Figure(f[3], "%.1f", 1 / kDeg).c_str(),
                Figure(f[4], "%.0f", 1 / kDeg).c_str(), Figure(f[5], "%.0f", 1 / kDeg).c_str(),
                Figure(f[6], "%.2f").c_str());
  }
  std::printf(
      "%zu of %zu entries matched; speed m/s, stride m, cadence steps/min, turn deg/s, "
      "heading and direction deg, duration s\n",
      result->matched, index->entry_count());
  return exit_code;
}

// ------------------------------------------------------------------ analyze

int CmdAnalyze(const std::string& library_path, bool as_json,
               const std::vector<std::string>& names) {
  auto library = OpenExisting(library_path, false);
  if (!library.ok()) return Fail(library.status());
  std::vector<ClipInfo> clips;
  if (names.empty()) {
    auto all = (*library)->ListClips("");
    if (!all.ok()) return Fail(all.status());
    clips = std::move(all).value();
  } else {
    for (const std::string& name : names) {
      auto info = (*library)->FindClip(name);
      if (!info.ok()) return Fail(info.status().message() + "; nothing was analysed");
      clips.push_back(std::move(info).value());
    }
  }
  auto transaction = (*library)->BeginTransaction();
  if (!transaction.ok()) return Fail(transaction.status());
  const auto start = std::chrono::steady_clock::now();
  json rows = json::array();
  int64_t frames = 0;
  if (!as_json) {
    std::printf("%-36s %-10s %6s %6s %6s %s\n", "CLIP", "GAIT", "SPEED", "STEPS", "CYCLES", "NOTE");
  }
  for (const ClipInfo& info : clips) {
    auto analysis = (*library)->ReanalyzeClip(info.id);
    if (!analysis.ok()) return Fail(analysis.status().message() + "; nothing was analysed");
    frames += info.frame_count;
    if (as_json) {
      rows.push_back({{"clip", info.name},
                      {"gait_class", GaitClassName(analysis->gait)},
                      {"speed", Number(analysis->facts.speed)},
                      {"steps", analysis->step_count},
                      {"cycles", analysis->cycles.size()},
                      {"note", analysis->note}});
    } else {
      std::printf("%-36s %-10s %6s %6d %6zu %s\n", info.name.c_str(), GaitClassName(analysis->gait),
                  Figure(analysis->facts.speed, "%.2f").c_str(), analysis->step_count,
                  analysis->cycles.size(), analysis->note.c_str());
    }
  }
  Status committed = transaction->Commit();
  if (!committed.ok()) return Fail(committed);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (as_json) {
    PrintJson(json{{"clips", rows}, {"frames", frames}, {"seconds", seconds}});
  } else {
    std::printf("analysed %zu clips (%lld frames) in %.3f s, stored\n", clips.size(),
                static_cast<long long>(frames), seconds);
  }
  return 0;
}

// ------------------------------------------------------------------ feet

std::string JointName(const Skeleton& skeleton, int joint) {
  return joint >= 0 ? skeleton.joints[joint].name : "";
}

std::string FeetText(const Skeleton& skeleton, const SkeletonFeet& feet) {
  if (!feet.found()) return "none: " + feet.note;
  auto leg = [&](const LegJoints& l) {
    return JointName(skeleton, l.foot) +
           (l.toe >= 0 ? "/" + JointName(skeleton, l.toe) : std::string("/(no toe)"));
  };
  return "left " + leg(feet.left) + ", right " + leg(feet.right) + " (from " +
         FeetSourceName(feet.source) + "; pelvis " + JointName(skeleton, feet.pelvis) + ", hips " +
         JointName(skeleton, feet.left.hip) + "/" + JointName(skeleton, feet.right.hip) + ")";
}

int CmdFeet(const std::string& library_path, bool as_json, const std::string& target,
            const FeetOverride& names, bool clear) {
  const bool setting = !names.left_foot.empty() || !names.right_foot.empty() ||
                       !names.left_toe.empty() || !names.right_toe.empty();
  if (setting && clear) return Fail("give joint names or --clear, not both");
  if (setting && (names.left_foot.empty() || names.right_foot.empty())) {
    return Fail("an override needs both --left-foot and --right-foot (toes are optional)");
  }
  auto library = OpenExisting(library_path, !setting && !clear);
  if (!library.ok()) return Fail(library.status());
  auto id = FindSkeleton(**library, target);
  if (!id.ok()) return Fail(id.status());
  auto skeleton = (*library)->GetSkeleton(*id);
  if (!skeleton.ok()) return Fail(skeleton.status());
  int reanalysed = 0;
  if (setting || clear) {
    auto transaction = (*library)->BeginTransaction();
    if (!transaction.ok()) return Fail(transaction.status());
    Status set =
        (*library)->SetFeetOverride(*id, clear ? std::nullopt : std::optional<FeetOverride>(names));
    if (!set.ok()) return Fail(set);
    auto clips = (*library)->ListClips("");
    if (!clips.ok()) return Fail(clips.status());
    for (const ClipInfo& info : *clips) {
      if (info.skeleton_id != *id) continue;
      auto analysis = (*library)->ReanalyzeClip(info.id);
      if (!analysis.ok()) return Fail(analysis.status());
      ++reanalysed;
    }
    Status committed = transaction->Commit();
    if (!committed.ok()) return Fail(committed);
  }
  auto feet = (*library)->FeetOf(*skeleton);
  if (!feet.ok()) return Fail(feet.status());
  if (as_json) {
    json out = FeetJson(*skeleton, *feet);
    out["skeleton"] = *id;
    out["reanalysed_clips"] = reanalysed;
    PrintJson(out);
  } else {
    std::printf("skeleton #%lld %s: feet %s\n", static_cast<long long>(*id), skeleton->name.c_str(),
                FeetText(*skeleton, *feet).c_str());
    if (setting || clear) std::printf("re-analysed %d clips\n", reanalysed);
  }
  return 0;
}

// A compact contact timeline: one character per slice of frames, '#' where the foot is down
// for most of the slice.
std::string Timeline(const ClipAnalysis& a, Side side, int width) {
  const int n = a.frame_count;
  if (n <= 0) return "";
  std::vector<uint8_t> down(n, 0);
  for (const FootContact& c : a.contacts) {
    if (c.foot != side) continue;
    for (int f = std::max(0, c.first); f <= std::min(n - 1, c.last); ++f) down[f] = 1;
  }
  const int cells = std::min(n, width);
  std::string line;
  for (int k = 0; k < cells; ++k) {
    const int begin = static_cast<int>(static_cast<int64_t>(k) * n / cells);
    const int end = std::max(begin + 1, static_cast<int>(static_cast<int64_t>(k + 1) * n / cells));
    int on = 0;
    for (int f = begin; f < end; ++f) on += down[f];
    line += 2 * on >= end - begin ? '#' : '.';
  }
  return line;
}

}  // namespace

Result<SearchQuery> QueryFromFlags(const SearchFlags& flags) {
  SearchSettings settings;
  settings.types = SplitCommas(flags.types);
  for (const std::string& text : flags.tags) {
    auto tag = ParseTagFilter("--tag", text);
    if (!tag.ok()) return tag.status();
    settings.with_tags.push_back(std::move(tag).value());
  }
  for (const std::string& text : flags.without_tags) {
    auto tag = ParseTagFilter("--without-tag", text);
    if (!tag.ok()) return tag.status();
    settings.without_tags.push_back(std::move(tag).value());
  }
  for (const std::string& name : SplitCommas(flags.gaits)) {
    auto gait = ParseGaitClass(name);
    if (!gait.ok()) return Status::InvalidArgument("--gait: " + gait.status().message());
    settings.gaits.push_back(*gait);
  }
  for (const FactFlag& f : kFactFlags) {
    MOTIONKB_RETURN_IF_ERROR(ParseFactFlag(f.flag, flags.*(f.values), f.fact,
                                           settings.facts[static_cast<size_t>(f.fact)]));
  }
  for (const std::string& text : flags.weights) {
    const size_t eq = text.find('=');
    const std::string name = text.substr(0, eq);
    const FactFlag* flag = nullptr;
    for (const FactFlag& f : kFactFlags) {
      if (name == f.weight || (f.weight_alias != nullptr && name == f.weight_alias)) flag = &f;
    }
    if (flag == nullptr) {
      return Status::InvalidArgument("--weight '" + text + "': unknown fact '" + name +
                                     "' (use speed, stride, cadence, turn-rate, travel-heading, "
                                     "travel-dir or duration)");
    }
    auto weight = eq == std::string::npos ? std::nullopt : ParseNumber(text.substr(eq + 1));
    if (!weight || *weight < 0) {
      return Status::InvalidArgument("--weight '" + text + "': give FACT=W with W a number >= 0");
    }
    FactSettings& fact = settings.facts[static_cast<size_t>(flag->fact)];
    if (!fact.target) {
      return Status::InvalidArgument("--weight '" + text + "': there is no " + flag->flag +
                                     " target to weigh");
    }
    fact.weight = *weight;
  }
  settings.text = flags.text;
  auto level = SearchLevelFromName(flags.level);
  if (!level) {
    return Status::InvalidArgument("--level '" + flags.level + "': use clips, segments or all");
  }
  settings.level = *level;
  settings.limit = flags.limit;
  return BuildSearchQuery(settings);
}

void PrintClipAnalysis(Library& library, const ClipInfo& info, const Skeleton& skeleton) {
  auto analysis = library.GetClipAnalysis(info.id);
  if (!analysis.ok()) {
    std::printf("gait          %s\n", analysis.status().message().c_str());
    return;
  }
  const ClipAnalysis& a = *analysis;
  auto feet = library.FeetOf(skeleton);
  std::printf("feet          %s\n",
              feet.ok() ? FeetText(skeleton, *feet).c_str() : feet.status().message().c_str());
  if (!a.has_gait()) {
    std::printf("gait          none: %s\n", a.note.c_str());
    std::printf("path          %s m/s, heading %s deg, vertical range %s m (pelvis guess)\n",
                Figure(a.facts.speed, "%.2f").c_str(),
                Figure(a.facts.travel_heading, "%.1f", 1 / kDeg).c_str(),
                Figure(a.facts.vertical_range, "%.2f").c_str());
    return;
  }
  const MotionFacts& f = a.facts;
  std::printf("gait          %s (derived from the contacts), %d steps, %zu gait cycles\n",
              GaitClassName(a.gait), a.step_count, a.cycles.size());
  std::printf("speed         %s m/s (cycles %s..%s), stride %s m, cadence %s steps/min\n",
              Figure(f.speed, "%.2f").c_str(), Figure(a.speed_min, "%.2f").c_str(),
              Figure(a.speed_max, "%.2f").c_str(), Figure(f.stride, "%.2f").c_str(),
              Figure(f.cadence, "%.1f").c_str());
  std::printf(
      "heading       travel %s deg in the world; facing %s -> %s deg; travel %s deg "
      "from the facing (0 forward, +90 left, 180 back)\n",
      Figure(f.travel_heading, "%.1f", 1 / kDeg).c_str(),
      Figure(a.facing_start, "%.1f", 1 / kDeg).c_str(),
      Figure(a.facing_end, "%.1f", 1 / kDeg).c_str(),
      Figure(f.travel_direction, "%.1f", 1 / kDeg).c_str());
  std::printf("turn          %s deg, %s deg/s (positive = left)\n",
              Figure(a.turn_angle, "%.1f", 1 / kDeg).c_str(),
              Figure(f.turn_rate, "%.1f", 1 / kDeg).c_str());
  std::printf("vertical      %s m pelvis range; leg %s m; ground %s m; longest flight %.2f s\n",
              Figure(f.vertical_range, "%.3f").c_str(), Figure(a.leg_length, "%.3f").c_str(),
              Figure(a.ground_height, "%.3f").c_str(), a.max_flight_seconds);
  std::printf("contacts      L |%s|\n", Timeline(a, Side::kLeft, 64).c_str());
  std::printf("              R |%s|\n", Timeline(a, Side::kRight, 64).c_str());
  std::printf("              %s\n", ContactsText(a).c_str());
  if (a.cycles.empty()) return;
  std::printf("segments      %3s %4s %-9s %-5s %5s %6s %7s %7s %6s %6s\n", "#", "FOOT", "FRAMES",
              "GAIT", "SPEED", "STRIDE", "CADENCE", "TURN/S", "HEAD", "DIR");
  for (size_t i = 0; i < a.cycles.size(); ++i) {
    const GaitCycle& c = a.cycles[i];
    const std::string frames = std::to_string(c.first) + "-" + std::to_string(c.last);
    std::printf("              %3zu %4s %-9s %-5s %5s %6s %7s %7s %6s %6s\n", i,
                c.foot == Side::kLeft ? "L" : "R", frames.c_str(), GaitClassName(c.gait),
                Figure(c.facts.speed, "%.2f").c_str(), Figure(c.facts.stride, "%.2f").c_str(),
                Figure(c.facts.cadence, "%.1f").c_str(),
                Figure(c.facts.turn_rate, "%.1f", 1 / kDeg).c_str(),
                Figure(c.facts.travel_heading, "%.0f", 1 / kDeg).c_str(),
                Figure(c.facts.travel_direction, "%.0f", 1 / kDeg).c_str());
  }
}

std::shared_ptr<AnalysisCommands> AddAnalysisCommands(CLI::App& app, const std::string& library,
                                                      bool& json, std::function<int()>& run) {
  auto args = std::make_shared<AnalysisCommands>();
  AnalysisCommands& a = *args;

  auto* analyze = app.add_subcommand(
      "analyze", "recompute the gait and orientation analysis of clips (all when none named)");
  analyze->add_option("clips", a.analyze_clips, "clip names or #ids");
  AddJsonFlag(*analyze, json);
  analyze->callback([&run, &library, &json, &a] {
    run = [&] { return CmdAnalyze(library, json, a.analyze_clips); };
  });

  auto* feet = app.add_subcommand(
      "feet", "show a skeleton's feet, or override them for analysis (and re-analyse its clips)");
  feet->add_option("skeleton", a.feet_target, "skeleton #id or name, or a clip that uses it")
      ->required();
  feet->add_option("--left-foot", a.feet.left_foot, "the left ankle joint");
  feet->add_option("--left-toe", a.feet.left_toe, "the left toe joint (optional)");
  feet->add_option("--right-foot", a.feet.right_foot, "the right ankle joint");
  feet->add_option("--right-toe", a.feet.right_toe, "the right toe joint (optional)");
  feet->add_flag("--clear", a.feet_clear, "remove the override (find feet from names again)");
  AddJsonFlag(*feet, json);
  feet->callback([&run, &library, &json, &a] {
    run = [&] { return CmdFeet(library, json, a.feet_target, a.feet, a.feet_clear); };
  });

  auto* query = app.add_subcommand("query", "ask the library (docs/search.md)");
  query->require_subcommand(1);
  auto* search = query->add_subcommand(
      "search", "find clips or gait cycles by type, tags, gait and orientation, ranked");
  SearchFlags& s = a.search;
  search->add_option("--type", s.types, "motion type: a group path; repeatable or a,b");
  search->add_option("--tag", s.tags, "must carry this tag: key=value or key; repeatable");
  search->add_option("--without-tag", s.without_tags, "must not carry this tag; repeatable");
  search->add_option("--gait", s.gaits, "stationary, walk, run, jump or unknown; repeatable");
  const char* number_help = "a number ranks by closeness; LO..HI (either end optional) filters";
  search->add_option("--speed", s.speed, std::string("m/s: ") + number_help);
  search->add_option("--stride", s.stride, std::string("m: ") + number_help);
  search->add_option("--cadence", s.cadence, std::string("steps/min: ") + number_help);
  search->add_option("--turn-rate-deg", s.turn_rate_deg,
                     std::string("deg/s, positive = left: ") + number_help);
  search->add_option("--travel-heading-deg,--heading-deg", s.heading_deg,
                     "travel heading in the world, deg (atan2(x, z)): a number ranks; FROM..TO "
                     "filters an arc counter-clockwise (--heading-deg: the older name)");
  search->add_option("--travel-dir-deg", s.travel_dir_deg,
                     "travel relative to the facing, deg (0 forward, 90 left, 180 back): a "
                     "number ranks; FROM..TO filters an arc counter-clockwise");
  search->add_option("--duration", s.duration, std::string("s: ") + number_help);
  search->add_option("--weight", s.weights,
                     "FACT=W: weight of a ranking target (speed, stride, cadence, turn-rate, "
                     "travel-heading, travel-dir, duration; default 1)");
  search->add_option("--text", s.text, "words in the clip's name or description");
  search->add_option("--level", s.level, "clips (default), segments (gait cycles) or all");
  search->add_option("--limit", s.limit, "at most this many results (default 10)")
      ->check(CLI::Range(1, 100000));
  AddJsonFlag(*search, json);
  search->callback(
      [&run, &library, &json, &a] { run = [&] { return CmdSearch(library, json, a.search); }; });

  return args;
}

}  // namespace motionkb
