#pragma once
// A character's drawn path as it is walked (docs/scene.md, "How a plan is baked"): the
// polyline of its points with every corner where it does not stop rounded by a circular arc,
// parametrised by arc length. The arc's radius is the largest that keeps the corner cut (the
// distance from the drawn corner to the arc) within a bound and the arc's tangent points within
// half of each neighbouring stretch, so a dense polyline (a drawn curve) becomes a smooth curve
// and a sharp corner a tight turn. Corners where the character stops are not rounded: it turns
// standing there. Pure geometry, deterministic.

#include <glm/vec2.hpp>
#include <vector>

#include "base/status.h"

namespace motionkb {

// Corner cut bounds, m: the issue allows 0.3 m at a sharp corner; a corner gentler than 30 deg
// counts in the deviation measure (docs/scene.md) and is cut by at most 5 cm; a timed
// waypoint's closest approach is judged at 0.15 m, so its corner is cut by at most 0.1 m.
inline constexpr double kMaxCornerCut = 0.3;
inline constexpr double kMaxGentleCornerCut = 0.05;
inline constexpr double kMaxTimedCornerCut = 0.1;
inline constexpr double kGentleCornerRad = 0.5235987755982988;  // 30 deg
// A corner turning back further than this is not rounded (the path goes through the point).
inline constexpr double kReversalRad = 3.12413936106985;  // 179 deg

struct PathCurve {
  // One piece: a straight line (turn == 0) or an arc turning `turn` rad (positive left) over
  // `length`, starting at `start` heading `heading` (atan2(x, z)).
  struct Piece {
    glm::dvec2 start{0.0};
    double heading = 0.0;
    double length = 0.0;
    double turn = 0.0;
    double s0 = 0.0;  // arc length at the piece's start
  };
  std::vector<Piece> pieces;
  std::vector<double> vertex_s;  // per point: the arc length nearest it (arc midpoints at corners)

  double length() const { return pieces.empty() ? 0.0 : pieces.back().s0 + pieces.back().length; }
  // Position and heading at arc length s, clamped to [0, length()] (before 0 and after the end the
  // line goes on straight, so a motion that overshoots stays on the path's extension).
  glm::dvec2 At(double s) const;
  double HeadingAt(double s) const;
};

struct PathCurveRequest {
  std::vector<glm::dvec2> points;  // start, then each stretch's `to`; consecutive points differ
  std::vector<bool> stops;         // per point: the character comes to rest there (not rounded)
  std::vector<bool> timed;         // per point: an arrival time is asked (cut <= 0.1 m)
  double extend = 0.0;             // m of straight line added after the last point
};

// kInvalidArgument when fewer than two points, sizes differ, or two consecutive points coincide.
Result<PathCurve> BuildPathCurve(const PathCurveRequest& request);

// The signed difference b - a of two headings, wrapped into (-pi, pi].
double HeadingDifference(double a, double b);

}  // namespace motionkb
