#include "query/synthesis.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "base/angles.h"
#include "base/format.h"
#include "motion/retarget.h"

namespace motionkb {
namespace {

constexpr double kSpeedScale = 0.1;  // m/s: one unit of distance in weight selection
constexpr double kTurnScale = 0.1;   // rad/s
constexpr int kNeighbours = 8;
constexpr double kSpeedRangeSlack = 0.01;  // of the fastest cycle's speed, see Synthesize

struct Point {
  double x = 0.0, y = 0.0;  // normalised speed, turn rate
  double d2 = 0.0;          // squared distance to the target
};

// Weights of the best simplex (triangle, segment or point) among the points for target t.
std::vector<double> SimplexWeights(const std::vector<Point>& p, double tx, double ty,
                                   int max_sources, std::vector<int>* chosen) {
  const int n = static_cast<int>(p.size());
  double best_cost = INFINITY;
  std::vector<double> best;
  auto consider = [&](std::vector<int> ids, std::vector<double> w, double residual2) {
    double cost = residual2 * 1e6;
    for (size_t k = 0; k < ids.size(); ++k) cost += w[k] * p[ids[k]].d2;
    if (cost < best_cost) {
      best_cost = cost;
      best = std::move(w);
      *chosen = std::move(ids);
    }
  };
  for (int i = 0; i < n; ++i) consider({i}, {1.0}, p[i].d2);
  if (max_sources >= 2) {
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const double ex = p[j].x - p[i].x, ey = p[j].y - p[i].y;
        const double len2 = ex * ex + ey * ey;
        if (len2 < 1e-12) continue;
        const double t = std::clamp(((tx - p[i].x) * ex + (ty - p[i].y) * ey) / len2, 0.0, 1.0);
        const double rx = p[i].x + t * ex - tx, ry = p[i].y + t * ey - ty;
        consider({i, j}, {1.0 - t, t}, rx * rx + ry * ry);
      }
    }
  }
  if (max_sources >= 3) {
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        for (int k = j + 1; k < n; ++k) {
          const double x1 = p[j].x - p[i].x, y1 = p[j].y - p[i].y;
          const double x2 = p[k].x - p[i].x, y2 = p[k].y - p[i].y;
          const double det = x1 * y2 - x2 * y1;
          if (std::abs(det) < 1e-9) continue;
          const double a = ((tx - p[i].x) * y2 - x2 * (ty - p[i].y)) / det;
          const double b = (x1 * (ty - p[i].y) - (tx - p[i].x) * y1) / det;
          if (a < -1e-9 || b < -1e-9 || a + b > 1.0 + 1e-9) continue;
          consider({i, j, k}, {1.0 - a - b, a, b}, 0.0);
        }
      }
    }
  }
  return best;
}

// The result's viewer measures against those of the source cycles' own frames.
Result<AgainstSources> JudgeAgainstCycles(std::span<const PreparedCycle> cycles,
                                          std::span<const float> weights, const Skeleton& skeleton,
                                          const SkeletonFeet& feet, const Clip& clip) {
  auto result = MeasureBodyMotion(skeleton, clip, feet);
  if (!result.ok()) return result.status();
  std::vector<BodyMotion> sources;
  std::vector<double> w;
  for (size_t i = 0; i < cycles.size(); ++i) {
    const PreparedCycle& c = cycles[i];
    auto m = MeasureBodyMotion(*c.skeleton, *c.source_clip, c.feet, c.cycle.first, c.cycle.last);
    if (!m.ok()) return m.status();
    sources.push_back(std::move(m).value());
    w.push_back(i < weights.size() ? weights[i] : 0.0);
  }
  return CompareToSources(skeleton, *result, sources, w);
}

}  // namespace

std::string DescribeRequest(const SynthesisRequest& request, GaitClass gait) {
  std::string text = GaitClassName(gait);
  std::string types;
  for (const std::string& t : request.types) types += (types.empty() ? "" : ",") + t;
  if (!types.empty() && types != text) text += " of type " + types;
  std::string tags;
  for (const TagFilter& tag : request.tags) {
    tags += (tags.empty() ? "" : " ") + tag.key + (tag.value ? "=" + *tag.value : "");
  }
  if (!tags.empty()) text += " with " + tags;
  return text;
}

