// Euler angle conventions: R = R_a0 * R_a1 * R_a2 in listed order (BVH's rule).
#include "motion/euler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <numbers>
#include <random>
#include <string>

namespace motionkb {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr std::array<EulerOrder, 6> kAllOrders = {EulerOrder::kXYZ, EulerOrder::kXZY,
                                                  EulerOrder::kYXZ, EulerOrder::kYZX,
                                                  EulerOrder::kZXY, EulerOrder::kZYX};

// The unit axis for index 0 = X, 1 = Y, 2 = Z.
glm::vec3 Axis(int index) {
  glm::vec3 axis(0.0f);
  axis[index] = 1.0f;
  return axis;
}

// The axes of each order spelled out by hand (independent of EulerAxis).
glm::ivec3 ListedAxes(EulerOrder order) {
  switch (order) {
    case EulerOrder::kXYZ:
      return {0, 1, 2};
    case EulerOrder::kXZY:
      return {0, 2, 1};
    case EulerOrder::kYXZ:
      return {1, 0, 2};
    case EulerOrder::kYZX:
      return {1, 2, 0};
    case EulerOrder::kZXY:
      return {2, 0, 1};
    case EulerOrder::kZYX:
      return {2, 1, 0};
  }
  return {0, 0, 0};
}

// The reference: glm's own axis-angle rotations multiplied in listed order.
glm::quat Reference(EulerOrder order, const glm::vec3& angles) {
  const glm::ivec3 axes = ListedAxes(order);
  return glm::angleAxis(angles[0], Axis(axes[0])) * glm::angleAxis(angles[1], Axis(axes[1])) *
         glm::angleAxis(angles[2], Axis(axes[2]));
}

// Distance between the rotations two quaternions stand for (q and -q are the same rotation):
// min(|a - b|, |a + b|), about half the angle between them for small angles. Computed in
// double so that it is accurate near zero (unlike acos of the dot product).
double RotationDistance(const glm::quat& a, const glm::quat& b) {
  double minus = 0.0, plus = 0.0;
  for (int i = 0; i < 4; ++i) {
    minus += (double{a[i]} - double{b[i]}) * (double{a[i]} - double{b[i]});
    plus += (double{a[i]} + double{b[i]}) * (double{a[i]} + double{b[i]});
  }
  return std::sqrt(std::min(minus, plus));
}

std::string Describe(EulerOrder order, const glm::vec3& angles) {
  return std::string(EulerOrderName(order)) + " (" + std::to_string(angles[0]) + ", " +
         std::to_string(angles[1]) + ", " + std::to_string(angles[2]) + ")";
}

TEST(EulerTest, NamesAndAxesMatchTheOrder) {
  for (EulerOrder order : kAllOrders) {
    const glm::ivec3 axes = ListedAxes(order);
    std::string expected;
    for (int i = 0; i < 3; ++i) {
      expected += "XYZ"[axes[i]];
      EXPECT_EQ(EulerAxis(order, i), axes[i]) << expected;
    }
    EXPECT_EQ(EulerOrderName(order), expected);
  }
}

TEST(EulerTest, QuatFromEulerIsTheProductOfAxisRotationsInListedOrder) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> angle(-kPi, kPi);
  for (EulerOrder order : kAllOrders) {
    for (int trial = 0; trial < 200; ++trial) {
      const glm::vec3 angles(angle(rng), angle(rng), angle(rng));
      EXPECT_LT(RotationDistance(QuatFromEuler(order, angles), Reference(order, angles)), 1e-6)
          << Describe(order, angles);
    }
  }
}

TEST(EulerTest, QuatFromEulerSingleAxisByHand) {
  // ZXY with only the first angle: 90 degrees about Z takes +X to +Y.
  const glm::quat z90 = QuatFromEuler(EulerOrder::kZXY, {kPi / 2, 0.0f, 0.0f});
  const glm::vec3 x_turned = z90 * glm::vec3(1, 0, 0);
  EXPECT_NEAR(x_turned.x, 0.0f, 1e-6f);
  EXPECT_NEAR(x_turned.y, 1.0f, 1e-6f);
  EXPECT_NEAR(x_turned.z, 0.0f, 1e-6f);

  // XYZ (90 about X, 90 about Y, 0): R = Rx * Ry, so +Z goes first to +X (Ry), and +X stays.
  const glm::quat xy = QuatFromEuler(EulerOrder::kXYZ, {kPi / 2, kPi / 2, 0.0f});
  const glm::vec3 z_turned = xy * glm::vec3(0, 0, 1);
  EXPECT_NEAR(z_turned.x, 1.0f, 1e-6f);
  EXPECT_NEAR(z_turned.y, 0.0f, 1e-6f);
  EXPECT_NEAR(z_turned.z, 0.0f, 1e-6f);
  // +Y: Ry keeps it, then Rx(90) takes +Y to +Z. The opposite order would give a different
  // answer (Ry(90) * Rx(90) takes +Y to +X), so this pins the multiplication order.
  const glm::vec3 y_turned = xy * glm::vec3(0, 1, 0);
  EXPECT_NEAR(y_turned.x, 0.0f, 1e-6f);
  EXPECT_NEAR(y_turned.y, 0.0f, 1e-6f);
  EXPECT_NEAR(y_turned.z, 1.0f, 1e-6f);
}

