// The walked path's geometry (query/path_curve.h): corners rounded by arcs within the cut
// bounds, arc length and heading continuous along it, stops not rounded, bad paths refused.
#include "query/path_curve.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace motionkb {
namespace {

constexpr double kPi = std::numbers::pi;

PathCurveRequest Request(std::vector<glm::dvec2> points) {
  PathCurveRequest r;
  r.points = std::move(points);
  r.stops.assign(r.points.size(), false);
  r.timed.assign(r.points.size(), false);
  return r;
}

// The smallest distance of the curve (sampled every cm) from a point.
double Closest(const PathCurve& curve, glm::dvec2 p) {
  double best = 1e300;
  for (double s = 0.0; s <= curve.length(); s += 0.01)
    best = std::min(best, glm::length(curve.At(s) - p));
  return best;
}

TEST(PathCurve, RightAngleCornerIsCutByAtMostThirtyCentimetres) {
  auto curve = BuildPathCurve(Request({{0, 0}, {0, 5}, {5, 5}}));
  ASSERT_TRUE(curve.ok()) << curve.status().ToString();
  EXPECT_NEAR(Closest(*curve, {0, 5}), kMaxCornerCut, 1e-3);
  // Shorter than the polyline by the arc's shortcut, starts and ends on the points.
  EXPECT_LT(curve->length(), 10.0);
  EXPECT_GT(curve->length(), 9.5);
  EXPECT_NEAR(glm::length(curve->At(0.0) - glm::dvec2(0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(curve->At(curve->length()) - glm::dvec2(5, 5)), 0.0, 1e-9);
  // Heading 0 (+Z) then pi/2 (+X: a right turn is negative... +X from +Z is atan2(1, 0)).
  EXPECT_NEAR(curve->HeadingAt(1.0), 0.0, 1e-12);
  EXPECT_NEAR(curve->HeadingAt(curve->length() - 1.0), kPi / 2.0, 1e-9);
  // Continuous position and heading: no step larger than the sampling.
  for (double s = 0.01; s <= curve->length(); s += 0.01) {
    EXPECT_LE(glm::length(curve->At(s) - curve->At(s - 0.01)), 0.0100001);
    EXPECT_LE(std::abs(curve->HeadingAt(s) - curve->HeadingAt(s - 0.01)), 0.02);
  }
  // The corner's arc length is the arc's middle, the closest point to the corner.
  EXPECT_NEAR(glm::length(curve->At(curve->vertex_s[1]) - glm::dvec2(0, 5)), kMaxCornerCut, 1e-6);
}

TEST(PathCurve, GentleAndTimedCornersAreCutLess) {
  // 20 degrees: counted by the deviation measure, cut by at most 5 cm.
  const double a = 20.0 * kPi / 180.0;
  auto gentle = BuildPathCurve(Request({{0, 0}, {0, 5}, {5 * std::sin(a), 5 + 5 * std::cos(a)}}));
  ASSERT_TRUE(gentle.ok());
  EXPECT_NEAR(Closest(*gentle, {0, 5}), kMaxGentleCornerCut, 1e-3);
  PathCurveRequest timed = Request({{0, 0}, {0, 5}, {5, 5}});
  timed.timed[1] = true;
  auto cut = BuildPathCurve(timed);
  ASSERT_TRUE(cut.ok());
  EXPECT_NEAR(Closest(*cut, {0, 5}), kMaxTimedCornerCut, 1e-3);
}

TEST(PathCurve, StopsAreNotRoundedAndShortStretchesLimitTheArc) {
  PathCurveRequest stop = Request({{0, 0}, {0, 5}, {5, 5}});
  stop.stops[1] = true;
  auto curve = BuildPathCurve(stop);
  ASSERT_TRUE(curve.ok());
  EXPECT_NEAR(curve->length(), 10.0, 1e-9);
  EXPECT_NEAR(Closest(*curve, {0, 5}), 0.0, 1e-9);
  // A 0.4 m stretch: the arcs use at most half of it.
  auto tight = BuildPathCurve(Request({{0, 0}, {0, 3}, {0.4, 3}, {0.4, 6}}));
  ASSERT_TRUE(tight.ok());
  for (const PathCurve::Piece& p : tight->pieces) EXPECT_GE(p.length, -1e-12);
  EXPECT_NEAR(glm::length(tight->At(tight->length()) - glm::dvec2(0.4, 6)), 0.0, 1e-9);
}

TEST(PathCurve, ExtensionGoesOnStraightAndBadPathsAreRefused) {
  PathCurveRequest r = Request({{0, 0}, {0, 2}});
  r.extend = 1.0;
  auto curve = BuildPathCurve(r);
  ASSERT_TRUE(curve.ok());
  EXPECT_NEAR(curve->length(), 3.0, 1e-12);
  EXPECT_NEAR(curve->vertex_s[1], 2.0, 1e-12);
  EXPECT_NEAR(curve->At(2.5).y, 2.5, 1e-12);
  EXPECT_EQ(BuildPathCurve(Request({{0, 0}})).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildPathCurve(Request({{0, 0}, {0, 0}})).status().code(),
            StatusCode::kInvalidArgument);
  PathCurveRequest sizes = Request({{0, 0}, {0, 1}});
  sizes.stops.pop_back();
  EXPECT_EQ(BuildPathCurve(sizes).status().code(), StatusCode::kInvalidArgument);
}

TEST(PathCurve, HeadingDifferenceWraps) {
  EXPECT_NEAR(HeadingDifference(0.1, -0.1), -0.2, 1e-12);
  EXPECT_NEAR(HeadingDifference(3.0, -3.0), 2 * kPi - 6.0, 1e-12);
  EXPECT_NEAR(HeadingDifference(-3.0, 3.0), 6.0 - 2 * kPi, 1e-12);
}

}  // namespace
}  // namespace motionkb