namespace {

// kInvalidArgument naming the field when a request cannot be synthesised at all.
Status ValidateRequest(const SynthesisRequest& request) {
  if (!(request.speed > 0.0) || !std::isfinite(request.speed)) {
    return Status::InvalidArgument("speed must be a positive number of m/s");
  }
  if (!std::isfinite(request.turn_rate)) return Status::InvalidArgument("turn rate is not finite");
  if (!(request.duration >= 0.0) || !std::isfinite(request.duration)) {
    return Status::InvalidArgument("duration must be >= 0 seconds");
  }
  if (request.max_sources < 1 || request.max_sources > 3) {
    return Status::InvalidArgument("max_sources must be 1, 2 or 3");
  }
  return Status::Ok();
}

double SpeedOf(const SearchHit& h) { return h.facts[static_cast<int>(Fact::kSpeed)]; }
double TurnRateOf(const SearchHit& h) { return h.facts[static_cast<int>(Fact::kTurnRate)]; }

// Squared distance of a cycle from the target in (speed, turn rate), each in its scale.
double Distance2(const SearchHit& h, const SynthesisRequest& request) {
  const double dv = (SpeedOf(h) - request.speed) / kSpeedScale;
  const double dw = (TurnRateOf(h) - request.turn_rate) / kTurnScale;
  return dv * dv + dw * dw;
}

// The gait cycles of the request's types and tags with a speed and turn rate, nearest the
// target first, of one gait class: the asked one, else the nearest cycle's. kNotFound when
// there are none.
Result<std::vector<const SearchHit*>> CandidateCycles(const ClipIndex& index,
                                                      const SynthesisRequest& request,
                                                      SearchResult& found) {
  SearchQuery query;
  query.types = request.types;
  query.with_tags = request.tags;
  if (request.gait) {
    query.gaits = {*request.gait};
  } else {
    query.gaits = {GaitClass::kWalk, GaitClass::kRun};
  }
  query.level = SearchLevel::kSegments;
  query.limit = 100000;
  query.targets = {{Fact::kSpeed, request.speed, 1.0}, {Fact::kTurnRate, request.turn_rate, 1.0}};
  MOTIONKB_RETURN_IF_ERROR(ValidateQuery(query));
  auto searched = Search(index, query);
  if (!searched.ok()) return searched.status();
  found = std::move(searched).value();
  std::vector<const SearchHit*> hits;
  for (const SearchHit& h : found.hits) {
    if (std::isfinite(SpeedOf(h)) && std::isfinite(TurnRateOf(h))) hits.push_back(&h);
  }
  if (hits.empty()) {
    return Status::NotFound("no gait cycle is a " +
                            DescribeRequest(request, request.gait.value_or(GaitClass::kWalk)));
  }
  std::stable_sort(hits.begin(), hits.end(), [&](const SearchHit* a, const SearchHit* b) {
    return Distance2(*a, request) < Distance2(*b, request);
  });
  const GaitClass gait = request.gait.value_or(hits.front()->gait);
  std::erase_if(hits, [&](const SearchHit* h) { return h->gait != gait; });
  return hits;
}

Coverage CoverageOf(const std::vector<const SearchHit*>& hits) {
  Coverage cover;
  cover.cycles = hits.size();
  cover.speed_min = cover.turn_min = INFINITY;
  cover.speed_max = cover.turn_max = -INFINITY;
  for (const SearchHit* h : hits) {
    const double v = SpeedOf(*h);
    const double w = TurnRateOf(*h);
    cover.speed_min = std::min(cover.speed_min, v);
    cover.speed_max = std::max(cover.speed_max, v);
    cover.turn_min = std::min(cover.turn_min, w);
    cover.turn_max = std::max(cover.turn_max, w);
  }
  return cover;
}

// kFailedPrecondition naming the covered range when the target lies outside it.
Status CheckCovered(const SynthesisRequest& request, const Coverage& cover, GaitClass gait) {
  const std::string what = DescribeRequest(request, gait);
  // 1% of slack: the facts are float32 and a target equal to a cycle's speed, as printed,
  // must be inside (the correction step below retimes by far more than that).
  const double speed_slack = kSpeedRangeSlack * cover.speed_max;
  if (request.speed < cover.speed_min - speed_slack ||
      request.speed > cover.speed_max + speed_slack) {
    return Status::FailedPrecondition(what + " covers " + FormatFixed(cover.speed_min, 2) + ".." +
                                      FormatFixed(cover.speed_max, 2) + " m/s; " +
                                      FormatFixed(request.speed, 2) + " m/s asked");
  }
  // Turn rates: the covered range widened by what the correction may add.
  if (request.turn_rate < cover.turn_min - kMaxExtraTurnRate / 2 ||
      request.turn_rate > cover.turn_max + kMaxExtraTurnRate / 2) {
    return Status::FailedPrecondition(
        what + " covers turn rates " + FormatFixed(cover.turn_min / kDeg, 1) + ".." +
        FormatFixed(cover.turn_max / kDeg, 1) + " deg/s (plus or minus " +
        FormatFixed(kMaxExtraTurnRate / 2 / kDeg, 1) + " by correction); " +
        FormatFixed(request.turn_rate / kDeg, 1) + " deg/s asked");
  }
  return Status::Ok();
}

// Neighbours that surround the target: the two nearest in each quadrant around it, then
// the nearest overall, up to kNeighbours (hits are sorted nearest first).
std::vector<const SearchHit*> Surrounding(const std::vector<const SearchHit*>& hits,
                                          const SynthesisRequest& request) {
  std::vector<const SearchHit*> near;
  int per_quadrant[4] = {0, 0, 0, 0};
  for (const SearchHit* h : hits) {
    const bool right = SpeedOf(*h) >= request.speed;
    const bool up = TurnRateOf(*h) >= request.turn_rate;
    int& count = per_quadrant[(right ? 1 : 0) + (up ? 2 : 0)];
    if (count < kNeighbours / 4) {
      ++count;
      near.push_back(h);
    }
  }
  for (const SearchHit* h : hits) {
    if (near.size() >= static_cast<size_t>(kNeighbours)) break;
    if (std::find(near.begin(), near.end(), h) == near.end()) near.push_back(h);
  }
  return near;
}

// Up to max_sources of the neighbours with barycentric weights around the target
// (SimplexWeights), those above 1e-6 kept, renormalised, heaviest first.
std::vector<WeightedSegment> Weigh(const std::vector<const SearchHit*>& hits,
                                   const SynthesisRequest& request) {
  const size_t k = hits.size();
  std::vector<Point> points(k);
  for (size_t i = 0; i < k; ++i) {
    points[i].x = SpeedOf(*hits[i]) / kSpeedScale;
    points[i].y = TurnRateOf(*hits[i]) / kTurnScale;
    points[i].d2 = Distance2(*hits[i], request);
  }
  std::vector<int> chosen;
  const std::vector<double> weights =
      SimplexWeights(points, request.speed / kSpeedScale, request.turn_rate / kTurnScale,
                     request.max_sources, &chosen);
  std::vector<WeightedSegment> out;
  for (size_t c = 0; c < chosen.size(); ++c) {
    if (weights[c] <= 1e-6) continue;
    const SearchHit& h = *hits[chosen[c]];
    WeightedSegment s;
    s.clip_id = h.clip_id;
    s.clip_name = h.clip_name;
    s.segment = h.segment;
    s.first_frame = h.first_frame;
    s.last_frame = h.last_frame;
    s.gait = h.gait;
    s.speed = SpeedOf(h);
    s.turn_rate = TurnRateOf(h);
    s.weight = weights[c];
    out.push_back(std::move(s));
  }
  double sum = 0.0;
  for (const WeightedSegment& s : out) sum += s.weight;
  for (WeightedSegment& s : out) s.weight /= sum;
  std::stable_sort(out.begin(), out.end(), [](const WeightedSegment& a, const WeightedSegment& b) {
    return a.weight > b.weight;
  });
  return out;
}

}  // namespace

