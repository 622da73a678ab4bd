#include "motion/foot_contacts.h"

#include <glm/geometric.hpp>

namespace motionkb {
namespace {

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

}  // namespace

// Frames a duration covers at fps, at least 1.
int FramesFor(double seconds, double fps) {
  return std::max(1, static_cast<int>(std::ceil(seconds * fps - 1e-6)));
}

// The value at fraction p of the sorted values (nearest rank below); values is scratch.
float Percentile(std::vector<float>& values, double p) {
  if (values.empty()) return kNoFact;
  const size_t k = static_cast<size_t>(p * static_cast<double>(values.size() - 1));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

PlantedHeights FindPlantedHeights(const GaitTracks& t) {
  const int n = t.frame_count;
  std::vector<float> scratch(n);
  auto low = [&](std::span<const glm::vec3> track) {
    for (int f = 0; f < n; ++f) scratch[f] = track[f].y;
    return Percentile(scratch, 0.05);
  };
  PlantedHeights planted;
  planted.ankle = std::min(low(t.left_foot), low(t.right_foot));
  planted.toes = !t.left_toe.empty() && !t.right_toe.empty();
  planted.toe = planted.toes ? std::min(low(t.left_toe), low(t.right_toe)) : planted.ankle;
  return planted;
}

void FindFootContacts(const GaitTracks& t, const AnalysisOptions& o, const PlantedHeights& planted,
                      std::vector<FootContact>& contacts, FootSupport& support) {
  const int n = t.frame_count;
  const double fps = t.fps;
  const float leg = t.leg_length;
  const int points = planted.toes ? 2 : 1;
  contacts.clear();
  std::vector<uint8_t> state;  // one foot's frames in contact, scratch
  FootPoint left[2] = {{t.left_foot, planted.ankle}, {t.left_toe, planted.toe}};
  FindContacts(Side::kLeft, left, points, fps, o, leg, t.left_foot, state, contacts);
  FootPoint right[2] = {{t.right_foot, planted.ankle}, {t.right_toe, planted.toe}};
  FindContacts(Side::kRight, right, points, fps, o, leg, t.right_foot, state, contacts);
  std::stable_sort(contacts.begin(), contacts.end(),
                   [](const FootContact& a, const FootContact& b) { return a.first < b.first; });
  support.down.assign(n, 0);
  support.feet_down.assign(n, 0);
  for (const FootContact& c : contacts) {
    for (int f = c.first; f <= c.last; ++f) {
      support.down[f] = 1;
      ++support.feet_down[f];
    }
  }
}

std::vector<int> MarkSteps(const GaitTracks& t, const AnalysisOptions& o,
                           std::vector<FootContact>& contacts) {
  const float min_step = o.min_step_length * t.leg_length;
  float last_x[2], last_z[2];  // where each foot last stood (at first: frame 0)
  for (int s = 0; s < 2; ++s) {
    const std::span<const glm::vec3> ankle = s == 0 ? t.left_foot : t.right_foot;
    last_x[s] = ankle[0].x;
    last_z[s] = ankle[0].z;
  }
  std::vector<int> steps;
  for (size_t i = 0; i < contacts.size(); ++i) {
    FootContact& c = contacts[i];
    const int s = c.foot == Side::kLeft ? 0 : 1;
    c.step = c.first > 0 && FloorDistance(c.x, c.z, last_x[s], last_z[s]) >= min_step;
    last_x[s] = c.x;
    last_z[s] = c.z;
    if (c.step) steps.push_back(static_cast<int>(i));
  }
  return steps;
}

Flights FindFlights(const GaitTracks& t, const AnalysisOptions& o,
                    const std::vector<FootContact>& contacts, const std::vector<uint8_t>& down) {
  const int n = t.frame_count;
  const double fps = t.fps;
  const int min_jump = FramesFor(o.min_jump_seconds, fps);
  std::vector<float> standing;
  for (int f = 0; f < n; ++f) {
    if (down[f]) standing.push_back(t.pelvis[f].y);
  }
  const float standing_height = Percentile(standing, 0.5);
  Flights flights;
  if (contacts.empty()) return flights;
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
    flights.longest_frames = std::max(flights.longest_frames, length);
    if (length >= min_jump && top - standing_height >= o.min_jump_rise * t.leg_length &&
        !Alternates(contacts, f, end, FramesFor(o.jump_pair_seconds, fps))) {
      flights.jumped = true;
    }
    f = end;
  }
  return flights;
}

GaitClass GaitOfPassages(const std::vector<uint8_t>& feet_down, std::span<const int> onsets,
                         int min_flight, GaitClass tie) {
  Support support;
  for (size_t i = 0; i + 1 < onsets.size(); ++i) {
    AddTransition(feet_down, onsets[i], onsets[i + 1], min_flight, support);
  }
  return Decide(support, tie);
}

GaitClass ClassifyGait(const std::vector<FootContact>& contacts, const std::vector<int>& steps,
                       const FootSupport& support, bool jumped, int min_flight) {
  if (jumped) return GaitClass::kJump;
  if (steps.empty()) return GaitClass::kStationary;
  if (steps.size() == 1) {
    // One step: a flight just before it makes it a running step.
    const int onset = contacts[steps[0]].first;
    int before = onset - 1;
    while (before >= 0 && !support.down[before]) --before;
    return before >= 0 && onset - 1 - before >= min_flight ? GaitClass::kRun : GaitClass::kWalk;
  }
  std::vector<int> onsets;
  onsets.reserve(steps.size());
  for (int i : steps) onsets.push_back(contacts[i].first);
  return GaitOfPassages(support.feet_down, onsets, min_flight, GaitClass::kWalk);
}

}  // namespace motionkb
