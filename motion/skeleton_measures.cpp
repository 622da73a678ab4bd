#include "motion/skeleton_measures.h"

#include <algorithm>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <limits>
#include <vector>

namespace motionkb {
namespace {

// Rest length of the chain from `foot` up to (not including) `pelvis`; 0 when the foot is
// not below the pelvis.
double ChainLength(const Skeleton& skeleton, int foot, int pelvis) {
  double length = 0.0;
  for (int j = foot; j != pelvis; j = skeleton.joints[j].parent) {
    if (j <= 0) return 0.0;
    length += glm::length(skeleton.joints[j].offset);
  }
  return length;
}

}  // namespace

double RestLegLength(const Skeleton& skeleton, const SkeletonFeet& feet) {
  if (!feet.found()) return 0.0;
  return 0.5 * (ChainLength(skeleton, feet.left.foot, feet.pelvis) +
                ChainLength(skeleton, feet.right.foot, feet.pelvis));
}

double RestHeight(const Skeleton& skeleton, int top) {
  const size_t n = skeleton.joints.size();
  if (top < 0 || static_cast<size_t>(top) >= n) return 0.0;
  std::vector<glm::vec3> at(n);
  std::vector<bool> below(n, false);
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  auto include = [&](const glm::vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  };
  for (size_t j = 0; j < n; ++j) {
    const int parent = skeleton.joints[j].parent;
    at[j] = (parent >= 0 ? at[parent] : glm::vec3(0.0f)) + skeleton.joints[j].offset;
    below[j] = static_cast<int>(j) == top || (parent >= 0 && below[parent]);
    if (below[j]) include(at[j]);
  }
  for (const EndSite& site : skeleton.end_sites) {
    if (below[site.parent]) include(at[site.parent] + site.offset);
  }
  const glm::vec3 extent = hi - lo;
  return std::max({extent.x, extent.y, extent.z});
}

double LegLengthRatio(const Skeleton& from, const Skeleton& to) {
  const SkeletonFeet feet = DetectFeet(from);
  double a = RestLegLength(from, feet);
  double b = RestLegLength(to, feet);
  if (!(a > 0.0) || !(b > 0.0)) {
    a = RestHeight(from);
    b = RestHeight(to);
  }
  return a > 0.0 && b > 0.0 ? b / a : 1.0;
}

}  // namespace motionkb
