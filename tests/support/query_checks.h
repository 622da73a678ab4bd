#pragma once
// The query jobs' fixtures and checks that both their unit tests (tests/unit/query, on
// synthetic gaits) and the data tests (tests/integration/bandai_query_test.cpp, on Bandai takes)
// run, kept once here: a prepared gait cycle, a retime's ends, landings and foot skate, and a
// transition's foot skate against its sources'. Needs the query layer only (no file format).

#include <memory>
#include <string>

#include "motion/clip.h"
#include "motion/clip_analysis.h"
#include "motion/feet.h"
#include "motion/skeleton.h"
#include "query/locomotion_blend.h"

namespace motionkb::testing {

// A source clip, its analysis and its middle gait cycle, prepared (PrepareCycle). Held by
// pointer: the prepared cycle points into the clip, skeleton and analysis.
struct PreparedSource {
  Skeleton skeleton;
  Clip clip;
  SkeletonFeet feet;
  ClipAnalysis analysis;
  PreparedCycle cycle;
};

// Copies of skeleton and clip, analysed with the detected feet and the middle cycle prepared;
// a failure is a test failure (the cycle is then left empty).
std::unique_ptr<PreparedSource> PrepareSource(const Skeleton& skeleton, const Clip& clip);

// The clip's analysis with the detected feet and the default options.
ClipAnalysis Analyze(const Skeleton& skeleton, const Clip& clip);

// The first left step onset at or after `seconds` in the clip's analysis, or -1.
int LeftOnsetAfter(const ClipAnalysis& analysis, double seconds);
int LeftOnsetAfter(const Skeleton& skeleton, const Clip& clip, double seconds);

// Retimes to `factor` times the duration and checks ends, landing frames and foot skate: no
// more ankle travel (and planted-point travel) during contacts than the source has, plus
// `skate_per_contact` metres per contact, and no more than without re-planting.
void ExpectRetimedWell(const Skeleton& skeleton, const Clip& source, double factor,
                       double skate_per_contact, const std::string& what);

// The bound, per contact: no contact of the transition skates more than the worst
// contact of either source plus 1 cm, and the mean per contact no more than the worse source's
// mean plus 1 cm. Both methods, switching at a left onset in both clips.
void ExpectPerContactSkateBound(const Skeleton& skeleton, const Clip& a, const Clip& b,
                                const std::string& label);

// Mean skate per contact of a 0.4 s transition (both methods) vs its worst source: at most
// 1 cm more.
void ExpectTransitionSkateBound(const Skeleton& skeleton, const Clip& a, const Clip& b,
                                const char* label);

}  // namespace motionkb::testing