Result<std::vector<WeightedSegment>> ChooseSources(const ClipIndex& index,
                                                   const SynthesisRequest& request,
                                                   Coverage* coverage) {
  MOTIONKB_RETURN_IF_ERROR(ValidateRequest(request));
  SearchResult found;
  auto hits = CandidateCycles(index, request, found);
  if (!hits.ok()) return hits.status();
  const Coverage cover = CoverageOf(*hits);
  if (coverage != nullptr) *coverage = cover;
  MOTIONKB_RETURN_IF_ERROR(CheckCovered(request, cover, hits->front()->gait));
  return Weigh(Surrounding(*hits, request), request);
}

Result<SynthesisResult> SynthesizeFromCycles(std::span<const PreparedCycle> cycles,
                                             std::span<const float> weights, double speed,
                                             double turn_rate, double duration, bool correct) {
  if (!(speed > 0.0) || !std::isfinite(speed) || !std::isfinite(turn_rate)) {
    return Status::InvalidArgument("speed must be positive and the turn rate finite");
  }
  SynthesisResult result;
  BlendOptions options;
  options.duration = duration;
  const bool one_cycle = duration == 0.0;
  size_t heavy = 0;
  for (size_t i = 0; i < weights.size() && i < cycles.size(); ++i) {
    if (weights[i] > weights[heavy]) heavy = i;
  }
  if (cycles.empty()) return Status::InvalidArgument("a synthesis needs at least one cycle");
  const Skeleton& skeleton = *cycles[heavy].skeleton;
  const SkeletonFeet& feet = cycles[heavy].feet;
  ClipAnalysis analysis;
  TrackBuffers buffers;
  const int rounds = correct ? 4 : 1;
  for (int round = 0; round < rounds; ++round) {
    auto clip = BlendCycles(cycles, weights, options, &result.info);
    if (!clip.ok()) return clip.status();
    MOTIONKB_RETURN_IF_ERROR(AnalyzeClip(skeleton, *clip, feet, {}, &analysis, &buffers));
    result.clip = std::move(clip).value();
    result.measured_speed = analysis.facts.speed;
    result.measured_turn_rate = analysis.facts.turn_rate;
    result.corrections = round;
    const double vm = analysis.facts.speed, wm = analysis.facts.turn_rate;
    if (!correct || !std::isfinite(vm) || !(vm > 0.0)) break;
    const bool speed_ok = std::abs(vm - speed) <= 0.005 * speed;
    const bool turn_ok = !std::isfinite(wm) || std::abs(wm - turn_rate) <= 0.25 * kDeg;
    if (speed_ok && turn_ok) break;
    if (round + 1 == rounds) break;
    const double lo = 1.0 / kMaxCorrectionScale, hi = kMaxCorrectionScale;
    if (!speed_ok) {
      if (one_cycle) {
        options.travel_scale = std::clamp(options.travel_scale * speed / vm, lo, hi);
      } else {
        options.time_scale = std::clamp(options.time_scale * vm / speed, lo, hi);
      }
    }
    if (!turn_ok) {
      const double period = result.info.cycle_duration;
      // The turn per cycle scales with retiming; aim the extra turn at the new period.
      const double limit = kMaxExtraTurnRate * period;
      options.extra_turn =
          std::clamp(options.extra_turn + (turn_rate - wm) * period, -limit, limit);
    }
  }
  result.time_scale = options.time_scale;
  result.travel_scale = options.travel_scale;
  result.extra_turn = options.extra_turn;
  result.skeleton = skeleton;
  auto skate = MeasureFootSkate(skeleton, result.clip, feet, analysis);
  if (!skate.ok()) return skate.status();
  result.skate = *skate;
  auto viewer = JudgeAgainstCycles(cycles, weights, skeleton, feet, result.clip);
  if (!viewer.ok()) return viewer.status();
  result.viewer = std::move(viewer).value();
  return result;
}

