#include "query/phase.h"

#include <algorithm>
#include <cmath>

namespace motionkb {
namespace {

// The smallest value above `previous` whose fractional part is `fraction` (0 or 0.5).
double NextPhase(double previous, double fraction) {
  double phase = std::floor(previous) + fraction;
  while (phase <= previous + 1e-9) phase += 1.0;
  return phase;
}

// Linear interpolation of y at x over the increasing pairs (x0, y0) .. (x1, y1).
double Lerp(double x, double x0, double y0, double x1, double y1) {
  return y0 + (x - x0) * (y1 - y0) / (x1 - x0);
}

}  // namespace

Result<PhaseTimeline> PhaseTimeline::FromContacts(std::span<const FootContact> contacts) {
  std::vector<const FootContact*> onsets;
  for (const FootContact& c : contacts) {
    if (c.step && c.first > 0) onsets.push_back(&c);
  }
  std::stable_sort(onsets.begin(), onsets.end(),
                   [](const FootContact* a, const FootContact* b) { return a->first < b->first; });
  PhaseTimeline timeline;
  double previous = 0.0;
  for (const FootContact* c : onsets) {
    const double fraction = c->foot == Side::kLeft ? 0.0 : 0.5;
    if (!timeline.events_.empty() && c->first <= timeline.events_.back().frame) continue;
    const double phase = timeline.events_.empty() ? fraction : NextPhase(previous, fraction);
    timeline.events_.push_back({static_cast<double>(c->first), phase});
    previous = phase;
  }
  if (timeline.events_.size() < 2) {
    return Status::InvalidArgument("the contact timeline has " +
                                   std::to_string(timeline.events_.size()) +
                                   " step onset(s); a phase needs at least two");
  }
  return timeline;
}

double PhaseTimeline::PhaseAt(double frame) const {
  const auto& e = events_;
  size_t k = 0;
  if (frame >= e.back().frame) {
    k = e.size() - 2;
  } else if (frame > e.front().frame) {
    k = static_cast<size_t>(
            std::upper_bound(e.begin(), e.end(), frame,
                             [](double f, const PhaseEvent& ev) { return f < ev.frame; }) -
            e.begin()) -
        1;
  }
  return Lerp(frame, e[k].frame, e[k].phase, e[k + 1].frame, e[k + 1].phase);
}

double PhaseTimeline::FrameAt(double phase) const {
  const auto& e = events_;
  size_t k = 0;
  if (phase >= e.back().phase) {
    k = e.size() - 2;
  } else if (phase > e.front().phase) {
    k = static_cast<size_t>(
            std::upper_bound(e.begin(), e.end(), phase,
                             [](double p, const PhaseEvent& ev) { return p < ev.phase; }) -
            e.begin()) -
        1;
  }
  return Lerp(phase, e[k].phase, e[k].frame, e[k + 1].phase, e[k + 1].frame);
}

Result<double> CyclePhaseStart(const PhaseTimeline& timeline, const GaitCycle& cycle) {
  const double start = timeline.PhaseAt(cycle.first);
  const double end = timeline.PhaseAt(cycle.last);
  const double fraction = cycle.foot == Side::kLeft ? 0.0 : 0.5;
  const double whole = start - fraction;
  if (std::abs(whole - std::round(whole)) > 1e-6 || std::abs(end - start - 1.0) > 1e-6) {
    return Status::InvalidArgument("gait cycle " + std::to_string(cycle.first) + "-" +
                                   std::to_string(cycle.last) +
                                   " does not span one phase unit between onsets (phase " +
                                   std::to_string(start) + " to " + std::to_string(end) + ")");
  }
  return start;
}

double CycleFrameAt(const PhaseTimeline& timeline, double start, double u, double* s) {
  double within = u - start;
  within -= std::floor(within);  // [0, 1)
  if (s != nullptr) *s = within;
  return timeline.FrameAt(start + within);
}

}  // namespace motionkb
