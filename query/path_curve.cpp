#include "query/path_curve.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace motionkb {
namespace {

double HeadingOf(const glm::dvec2& d) { return std::atan2(d.x, d.y); }
glm::dvec2 Direction(double heading) { return {std::sin(heading), std::cos(heading)}; }

// Where a piece is after `u` metres of it: a line, or an arc of constant curvature (the heading
// grows linearly; the position is its exact integral).
glm::dvec2 PieceAt(const PathCurve::Piece& p, double u) {
  if (p.turn == 0.0 || p.length <= 0.0) return p.start + Direction(p.heading) * u;
  const double k = p.turn / p.length;
  const double h = p.heading + k * u;
  return p.start +
         glm::dvec2(std::cos(p.heading) - std::cos(h), std::sin(h) - std::sin(p.heading)) / k;
}

}  // namespace

double HeadingDifference(double a, double b) {
  double d = std::fmod(b - a, 2.0 * std::numbers::pi);
  if (d <= -std::numbers::pi) d += 2.0 * std::numbers::pi;
  if (d > std::numbers::pi) d -= 2.0 * std::numbers::pi;
  return d;
}

glm::dvec2 PathCurve::At(double s) const {
  if (pieces.empty()) return glm::dvec2(0.0);
  if (s <= 0.0) return pieces.front().start + Direction(pieces.front().heading) * s;
  auto it = std::upper_bound(pieces.begin(), pieces.end(), s,
                             [](double v, const Piece& p) { return v < p.s0; });
  const Piece& p = *(it - 1);
  if (s > p.s0 + p.length) {  // past the end: straight on
    const glm::dvec2 end = PieceAt(p, p.length);
    return end + Direction(p.heading + p.turn) * (s - p.s0 - p.length);
  }
  return PieceAt(p, s - p.s0);
}

double PathCurve::HeadingAt(double s) const {
  if (pieces.empty()) return 0.0;
  if (s <= 0.0) return pieces.front().heading;
  auto it = std::upper_bound(pieces.begin(), pieces.end(), s,
                             [](double v, const Piece& p) { return v < p.s0; });
  const Piece& p = *(it - 1);
  const double u = std::min(s - p.s0, p.length);
  return p.length > 0.0 ? p.heading + p.turn * (u / p.length) : p.heading;
}

Result<PathCurve> BuildPathCurve(const PathCurveRequest& request) {
  const std::vector<glm::dvec2>& pts = request.points;
  const size_t n = pts.size();
  if (n < 2) return Status::InvalidArgument("a path needs a start and at least one point");
  if (request.stops.size() != n || request.timed.size() != n) {
    return Status::InvalidArgument("path: stops and timed need one entry per point");
  }
  std::vector<double> len(n - 1), heading(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    const glm::dvec2 d = pts[i + 1] - pts[i];
    len[i] = std::hypot(d.x, d.y);
    if (!(len[i] > 1e-9) || !std::isfinite(len[i])) {
      return Status::InvalidArgument("path: stretch " + std::to_string(i) + " has no length");
    }
    heading[i] = HeadingOf(d);
  }
  // Per interior point: the deflection and the tangent length of its arc (0: a sharp turn
  // standing, or no turn).
  std::vector<double> deflection(n, 0.0), tangent(n, 0.0);
  for (size_t i = 1; i + 1 < n; ++i) {
    if (request.stops[i]) continue;
    const double phi = HeadingDifference(heading[i - 1], heading[i]);
    // Straight on: nothing to round. Turning back (within a degree of 180): no arc fits the cut
    // bounds with any length; the path goes through the point (query/path_motion.h warns).
    if (std::abs(phi) < 1e-9 || std::abs(phi) > kReversalRad) continue;
    deflection[i] = phi;
    const double half = std::abs(phi) / 2.0;
    const double max_cut = request.timed[i]                   ? kMaxTimedCornerCut
                           : std::abs(phi) < kGentleCornerRad ? kMaxGentleCornerCut
                                                              : kMaxCornerCut;
    // cut = r (1 / cos(phi/2) - 1), tangent = r tan(phi/2).
    const double r_cut = max_cut / (1.0 / std::cos(half) - 1.0);
    const double r_tan = 0.5 * std::min(len[i - 1], len[i]) / std::tan(half);
    tangent[i] = std::min(r_cut, r_tan) * std::tan(half);
  }
  PathCurve curve;
  curve.vertex_s.assign(n, 0.0);
  double s = 0.0;
  for (size_t i = 0; i + 1 < n; ++i) {
    const glm::dvec2 dir = Direction(heading[i]);
    const double line = len[i] - tangent[i] - tangent[i + 1];
    const bool last = i + 2 == n;
    PathCurve::Piece p{pts[i] + dir * tangent[i], heading[i], line + (last ? request.extend : 0.0),
                       0.0, s};
    curve.pieces.push_back(p);
    s += line;
    if (last) {
      curve.vertex_s[i + 1] = s;
      break;
    }
    if (tangent[i + 1] > 0.0) {
      const double r = tangent[i + 1] / std::tan(std::abs(deflection[i + 1]) / 2.0);
      const double arc = r * std::abs(deflection[i + 1]);
      curve.pieces.push_back(
          {pts[i + 1] - dir * tangent[i + 1], heading[i], arc, deflection[i + 1], s});
      curve.vertex_s[i + 1] = s + arc / 2.0;
      s += arc;
    } else {
      curve.vertex_s[i + 1] = s;
    }
  }
  return curve;
}

}  // namespace motionkb
