// clip_variants.h's BvhText, apart from the variants themselves: it needs the BVH writer
// (exporters/), which the motion and query unit tests do not link (motionkb_test_variants has
// both; motionkb_test_variants_motion only the variants).
#include <gtest/gtest.h>

#include <string>

#include "exporters/bvh_writer.h"
#include "tests/support/clip_variants.h"

namespace motionkb::testing {

std::string BvhText(const Skeleton& skeleton, const Clip& clip, double metres_per_unit) {
  std::string text;
  const Status written =
      WriteBvh(skeleton, clip, {.scale = static_cast<float>(metres_per_unit)}, text);
  EXPECT_TRUE(written.ok()) << written.ToString();
  return text;
}

}  // namespace motionkb::testing
