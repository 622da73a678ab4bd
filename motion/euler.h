#pragma once
// Euler angle conventions shared by the BVH and CSV formats and by joint limits.
//
// An order names the axes as they are listed, e.g. ZXY means R = Rz(a0) * Rx(a1) * Ry(a2):
// the rotation matrix is the product of the per-axis rotations in listed order (BVH's rule).
// Angles are in radians.

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string_view>

namespace motionkb {

enum class EulerOrder { kXYZ, kXZY, kYXZ, kYZX, kZXY, kZYX };

// "ZXY" for kZXY.
std::string_view EulerOrderName(EulerOrder order);
// Parses "ZXY" (case-insensitive); nullopt for anything else.
std::optional<EulerOrder> ParseEulerOrder(std::string_view name);
// Axis index (0 = X, 1 = Y, 2 = Z) of the i-th listed axis of `order`.
int EulerAxis(EulerOrder order, int i);

// Rotation for angles given in listed order: angles[i] is about axis EulerAxis(order, i).
glm::quat QuatFromEuler(EulerOrder order, const glm::vec3& angles);
// The inverse of QuatFromEuler: angles in listed order, the middle one in [-pi/2, pi/2].
glm::vec3 EulerFromQuat(EulerOrder order, const glm::quat& q);

}  // namespace motionkb