TEST(EulerTest, EulerFromQuatInvertsQuatFromEuler) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> outer(-kPi, kPi);
  std::uniform_real_distribution<float> middle(-1.55f, 1.55f);  // inside (-pi/2, pi/2)
  for (EulerOrder order : kAllOrders) {
    for (int trial = 0; trial < 500; ++trial) {
      const glm::vec3 angles(outer(rng), middle(rng), outer(rng));
      const glm::quat q = Reference(order, angles);
      const glm::vec3 recovered = EulerFromQuat(order, q);
      EXPECT_LE(std::abs(recovered[1]), kPi / 2 + 1e-6f) << Describe(order, angles);
      EXPECT_LT(RotationDistance(Reference(order, recovered), q), 5e-5)
          << Describe(order, angles) << " came back as " << Describe(order, recovered);
    }
  }
}

TEST(EulerTest, EulerFromQuatReturnsTheSameAnglesInsideThePrincipalRange) {
  // With |first|, |last| < pi and |middle| < pi/2 the decomposition is unique.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> outer(-3.0f, 3.0f);
  std::uniform_real_distribution<float> middle(-1.4f, 1.4f);
  for (EulerOrder order : kAllOrders) {
    for (int trial = 0; trial < 200; ++trial) {
      const glm::vec3 angles(outer(rng), middle(rng), outer(rng));
      const glm::vec3 recovered = EulerFromQuat(order, Reference(order, angles));
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(recovered[i], angles[i], 1e-4f)
            << Describe(order, angles) << " came back as " << Describe(order, recovered);
      }
    }
  }
}

TEST(EulerTest, EulerFromQuatAtGimbalLockKeepsTheRotation) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> outer(-kPi, kPi);
  for (EulerOrder order : kAllOrders) {
    for (float middle : {kPi / 2, -kPi / 2}) {
      for (int trial = 0; trial < 100; ++trial) {
        const glm::vec3 angles(outer(rng), middle, outer(rng));
        const glm::quat q = Reference(order, angles);
        const glm::vec3 recovered = EulerFromQuat(order, q);
        EXPECT_NEAR(recovered[1], middle, 2e-3f) << Describe(order, angles);
        EXPECT_LT(RotationDistance(Reference(order, recovered), q), 1e-5)
            << Describe(order, angles) << " came back as " << Describe(order, recovered);
      }
    }
  }
}

TEST(EulerTest, EulerFromQuatNearGimbalLockKeepsTheRotation) {
  // Just off the lock the first and last angles are ill-conditioned; the rotation is not.
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> outer(-kPi, kPi);
  for (EulerOrder order : kAllOrders) {
    for (float off : {1e-6f, 1e-5f, 1e-4f, 1e-3f}) {
      for (float middle : {kPi / 2 - off, -kPi / 2 + off}) {
        for (int trial = 0; trial < 50; ++trial) {
          const glm::vec3 angles(outer(rng), middle, outer(rng));
          const glm::quat q = Reference(order, angles);
          const glm::vec3 recovered = EulerFromQuat(order, q);
          EXPECT_LT(RotationDistance(Reference(order, recovered), q), 1e-5)
              << Describe(order, angles) << " came back as " << Describe(order, recovered);
        }
      }
    }
  }
}

TEST(EulerTest, EulerFromQuatAcceptsAnUnnormalizedOrNegatedQuaternion) {
  const glm::vec3 angles(0.4f, -0.7f, 1.1f);
  for (EulerOrder order : kAllOrders) {
    const glm::quat q = Reference(order, angles);
    const glm::vec3 from_negated = EulerFromQuat(order, -q);
    const glm::vec3 from_scaled = EulerFromQuat(order, q * 3.0f);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(from_negated[i], angles[i], 1e-4f) << EulerOrderName(order);
      EXPECT_NEAR(from_scaled[i], angles[i], 1e-4f) << EulerOrderName(order);
    }
  }
}

TEST(EulerTest, ParseEulerOrder) {
  EXPECT_EQ(ParseEulerOrder("zxy"), EulerOrder::kZXY);
  EXPECT_EQ(ParseEulerOrder("ZXY"), EulerOrder::kZXY);
  EXPECT_EQ(ParseEulerOrder("yZx"), EulerOrder::kYZX);
  for (EulerOrder order : kAllOrders) EXPECT_EQ(ParseEulerOrder(EulerOrderName(order)), order);

  EXPECT_EQ(ParseEulerOrder("ZZY"), std::nullopt);
  EXPECT_EQ(ParseEulerOrder("XY"), std::nullopt);
  EXPECT_EQ(ParseEulerOrder(""), std::nullopt);
  EXPECT_EQ(ParseEulerOrder("XYZW"), std::nullopt);
  EXPECT_EQ(ParseEulerOrder("ZXY "), std::nullopt);
  EXPECT_EQ(ParseEulerOrder("ABC"), std::nullopt);
}

}  // namespace
}  // namespace motionkb
