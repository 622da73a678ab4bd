#include "motion/clip_analysis.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <numbers>

namespace motionkb {
namespace {

constexpr double kPi = std::numbers::pi;
// Without legs there is no leg length to scale thresholds by; an adult's is assumed.
constexpr float kAssumedLegLength = 0.9f;

// a wrapped to (-pi, pi]; fast for angles a few turns away (std::remainder is slow).
double WrapAngle(double a) {
  if (!std::isfinite(a)) return a;
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

// The value at fraction p of the sorted values (nearest rank below); values is scratch.
float Percentile(std::vector<float>& values, double p) {
  if (values.empty()) return kNoFact;
  const size_t k = static_cast<size_t>(p * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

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

float FloorDistance(float ax, float az, float bx, float bz) { return std::hypot(ax - bx, az - bz); }

// Frames a duration covers at fps, at least 1.
int FramesFor(double seconds, double fps) {
  return std::max(1, static_cast<int>(std::ceil(seconds * fps - 1e-6)));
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

// Contacts of one foot by the hysteresis rule of docs/analysis.md.
struct FootPoint {
  std::span<const glm::vec3> track;
  float planted = 0.0f;  // planted height of this point, metres
};

void FindContacts(Side side, const FootPoint* points, int point_count, double fps,
                  const AnalysisOptions& o, float leg, std::span<const glm::vec3> ankle,
                  std::vector<uint8_t>& state, std::vector<FootContact>& out) {
  const int n = static_cast<int>(ankle.size());
  const float h_on = o.contact_height_on * leg, h_off = o.contact_height_off * leg;
  // Speeds compare squared: |p(f+1) - p(f-1)|^2 against (v * (b - a) / fps)^2.
  const float v_on = o.contact_speed_on * leg, v_off = o.contact_speed_off * leg;
  state.assign(n, 0);
  bool in = false;
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    const float dt = b > a ? static_cast<float>((b - a) / fps) : 0.0f;
    const float on2 = v_on * v_on * dt * dt, off2 = v_off * v_off * dt * dt;
    bool on = false, stay = false;
    for (int p = 0; p < point_count; ++p) {
      const std::span<const glm::vec3> t = points[p].track;
      const float h = t[f].y - points[p].planted;
      const glm::vec3 d = t[b] - t[a];
      const float d2 = glm::dot(d, d);
      on = on || (h < h_on && d2 < on2);
      stay = stay || (h < h_off && d2 < off2);
    }
    in = in ? stay : on;
    state[f] = in ? 1 : 0;
  }
  const int min_frames = FramesFor(o.min_contact_seconds, fps);
  for (int f = 0; f < n;) {
    if (!state[f]) {
      ++f;
      continue;
    }
    int last = f;
    while (last + 1 < n && state[last + 1]) ++last;
    if (last - f + 1 >= min_frames) {
      FootContact contact;
      contact.foot = side;
      contact.first = f;
      contact.last = last;
      double x = 0.0, z = 0.0;
      for (int g = f; g <= last; ++g) {
        x += ankle[g].x;
        z += ankle[g].z;
      }
      contact.x = static_cast<float>(x / (last - f + 1));
      contact.z = static_cast<float>(z / (last - f + 1));
      out.push_back(contact);
    }
    f = last + 1;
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

// True when the flight [begin, end) goes from one foot to the other as in running: the foot
// that left last differs from the one that lands first, neither foot left with the other
// (within `pair` frames) and neither lands with the other. Otherwise it is a hop or a
// two-footed jump.
bool Alternates(const std::vector<FootContact>& contacts, int begin, int end, int pair) {
  const FootContact* left_last[2] = {nullptr, nullptr};  // last contact before, per foot
  const FootContact* first_after[2] = {nullptr, nullptr};
  for (const FootContact& c : contacts) {
    const int s = c.foot == Side::kLeft ? 0 : 1;
    if (c.last < begin && (left_last[s] == nullptr || c.last > left_last[s]->last)) {
      left_last[s] = &c;
    }
    if (c.first >= end && (first_after[s] == nullptr || c.first < first_after[s]->first)) {
      first_after[s] = &c;
    }
  }
  int takeoff = -1, landing = -1;
  for (int s = 0; s < 2; ++s) {
    if (left_last[s] != nullptr && left_last[s]->last == begin - 1) takeoff = s;
    if (first_after[s] != nullptr && first_after[s]->first == end) landing = s;
  }
  if (takeoff < 0 || landing < 0 || takeoff == landing) return false;
  const FootContact* other_before = left_last[1 - takeoff];
  const FootContact* other_after = first_after[1 - landing];
  const bool two_footed_takeoff = other_before != nullptr && other_before->last >= begin - 1 - pair;
  const bool two_footed_landing = other_after != nullptr && other_after->first <= end + pair;
  return !two_footed_takeoff && !two_footed_landing;
}

// How the feet pass from one step to the next: through a flight (no foot down for at least
// min_flight frames) as in running, or through double support (both feet down) as in walking.
struct Support {
  int flights = 0, doubles = 0;  // transitions of each kind
};

// The transition from the onset at frame a to the next onset at frame b.
void AddTransition(const std::vector<uint8_t>& feet_down, int a, int b, int min_flight,
                   Support& s) {
  int longest = 0, run = 0;
  bool both = false;
  for (int f = a; f < b; ++f) {
    run = feet_down[f] == 0 ? run + 1 : 0;
    longest = std::max(longest, run);
    both = both || feet_down[f] >= 2;
  }
  if (longest >= min_flight) {
    ++s.flights;
  } else if (both) {
    ++s.doubles;
  }
}

// Run when flights outnumber double supports, walk when the reverse, `tie` otherwise (a
// transition with a one-frame gap and no overlap is neither).
GaitClass Decide(const Support& s, GaitClass tie) {
  if (s.flights != s.doubles) return s.flights > s.doubles ? GaitClass::kRun : GaitClass::kWalk;
  return tie;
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

Status AnalyzeTracks(const GaitTracks& t, const AnalysisOptions& o, ClipAnalysis* out) {
  MOTIONKB_RETURN_IF_ERROR(CheckTracks(t));
  const int n = t.frame_count;
  const double fps = t.fps;
  const float leg = t.leg_length;
  ResetAnalysis(out, n, fps);
  out->feet = FeetSource::kNames;  // the caller says where the feet came from
  out->leg_length = leg;

  // Planted heights: the low percentile of each point's height, shared by both sides.
  std::vector<float> scratch(n);
  auto low = [&](std::span<const glm::vec3> track) {
    for (int f = 0; f < n; ++f) scratch[f] = track[f].y;
    return Percentile(scratch, 0.05);
  };
  const float ankle_planted = std::min(low(t.left_foot), low(t.right_foot));
  const bool toes = !t.left_toe.empty() && !t.right_toe.empty();
  const float toe_planted = toes ? std::min(low(t.left_toe), low(t.right_toe)) : ankle_planted;
  out->ground_height = std::min(ankle_planted, toe_planted);

  // Contacts per foot, then all of them by first frame (left first on ties).
  std::vector<uint8_t> left_down, right_down;
  {
    FootPoint points[2] = {{t.left_foot, ankle_planted}, {t.left_toe, toe_planted}};
    FindContacts(Side::kLeft, points, toes ? 2 : 1, fps, o, leg, t.left_foot, left_down,
                 out->contacts);
    points[0] = {t.right_foot, ankle_planted};
    points[1] = {t.right_toe, toe_planted};
    FindContacts(Side::kRight, points, toes ? 2 : 1, fps, o, leg, t.right_foot, right_down,
                 out->contacts);
  }
  std::vector<FootContact>& contacts = out->contacts;
  std::stable_sort(contacts.begin(), contacts.end(),
                   [](const FootContact& a, const FootContact& b) { return a.first < b.first; });
  // Dropped short contacts must not count as ground contact below.
  std::vector<uint8_t> down(n, 0), feet_down(n, 0);  // any foot down; how many feet down
  for (const FootContact& c : contacts) {
    for (int f = c.first; f <= c.last; ++f) {
      down[f] = 1;
      ++feet_down[f];
    }
  }

  // Steps: landings away from where the foot last stood.
  const float min_step = o.min_step_length * leg;
  float last_x[2], last_z[2];  // where each foot last stood (at first: frame 0)
  for (int s = 0; s < 2; ++s) {
    const std::span<const glm::vec3> ankle = s == 0 ? t.left_foot : t.right_foot;
    last_x[s] = ankle[0].x;
    last_z[s] = ankle[0].z;
  }
  std::vector<int> steps;  // indices into contacts
  for (size_t i = 0; i < contacts.size(); ++i) {
    FootContact& c = contacts[i];
    const int s = c.foot == Side::kLeft ? 0 : 1;
    // A contact at frame 0 is the stance the clip starts in, not a step.
    c.step = c.first > 0 && FloorDistance(c.x, c.z, last_x[s], last_z[s]) >= min_step;
    last_x[s] = c.x;
    last_z[s] = c.z;
    if (c.step) steps.push_back(static_cast<int>(i));
  }
  out->step_count = static_cast<int>(steps.size());

  // Flights between contacts, and the pelvis's standing height for jumps.
  const int min_flight = FramesFor(o.min_flight_seconds, fps);
  const int min_jump = FramesFor(o.min_jump_seconds, fps);
  std::vector<float> standing;
  for (int f = 0; f < n; ++f) {
    if (down[f]) standing.push_back(t.pelvis[f].y);
  }
  const float standing_height = Percentile(standing, 0.5);
  bool jumped = false;
  int longest = 0;
  if (!contacts.empty()) {
    int first_down = n, last_down = -1;
    for (const FootContact& c : contacts) {
      first_down = std::min(first_down, c.first);
      last_down = std::max(last_down, c.last);
    }
    for (int f = first_down; f <= last_down;) {
      if (down[f]) {
        ++f;
        continue;
      }
      int end = f;
      float top = t.pelvis[f].y;
      while (end <= last_down && !down[end]) top = std::max(top, t.pelvis[end++].y);
      const int length = end - f;
      longest = std::max(longest, length);
      if (length >= min_jump && top - standing_height >= o.min_jump_rise * leg &&
          !Alternates(contacts, f, end, FramesFor(o.jump_pair_seconds, fps))) {
        jumped = true;
      }
      f = end;
    }
  }
  out->max_flight_seconds = static_cast<float>(longest / fps);

  // Gait class from the contact pattern.
  if (jumped) {
    out->gait = GaitClass::kJump;
  } else if (steps.empty()) {
    out->gait = GaitClass::kStationary;
  } else if (steps.size() == 1) {
    // One step: a flight just before it makes it a running step.
    const int onset = contacts[steps[0]].first;
    int before = onset - 1;
    while (before >= 0 && !down[before]) --before;
    out->gait =
        before >= 0 && onset - 1 - before >= min_flight ? GaitClass::kRun : GaitClass::kWalk;
  } else {
    Support support;
    for (size_t i = 0; i + 1 < steps.size(); ++i) {
      AddTransition(feet_down, contacts[steps[i]].first, contacts[steps[i + 1]].first, min_flight,
                    support);
    }
    out->gait = Decide(support, GaitClass::kWalk);
  }

  // Facing headings (raw, unwrapped).
  std::vector<double> facing;
  FacingHeadings(t.left_hip, t.right_hip, facing);

  // Gait cycles of the foot with more steps (ties: the earlier first step, then left).
  int count[2] = {0, 0}, first_step[2] = {n, n};
  for (int i : steps) {
    const int s = contacts[i].foot == Side::kLeft ? 0 : 1;
    ++count[s];
    first_step[s] = std::min(first_step[s], contacts[i].first);
  }
  const int ref =
      count[1] > count[0] || (count[1] == count[0] && first_step[1] < first_step[0]) ? 1 : 0;
  const Side ref_side = ref == 0 ? Side::kLeft : Side::kRight;
  std::vector<float> strides, intervals;
  {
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
  }
  std::vector<int> cycle_lengths;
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
    if (f.speed >= o.min_travel_speed * leg) {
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
    // Its own transitions decide; when they do not, the clip's class does.
    Support support;
    int previous = cycle.first;
    for (int k : steps) {
      if (contacts[k].first <= cycle.first || contacts[k].first > cycle.last) continue;
      AddTransition(feet_down, previous, contacts[k].first, min_flight, support);
      previous = contacts[k].first;
    }
    const GaitClass clip_gait = out->gait == GaitClass::kRun ? GaitClass::kRun : GaitClass::kWalk;
    cycle.gait = Decide(support, clip_gait);
    cycle_lengths.push_back(cycle.last - cycle.first);
    out->cycles.push_back(cycle);
  }

  // Clip facts.
  int facing_window = FramesFor(o.trajectory_window_seconds, fps);
  if (!cycle_lengths.empty()) {
    std::vector<float> lengths(cycle_lengths.begin(), cycle_lengths.end());
    facing_window = std::max(1, static_cast<int>(std::lround(Median(lengths))));
  }
  ClipTrajectory(t.pelvis, &facing, fps, o, leg, facing_window, out);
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
  return Status::Ok();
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