Result<LoadedCycles> LoadCycles(Library& library, const std::vector<WeightedSegment>& segments) {
  auto read = library.BeginReadTransaction();
  if (!read.ok()) return read.status();
  LoadedCycles out;
  for (const WeightedSegment& s : segments) {
    auto item = std::make_unique<LoadedCycles::Source>();
    auto clip = library.ReadClip(s.clip_id);
    if (!clip.ok()) return clip.status();
    item->clip = std::move(clip).value();
    auto skeleton = library.GetSkeleton(item->clip.skeleton_id);
    if (!skeleton.ok()) return skeleton.status();
    item->skeleton = std::move(skeleton).value();
    auto analysis = library.GetClipAnalysis(s.clip_id);
    if (!analysis.ok()) return analysis.status();
    item->analysis = std::move(analysis).value();
    out.sources.push_back(std::move(item));
    out.weights.push_back(static_cast<float>(s.weight));
  }
  // Sources of other performers of the heaviest source's rig (the same joints, other rest
  // offsets) are carried onto its skeleton first (motion/retarget.h: its offsets win, the root
  // path scaled to its legs), as a transition carries B onto A: blended as they were, their
  // poses would mix two sets of bone lengths and their root paths two leg lengths.
  size_t heavy = 0;
  for (size_t i = 0; i < out.weights.size(); ++i) {
    if (out.weights[i] > out.weights[heavy]) heavy = i;
  }
  const Skeleton* target = out.sources.empty() ? nullptr : &out.sources[heavy]->skeleton;
  for (size_t i = 0; i < out.sources.size(); ++i) {
    LoadedCycles::Source& item = *out.sources[i];
    const WeightedSegment& s = segments[i];
    // The source's own skate, as recorded.
    auto feet = library.FeetOf(item.skeleton);
    if (!feet.ok()) return feet.status();
    auto skate = MeasureFootSkate(item.skeleton, item.clip, *feet, item.analysis);
    if (!skate.ok()) return skate.status();
    out.worst_source_skate_cm = std::max(out.worst_source_skate_cm, skate->mean_cm);
    if (i != heavy && item.skeleton.id != target->id && item.skeleton.SameJoints(*target)) {
      auto carried = CarryClipOnto(item.clip, item.skeleton, *target);
      if (!carried.ok()) return carried.status();
      item.clip = std::move(carried).value();
      item.skeleton = *target;
      feet = library.FeetOf(item.skeleton);
      if (!feet.ok()) return feet.status();
      out.carried += 1;
    }
    int cycle = -1;
    for (size_t c = 0; c < item.analysis.cycles.size(); ++c) {
      if (item.analysis.cycles[c].first == s.first_frame &&
          item.analysis.cycles[c].last == s.last_frame) {
        cycle = static_cast<int>(c);
      }
    }
    if (cycle < 0) {
      return Status::Corruption("clip '" + s.clip_name + "' has no stored gait cycle " +
                                std::to_string(s.first_frame) + "-" + std::to_string(s.last_frame) +
                                "; re-run motionkb analyze");
    }
    auto prepared =
        PrepareCycle(CycleSource{&item.clip, &item.skeleton, &item.analysis, cycle, *feet});
    if (!prepared.ok()) return prepared.status();
    out.cycles.push_back(std::move(prepared).value());
  }
  return out;
}

Result<SynthesisResult> Synthesize(Library& library, const ClipIndex& index,
                                   const SynthesisRequest& request) {
  Coverage coverage;
  auto chosen = ChooseSources(index, request, &coverage);
  if (!chosen.ok()) return chosen.status();
  auto loaded = LoadCycles(library, *chosen);
  if (!loaded.ok()) return loaded.status();
  if (!loaded->sources.empty()) {
    // Checked before anything is blended: the output is `duration` at the sources' rate.
    const Clip& first = loaded->sources.front()->clip;
    MOTIONKB_RETURN_IF_ERROR(request.limits.CheckFrames(request.duration * first.fps + 1.0,
                                                        first.joint_count, "duration"));
  }
  auto result = SynthesizeFromCycles(loaded->cycles, loaded->weights, request.speed,
                                     request.turn_rate, request.duration, request.correct);
  if (!result.ok()) return result.status();
  result->sources = std::move(chosen).value();
  result->coverage = coverage;
  result->worst_source_skate_cm = loaded->worst_source_skate_cm;
  return result;
}

}  // namespace motionkb
