// The query jobs' checks on real motion capture, the Bandai takes (MOTIONKB_MOCAP_DIR; skipped
// when absent): a transition's foot skate per contact and over the transition, and a retimed
// walk's path and feet. The same checks run on synthetic gaits in the query unit tests
// (tests/unit/query/transition_test.cpp, retime_test.cpp, motion_quality_test.cpp); here
// because they need the BVH reader. The checks themselves: tests/support/query_checks.h.

#include <gtest/gtest.h>

#include <string>
#include <utility>

#include "importers/bvh_reader.h"
#include "tests/support/query_checks.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using testing::ExpectPerContactSkateBound;
using testing::ExpectRetimedWell;
using testing::ExpectTransitionSkateBound;

TEST(TransitionPlantingTest, BandaiWalksAndRunsStayWithinTheirSkatePerContact) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  BvhReader reader;
  auto load = [&](const std::string& name) {
    auto motion = reader.ReadFile((dir / ("dataset-1_" + name + ".bvh")).string());
    EXPECT_TRUE(motion.ok()) << motion.status().ToString();
    return std::move(motion).value();
  };
  const std::pair<const char*, const char*> pairs[] = {
      {"walk_normal_001", "walk_happy_001"}, {"walk_active_001", "walk_tired_001"},
      {"walk_normal_001", "run_happy_001"},  {"walk_angry_001", "run_angry_001"},
      {"run_happy_001", "walk_normal_001"},  {"run_sad_001", "walk_sad_001"},
  };
  for (const auto& [from, to] : pairs) {
    const ImportedMotion a = load(from), b = load(to);
    ASSERT_TRUE(a.skeleton.SameStructure(b.skeleton, 1e-3f)) << from << " " << to;
    ExpectPerContactSkateBound(a.skeleton, a.clip, b.clip,
                               std::string("bandai ") + from + "->" + to);
  }
}

TEST(RetimeTest, BandaiWalkSlowerKeepsPathAndFeet) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  BvhReader reader;
  auto motion = reader.ReadFile((dir / "dataset-1_walk_active_001.bvh").string());
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  // Captured feet slide a little already; the retimed walk may not slide more, by the ankle or
  // by the planted point.
  ExpectRetimedWell(motion->skeleton, motion->clip, 1.5, 0.0, "bandai walk_active_001 x1.5");
}

TEST(TransitionSkateTest, BandaiWalksAndRuns) {
  MOTIONKB_REQUIRE_BANDAI(dir);
  BvhReader reader;
  auto load = [&](const std::string& name) {
    auto motion = reader.ReadFile((dir / ("dataset-1_" + name + "_001.bvh")).string());
    EXPECT_TRUE(motion.ok()) << motion.status().ToString();
    return std::move(motion).value();
  };
  const ImportedMotion walk = load("walk_normal");
  const ImportedMotion walk_happy = load("walk_happy");
  const ImportedMotion run = load("run_happy");
  ASSERT_TRUE(walk.skeleton.SameStructure(run.skeleton, 1e-3f));
  ASSERT_TRUE(walk.skeleton.SameStructure(walk_happy.skeleton, 1e-3f));
  ExpectTransitionSkateBound(walk.skeleton, walk.clip, walk_happy.clip,
                             "bandai walk_normal->walk_happy");
  ExpectTransitionSkateBound(walk.skeleton, walk.clip, run.clip, "bandai walk_normal->run_happy");
  ExpectTransitionSkateBound(walk.skeleton, run.clip, walk.clip, "bandai run_happy->walk_normal");
}

}  // namespace
}  // namespace motionkb
