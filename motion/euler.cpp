#include "motion/euler.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <glm/gtc/matrix_access.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

namespace motionkb {
namespace {

constexpr std::array<std::string_view, 6> kNames = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
constexpr std::array<std::array<int, 3>, 6> kAxes = {
    {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};

glm::quat AxisRotation(int axis, float angle) {
  const float s = std::sin(angle * 0.5f);
  const float c = std::cos(angle * 0.5f);
  glm::quat q(c, 0.0f, 0.0f, 0.0f);
  q[axis] = s;  // glm::quat indexes x, y, z, w
  return q;
}

}  // namespace

std::string_view EulerOrderName(EulerOrder order) { return kNames[static_cast<int>(order)]; }

std::optional<EulerOrder> ParseEulerOrder(std::string_view name) {
  if (name.size() != 3) return std::nullopt;
  for (size_t i = 0; i < kNames.size(); ++i) {
    bool same = true;
    for (size_t k = 0; k < 3; ++k) {
      same = same && std::toupper(static_cast<unsigned char>(name[k])) == kNames[i][k];
    }
    if (same) return static_cast<EulerOrder>(i);
  }
  return std::nullopt;
}

int EulerAxis(EulerOrder order, int i) { return kAxes[static_cast<int>(order)][i]; }

glm::quat QuatFromEuler(EulerOrder order, const glm::vec3& angles) {
  const auto& axes = kAxes[static_cast<int>(order)];
  return AxisRotation(axes[0], angles[0]) * AxisRotation(axes[1], angles[1]) *
         AxisRotation(axes[2], angles[2]);
}

glm::vec3 EulerFromQuat(EulerOrder order, const glm::quat& q) {
  // R = R_i(a) R_j(b) R_k(c) with (i, j, k) a permutation of (0, 1, 2). The element
  // R[i][k] (row i, column k) is sign * sin(b), where sign = +1 for an even permutation; the
  // other angles follow from row i and column k (Shoemake's method). Double precision and
  // atan2 for b keep angles near gimbal lock accurate to well under 1e-6 rad.
  const auto& axes = kAxes[static_cast<int>(order)];
  const int i = axes[0], j = axes[1], k = axes[2];
  const double sign = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const glm::dmat3 m = glm::mat3_cast(glm::normalize(glm::dquat(q)));
  auto at = [&m](int row, int col) { return m[col][row]; };  // glm is column-major
  const double sb = sign * at(i, k);
  const double cb = std::sqrt(at(i, i) * at(i, i) + at(i, j) * at(i, j));
  double a, b, c;
  b = std::atan2(sb, cb);
  if (cb > 1e-9) {
    a = std::atan2(-sign * at(j, k), at(k, k));
    c = std::atan2(-sign * at(i, j), at(i, i));
  } else {
    // Gimbal lock: only a + c (or a - c) is defined; put it all in a.
    c = 0.0;
    a = std::atan2(sign * at(k, j), at(j, j));
  }
  return {static_cast<float>(a), static_cast<float>(b), static_cast<float>(c)};
}

}  // namespace motionkb
