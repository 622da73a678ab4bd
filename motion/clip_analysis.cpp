#include "motion/clip_analysis.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "base/angles.h"
#include "motion/foot_contacts.h"

namespace motionkb {
namespace {

// Without legs there is no leg length to scale thresholds by; an adult's is assumed.
constexpr float kAssumedLegLength = 0.9f;

float Median(std::vector<float> values) {
  if (values.empty()) return kNoFact;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5f * (values[n / 2 - 1] + values[n / 2]);
}

// The mean of the values within +-50% of their median: robust to a few outliers (a pause
// between steps, a shuffle) and, unlike the median, not stuck to whole frames.
float RobustMean(const std::vector<float>& values) {
  const float median = Median(values);
  if (std::isnan(median)) return kNoFact;
  double sum = 0.0;
  int count = 0;
  for (float v : values) {
    if (v >= 0.5f * median && v <= 1.5f * median) {
      sum += v;
      ++count;
    }
  }
  return count > 0 ? static_cast<float>(sum / count) : median;
}

// Centred box filter of the floor-plane path (x, z) over `window` frames; near the ends the
// window shrinks symmetrically so that it stays centred.
void SmoothPath(std::span<const glm::vec3> p, int window, std::vector<float>& sx,
                std::vector<float>& sz) {
  const int n = static_cast<int>(p.size());
  sx.assign(n, 0.0f);
  sz.assign(n, 0.0f);
  std::vector<double> cx(n + 1, 0.0), cz(n + 1, 0.0);  // prefix sums
  for (int f = 0; f < n; ++f) {
    cx[f + 1] = cx[f] + p[f].x;
    cz[f + 1] = cz[f] + p[f].z;
  }
  const int half = window / 2;
  for (int f = 0; f < n; ++f) {
    const int h = std::min({half, f, n - 1 - f});
    const int count = 2 * h + 1;
    sx[f] = static_cast<float>((cx[f + h + 1] - cx[f - h]) / count);
    sz[f] = static_cast<float>((cz[f + h + 1] - cz[f - h]) / count);
  }
}

// The same centred, shrinking box filter over one value per frame.
void SmoothValues(const std::vector<double>& u, int window, std::vector<double>& out) {
  const int n = static_cast<int>(u.size());
  std::vector<double> c(n + 1, 0.0);
  for (int f = 0; f < n; ++f) c[f + 1] = c[f] + u[f];
  out.assign(n, 0.0);
  const int half = window / 2;
  for (int f = 0; f < n; ++f) {
    const int h = std::min({half, f, n - 1 - f});
    out[f] = (c[f + h + 1] - c[f - h]) / (2 * h + 1);
  }
}

// Facing heading per frame from the hips: forward = (left hip - right hip) x up, unwrapped so
// that consecutive frames differ by less than pi.
void FacingHeadings(std::span<const glm::vec3> left_hip, std::span<const glm::vec3> right_hip,
                    std::vector<double>& unwrapped) {
  const size_t n = left_hip.size();
  unwrapped.assign(n, 0.0);
  double previous = 0.0;
  for (size_t f = 0; f < n; ++f) {
    const glm::vec3 across = left_hip[f] - right_hip[f];
    // (a.x, a.y, a.z) x (0, 1, 0) = (-a.z, 0, a.x)
    const double heading = std::atan2(-static_cast<double>(across.z), across.x);
    unwrapped[f] = f == 0 ? heading : previous + WrapAngle(heading - WrapAngle(previous));
    previous = unwrapped[f];
  }
}

// Path facts of the whole clip from the pelvis track: speed, travel heading, vertical range;
// with facing headings also the travel direction and the turn. `facing_window` frames.
void ClipTrajectory(std::span<const glm::vec3> pelvis, const std::vector<double>* facing,
                    double fps, const AnalysisOptions& o, float leg, int facing_window,
                    ClipAnalysis* out) {
  const int n = static_cast<int>(pelvis.size());
  MotionFacts& facts = out->facts;
  float y_min = pelvis[0].y, y_max = pelvis[0].y;
  for (const glm::vec3& p : pelvis) {
    y_min = std::min(y_min, p.y);
    y_max = std::max(y_max, p.y);
  }
  facts.vertical_range = y_max - y_min;
  const double duration = out->duration_seconds();
  std::vector<float> sx, sz;
  SmoothPath(pelvis, FramesFor(o.trajectory_window_seconds, fps) | 1, sx, sz);
  double path = 0.0;
  for (int f = 0; f + 1 < n; ++f) path += FloorDistance(sx[f + 1], sz[f + 1], sx[f], sz[f]);
  facts.speed = duration > 0 ? static_cast<float>(path / duration) : 0.0f;
  const bool travels = facts.speed >= o.min_travel_speed * leg && n > 1;
  if (travels) {
    facts.travel_heading =
        static_cast<float>(std::atan2(sx[n - 1] - sx[0], static_cast<double>(sz[n - 1] - sz[0])));
  }
  if (facing == nullptr || n < 2) return;

  const int w = std::clamp(facing_window, 1, std::max(1, n / 2));
  double start = 0.0, end = 0.0;
  for (int f = 0; f < w; ++f) {
    start += (*facing)[f];
    end += (*facing)[n - w + f];
  }
  start /= w;
  end /= w;
  out->facing_start = static_cast<float>(WrapAngle(start));
  out->facing_end = static_cast<float>(WrapAngle(end));
  out->turn_angle = static_cast<float>(end - start);
  facts.turn_rate = static_cast<float>((end - start) / ((n - w) / fps));
  if (travels) {
    std::vector<double> smooth_facing;
    SmoothValues(*facing, w | 1, smooth_facing);
    // Sum of the path's steps turned into the facing's frame: a step (dx, dz) at relative
    // angle rel = atan2(dx, dz) - facing contributes |step| (cos rel, sin rel).
    double c = 0.0, s = 0.0;
    for (int f = 0; f + 1 < n; ++f) {
      const double dx = sx[f + 1] - sx[f], dz = sz[f + 1] - sz[f];
      const double heading = 0.5 * (smooth_facing[f] + smooth_facing[f + 1]);
      const double cos_h = std::cos(heading), sin_h = std::sin(heading);
      c += dz * cos_h + dx * sin_h;
      s += dx * cos_h - dz * sin_h;
    }
    if (c != 0.0 || s != 0.0) facts.travel_direction = static_cast<float>(std::atan2(s, c));
  }
}

Status CheckTracks(const GaitTracks& t) {
  if (!(t.fps > 0.0) || !std::isfinite(t.fps)) {
    return Status::InvalidArgument("analysis needs a positive frame rate");
  }
  if (t.frame_count <= 0) return Status::InvalidArgument("analysis needs at least one frame");
  if (!(t.leg_length > 0.0f) || !std::isfinite(t.leg_length)) {
    return Status::InvalidArgument("analysis needs a positive leg length");
  }
  const size_t n = static_cast<size_t>(t.frame_count);
  const std::pair<const char*, std::span<const glm::vec3>> required[] = {
      {"pelvis", t.pelvis},       {"left hip", t.left_hip},     {"right hip", t.right_hip},
      {"left foot", t.left_foot}, {"right foot", t.right_foot},
  };
  for (const auto& [name, span] : required) {
    if (span.size() != n) {
      return Status::InvalidArgument(std::string("the ") + name + " track holds " +
                                     std::to_string(span.size()) + " positions for " +
                                     std::to_string(n) + " frames");
    }
  }
  for (const auto& [name, span] : {std::pair{"left toe", t.left_toe}, {"right toe", t.right_toe}}) {
    if (!span.empty() && span.size() != n) {
      return Status::InvalidArgument(std::string("the ") + name + " track holds " +
                                     std::to_string(span.size()) + " positions for " +
                                     std::to_string(n) + " frames");
    }
  }
  return Status::Ok();
}

void ResetAnalysis(ClipAnalysis* out, int frames, double fps) {
  std::vector<FootContact> contacts = std::move(out->contacts);
  std::vector<GaitCycle> cycles = std::move(out->cycles);
  *out = ClipAnalysis{};
  out->frame_count = frames;
  out->fps = fps;
  contacts.clear();
  cycles.clear();
  out->contacts = std::move(contacts);
  out->cycles = std::move(cycles);
}

// The pelvis for a skeleton without feet: a joint named like hips or pelvis, else joint 0.
int PelvisGuess(const Skeleton& skeleton) {
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    std::string lower;
    for (char c : skeleton.joints[j].name) {
      lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    Side side;
    if (lower.find("hip") != std::string::npos && !NameSide(skeleton.joints[j].name, &side)) {
      return j;
    }
    if (lower.find("pelvis") != std::string::npos) return j;
  }
  return 0;
}

}  // namespace

const char* GaitClassName(GaitClass gait) {
  switch (gait) {
    case GaitClass::kUnknown:
      return "unknown";
    case GaitClass::kStationary:
      return "stationary";
    case GaitClass::kWalk:
      return "walk";
    case GaitClass::kRun:
      return "run";
    case GaitClass::kJump:
      return "jump";
  }
  return "unknown";
}

Result<GaitClass> ParseGaitClass(std::string_view text) {
  for (int g = 0; g < kGaitClassCount; ++g) {
    if (text == GaitClassName(static_cast<GaitClass>(g))) return static_cast<GaitClass>(g);
  }
  return Status::InvalidArgument("unknown gait class '" + std::string(text) +
                                 "' (use stationary, walk, run, jump or unknown)");
}

namespace {

// The gait cycles of the foot with more steps (ties: the earlier first step, then left): from
// a step of that foot to its next step with exactly one step of the other foot between, each
// with its own facts and gait class (its own passages decide; when they do not, the clip's
// class does: run for a running clip, else walk). `facing` is the unwrapped facing heading.
void FindCycles(const GaitTracks& t, const AnalysisOptions& o, const std::vector<int>& steps,
                const FootSupport& support, int min_flight, const std::vector<double>& facing,
                ClipAnalysis* out) {
  const std::vector<FootContact>& contacts = out->contacts;
  const double fps = t.fps;
  int count[2] = {0, 0}, first_step[2] = {t.frame_count, t.frame_count};
  for (int i : steps) {
    const int s = contacts[i].foot == Side::kLeft ? 0 : 1;
    ++count[s];
    first_step[s] = std::min(first_step[s], contacts[i].first);
  }
  const int ref =
      count[1] > count[0] || (count[1] == count[0] && first_step[1] < first_step[0]) ? 1 : 0;
  const Side ref_side = ref == 0 ? Side::kLeft : Side::kRight;
  const GaitClass clip_gait = out->gait == GaitClass::kRun ? GaitClass::kRun : GaitClass::kWalk;
  std::vector<int> onsets;
  for (size_t i = 0; i < steps.size(); ++i) {
    const FootContact& a = contacts[steps[i]];
    if (a.foot != ref_side) continue;
    size_t j = i + 1;
    int others = 0;
    while (j < steps.size() && contacts[steps[j]].foot != ref_side) {
      ++others;
      ++j;
    }
    if (j >= steps.size() || others != 1) continue;
    const FootContact& b = contacts[steps[j]];
    GaitCycle cycle;
    cycle.foot = ref_side;
    cycle.first = a.first;
    cycle.last = b.first;
    const double duration = (cycle.last - cycle.first) / fps;
    const glm::vec3 chord = t.pelvis[cycle.last] - t.pelvis[cycle.first];
    const double chord_length = std::hypot(chord.x, chord.z);
    const double turn = facing[cycle.last] - facing[cycle.first];
    // On a circular arc turning by `turn`, arc = chord * (turn / 2) / sin(turn / 2).
    const double half = std::min(std::abs(turn) / 2.0, kPi / 2.0);
    const double arc = half > 1e-6 ? chord_length * half / std::sin(half) : chord_length;
    MotionFacts& f = cycle.facts;
    f.speed = static_cast<float>(arc / duration);
    f.stride = FloorDistance(b.x, b.z, a.x, a.z);
    int cycle_steps = 0;
    for (int k : steps) {
      if (contacts[k].first >= cycle.first && contacts[k].first < cycle.last) ++cycle_steps;
    }
    f.cadence = static_cast<float>(60.0 * cycle_steps / duration);
    f.turn_rate = static_cast<float>(turn / duration);
    if (f.speed >= o.min_travel_speed * t.leg_length) {
      f.travel_heading = static_cast<float>(std::atan2(chord.x, static_cast<double>(chord.z)));
      double mean_facing = 0.0;
      for (int g = cycle.first; g <= cycle.last; ++g) mean_facing += facing[g];
      mean_facing /= cycle.last - cycle.first + 1;
      f.travel_direction = static_cast<float>(WrapAngle(f.travel_heading - mean_facing));
    }
    float y_min = t.pelvis[cycle.first].y, y_max = y_min;
    for (int g = cycle.first; g <= cycle.last; ++g) {
      y_min = std::min(y_min, t.pelvis[g].y);
      y_max = std::max(y_max, t.pelvis[g].y);
    }
    f.vertical_range = y_max - y_min;
    onsets.assign(1, cycle.first);
    for (int k : steps) {
      if (contacts[k].first > cycle.first && contacts[k].first <= cycle.last) {
        onsets.push_back(contacts[k].first);
      }
    }
    cycle.gait = GaitOfPassages(support.feet_down, onsets, min_flight, clip_gait);
    out->cycles.push_back(cycle);
  }
}

// The clip's facts once its cycles are known: the trajectory (the facing averaged over the
// median cycle's length at each end, or trajectory_window_seconds without cycles), stride and
// cadence as robust means over all strides and step intervals, and the speed range over the
// cycles (the clip's speed when there are none).
void ClipFacts(const GaitTracks& t, const AnalysisOptions& o, const std::vector<int>& steps,
               const std::vector<double>& facing, ClipAnalysis* out) {
  const std::vector<FootContact>& contacts = out->contacts;
  const double fps = t.fps;
  std::vector<float> strides, intervals;
  // Strides of both feet: successive contacts of one foot, the later one a step.
  const FootContact* previous[2] = {nullptr, nullptr};
  for (const FootContact& c : contacts) {
    const int s = c.foot == Side::kLeft ? 0 : 1;
    if (previous[s] != nullptr && c.step) {
      strides.push_back(FloorDistance(c.x, c.z, previous[s]->x, previous[s]->z));
    }
    previous[s] = &c;
  }
  for (size_t i = 0; i + 1 < steps.size(); ++i) {
    intervals.push_back(
        static_cast<float>((contacts[steps[i + 1]].first - contacts[steps[i]].first) / fps));
  }
  int facing_window = FramesFor(o.trajectory_window_seconds, fps);
  if (!out->cycles.empty()) {
    std::vector<float> lengths;
    for (const GaitCycle& c : out->cycles) lengths.push_back(static_cast<float>(c.last - c.first));
    facing_window = std::max(1, static_cast<int>(std::lround(Median(lengths))));
  }
  ClipTrajectory(t.pelvis, &facing, fps, o, t.leg_length, facing_window, out);
  out->facts.stride = RobustMean(strides);
  const float interval = RobustMean(intervals);
  out->facts.cadence = interval > 0 ? 60.0f / interval : kNoFact;
  if (out->cycles.empty()) {
    out->speed_min = out->speed_max = out->facts.speed;
  } else {
    out->speed_min = out->speed_max = out->cycles[0].facts.speed;
    for (const GaitCycle& c : out->cycles) {
      out->speed_min = std::min(out->speed_min, c.facts.speed);
      out->speed_max = std::max(out->speed_max, c.facts.speed);
    }
  }
}

}  // namespace

Status AnalyzeTracksJob::Validate() const {
  if (output == nullptr) return Status::InvalidArgument("analysis needs an output");
  return CheckTracks(tracks);
}

Status AnalyzeTracksJob::Run() const {
  MOTIONKB_RETURN_IF_ERROR(Validate());
  const GaitTracks& t = tracks;
  ClipAnalysis* out = output;
  ResetAnalysis(out, t.frame_count, t.fps);
  out->feet = FeetSource::kNames;  // the caller says where the feet came from
  out->leg_length = t.leg_length;

  const PlantedHeights planted = FindPlantedHeights(t);
  out->ground_height = planted.ground();
  FootSupport support;
  FindFootContacts(t, options, planted, out->contacts, support);
  const std::vector<int> steps = MarkSteps(t, options, out->contacts);
  out->step_count = static_cast<int>(steps.size());
  const Flights flights = FindFlights(t, options, out->contacts, support.down);
  out->max_flight_seconds = static_cast<float>(flights.longest_frames / t.fps);
  const int min_flight = FramesFor(options.min_flight_seconds, t.fps);
  out->gait = ClassifyGait(out->contacts, steps, support, flights.jumped, min_flight);

  std::vector<double> facing;  // raw, unwrapped
  FacingHeadings(t.left_hip, t.right_hip, facing);
  FindCycles(t, options, steps, support, min_flight, facing, out);
  ClipFacts(t, options, steps, facing, out);
  return Status::Ok();
}

Status AnalyzeTracks(const GaitTracks& tracks, const AnalysisOptions& options, ClipAnalysis* out) {
  return AnalyzeTracksJob{tracks, options, out}.Run();
}

Status ExtractTracks(const Skeleton& skeleton, const Clip& clip, const SkeletonFeet& feet,
                     TrackBuffers* buffers) {
  if (!feet.found()) return Status::InvalidArgument("the skeleton's feet are not known");
  if (clip.joint_count != skeleton.joint_count()) {
    return Status::InvalidArgument(
        "clip '" + clip.name + "' has " + std::to_string(clip.joint_count) +
        " joints but the skeleton has " + std::to_string(skeleton.joint_count()));
  }
  const int joints = skeleton.joint_count();
  const int n = clip.frame_count();
  std::vector<uint8_t> needed(joints, 0);
  auto need = [&](int j) {
    for (; j >= 0 && !needed[j]; j = skeleton.joints[j].parent) needed[j] = 1;
  };
  for (int j : {feet.pelvis, feet.left.hip, feet.right.hip, feet.left.foot, feet.right.foot,
                feet.left.toe, feet.right.toe}) {
    if (j >= 0) need(j);
  }
  std::vector<int> order;
  for (int j = 0; j < joints; ++j) {
    if (needed[j]) order.push_back(j);
  }
  TrackBuffers& b = *buffers;
  for (auto* v : {&b.pelvis, &b.left_hip, &b.right_hip, &b.left_foot, &b.right_foot}) {
    v->resize(n);
  }
  b.left_toe.resize(feet.left.toe >= 0 && feet.right.toe >= 0 ? n : 0);
  b.right_toe.resize(b.left_toe.size());
  b.leg.resize(n);
  // The chain joints from each foot up to (and including) its hip, for the leg length.
  std::vector<int> chains[2];
  for (int s = 0; s < 2; ++s) {
    const LegJoints& leg = s == 0 ? feet.left : feet.right;
    for (int j = leg.foot; j >= 0; j = skeleton.joints[j].parent) {
      chains[s].push_back(j);
      if (j == leg.hip) break;
    }
  }
  std::vector<glm::quat> rotation(joints);
  std::vector<glm::vec3> position(joints);
  const bool translated = clip.has_translations();
  for (int f = 0; f < n; ++f) {
    const size_t base = static_cast<size_t>(f) * joints;
    for (int j : order) {
      const glm::quat& local = clip.rotations[base + j];
      if (j == 0) {
        rotation[0] = local;
        position[0] = clip.root_positions[f];
        continue;
      }
      const int parent = skeleton.joints[j].parent;
      const glm::vec3& offset =
          translated ? clip.translations[base + j] : skeleton.joints[j].offset;
      rotation[j] = rotation[parent] * local;
      position[j] = position[parent] + rotation[parent] * offset;
    }
    b.pelvis[f] = position[feet.pelvis];
    b.left_hip[f] = position[feet.left.hip];
    b.right_hip[f] = position[feet.right.hip];
    b.left_foot[f] = position[feet.left.foot];
    b.right_foot[f] = position[feet.right.foot];
    if (!b.left_toe.empty()) {
      b.left_toe[f] = position[feet.left.toe];
      b.right_toe[f] = position[feet.right.toe];
    }
    float length = 0.0f;
    for (const std::vector<int>& chain : chains) {
      for (size_t k = 0; k + 1 < chain.size(); ++k) {
        length += glm::length(position[chain[k]] - position[chain[k + 1]]);
      }
    }
    b.leg[f] = 0.5f * length;
  }
  GaitTracks& t = b.tracks;
  t.fps = clip.fps;
  t.frame_count = n;
  t.pelvis = b.pelvis;
  t.left_hip = b.left_hip;
  t.right_hip = b.right_hip;
  t.left_foot = b.left_foot;
  t.right_foot = b.right_foot;
  t.left_toe = b.left_toe;
  t.right_toe = b.right_toe;
  t.leg_length = Percentile(b.leg, 0.5);
  return Status::Ok();
}

Status AnalyzeClip(const Skeleton& skeleton, const Clip& clip, const SkeletonFeet& feet,
                   const AnalysisOptions& options, ClipAnalysis* out, TrackBuffers* buffers) {
  TrackBuffers local;
  if (buffers == nullptr) buffers = &local;
  if (clip.frame_count() == 0) return Status::InvalidArgument("clip '" + clip.name + "' is empty");
  if (feet.found()) {
    MOTIONKB_RETURN_IF_ERROR(ExtractTracks(skeleton, clip, feet, buffers));
    if (buffers->tracks.leg_length >= 0.05f) {
      MOTIONKB_RETURN_IF_ERROR(AnalyzeTracks(buffers->tracks, options, out));
      out->feet = feet.source;
      return Status::Ok();
    }
  }
  // No gait facts: the path of a pelvis guess only.
  SkeletonFeet pelvis_only;
  pelvis_only.pelvis = PelvisGuess(skeleton);
  pelvis_only.left.foot = pelvis_only.right.foot = pelvis_only.left.hip = pelvis_only.right.hip =
      pelvis_only.pelvis;
  pelvis_only.source = FeetSource::kNames;
  MOTIONKB_RETURN_IF_ERROR(ExtractTracks(skeleton, clip, pelvis_only, buffers));
  ResetAnalysis(out, clip.frame_count(), clip.fps);
  out->feet = FeetSource::kNone;
  out->note = feet.found() ? "the legs have no length (feet at the hips)" : feet.note;
  out->gait = GaitClass::kUnknown;
  ClipTrajectory(buffers->pelvis, nullptr, clip.fps, options, kAssumedLegLength, 1, out);
  out->speed_min = out->speed_max = out->facts.speed;
  return Status::Ok();
}

std::string ContactsText(const ClipAnalysis& analysis) {
  std::string text;
  for (Side side : {Side::kLeft, Side::kRight}) {
    if (!text.empty()) text += " | ";
    text += side == Side::kLeft ? "L" : "R";
    for (const FootContact& c : analysis.contacts) {
      if (c.foot != side) continue;
      text += ' ' + std::to_string(c.first) + '-' + std::to_string(c.last);
      if (c.step) text += '*';
    }
  }
  return text;
}

Result<std::vector<FootContact>> ParseContactsText(std::string_view text) {
  std::vector<FootContact> out;
  const auto bad = [&](const std::string& why) {
    return Status::Corruption("contacts '" + std::string(text.substr(0, 80)) + "': " + why);
  };
  Side side = Side::kLeft;
  bool have_side = false;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == ' ' || c == '|') {
      ++i;
      continue;
    }
    if (c == 'L' || c == 'R') {
      side = c == 'L' ? Side::kLeft : Side::kRight;
      have_side = true;
      ++i;
      continue;
    }
    if (!have_side) return bad("a range before the foot letter");
    int first = 0, last = 0;
    auto [p, ec] = std::from_chars(text.data() + i, text.data() + text.size(), first);
    if (ec != std::errc() || p == text.data() + text.size() || *p != '-') {
      return bad("expected FIRST-LAST at offset " + std::to_string(i));
    }
    auto [q, ec2] = std::from_chars(p + 1, text.data() + text.size(), last);
    if (ec2 != std::errc() || last < first || first < 0) {
      return bad("expected FIRST-LAST at offset " + std::to_string(i));
    }
    FootContact contact;
    contact.foot = side;
    contact.first = first;
    contact.last = last;
    i = static_cast<size_t>(q - text.data());
    if (i < text.size() && text[i] == '*') {
      contact.step = true;
      ++i;
    }
    out.push_back(contact);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const FootContact& a, const FootContact& b) { return a.first < b.first; });
  return out;
}

}  // namespace motionkb
