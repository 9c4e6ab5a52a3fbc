#include "ray_manifold.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace opticap::solve {
namespace {

TEST(RayManifoldTest, MovesAlongTheDirectionOnly) {
  const RayManifold manifold;
  const Eigen::Vector3d x(0.03, -0.4, 0.05);
  const double delta = 0.02;
  Eigen::Vector3d moved;
  ASSERT_TRUE(manifold.Plus(x.data(), &delta, moved.data()));
  EXPECT_NEAR(moved.norm(), x.norm() + delta, 1e-15);
  EXPECT_NEAR(moved.normalized().dot(x.normalized()), 1.0, 1e-15);
  double back = 0.0;
  ASSERT_TRUE(manifold.Minus(moved.data(), x.data(), &back));
  EXPECT_NEAR(back, delta, 1e-15);
}

TEST(RayManifoldTest, JacobiansAreTheUnitDirection) {
  const RayManifold manifold;
  const Eigen::Vector3d x(0.3, 0.0, -0.4);
  Eigen::Vector3d plus_jacobian, minus_jacobian;
  ASSERT_TRUE(manifold.PlusJacobian(x.data(), plus_jacobian.data()));
  ASSERT_TRUE(manifold.MinusJacobian(x.data(), minus_jacobian.data()));
  EXPECT_TRUE(plus_jacobian.isApprox(x / 0.5, 1e-15));
  // Minus ∘ Plus is the identity on the tangent: MinusJacobian · PlusJacobian = 1.
  EXPECT_NEAR(minus_jacobian.dot(plus_jacobian), 1.0, 1e-15);
}

TEST(RayManifoldTest, RefusesTheZeroVector) {
  const RayManifold manifold;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const double delta = 0.1;
  Eigen::Vector3d out;
  EXPECT_FALSE(manifold.Plus(zero.data(), &delta, out.data()));
  EXPECT_FALSE(manifold.PlusJacobian(zero.data(), out.data()));
}

}  // namespace
}  // namespace opticap::solve
