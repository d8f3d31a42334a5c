// ISO 9283 pose accuracy and repeatability against hand-computed numbers.
#include <gtest/gtest.h>

#include <cmath>

#include "armstack/model/iso9283.hpp"

namespace armstack::model::iso9283 {
namespace {

TEST(Iso9283, ThreeVisitsByHand) {
  // C = 0; x1 = (1,0,0), x2 = (3,0,0), x3 = (2,3,0) (mm).
  // x̄ = (2,1,0): AP = sqrt(5), APx 2, APy 1, APz 0.
  // l = (sqrt 2, sqrt 2, 2): l̄ = (2 + 2 sqrt 2) / 3 = 1.6094757;
  // S_l = sqrt((2 (sqrt 2 - l̄)² + (2 - l̄)²) / 2) = 0.3382040;
  // RP = l̄ + 3 S_l = 2.6240876.
  const auto c = pose_characteristics(Eigen::Vector3d::Zero(), {{1, 0, 0}, {3, 0, 0}, {2, 3, 0}});
  EXPECT_NEAR(c.barycentre.x(), 2, 1e-12);
  EXPECT_NEAR(c.barycentre.y(), 1, 1e-12);
  EXPECT_NEAR(c.barycentre.z(), 0, 1e-12);
  EXPECT_NEAR(c.ap, std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(c.ap_components.x(), 2, 1e-12);
  EXPECT_NEAR(c.ap_components.y(), 1, 1e-12);
  EXPECT_NEAR(c.ap_components.z(), 0, 1e-12);
  EXPECT_NEAR(c.l_mean, (2 + 2 * std::sqrt(2.0)) / 3, 1e-12);
  EXPECT_NEAR(c.s_l, 0.3382039574515254, 1e-12);
  EXPECT_NEAR(c.rp, 2.624087580603306, 1e-12);
}

TEST(Iso9283, ComponentsAreSignedAndRelativeToTheCommandedPose) {
  const auto c = pose_characteristics({1, 2, 3}, {{0.5, 2.5, 3}, {0.5, 2.5, 3}});
  EXPECT_NEAR(c.ap_components.x(), -0.5, 1e-12);
  EXPECT_NEAR(c.ap_components.y(), 0.5, 1e-12);
  EXPECT_NEAR(c.ap, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(c.rp, 0);  // identical visits: perfectly repeatable
}

TEST(Iso9283, OneVisitHasNoSpread) {
  const auto c = pose_characteristics({0, 0, 0}, {{0, 0, 4}});
  EXPECT_DOUBLE_EQ(c.ap, 4);
  EXPECT_DOUBLE_EQ(c.s_l, 0);
  EXPECT_DOUBLE_EQ(c.rp, 0);
  EXPECT_THROW((void)pose_characteristics({0, 0, 0}, {}), std::invalid_argument);
}

TEST(Iso9283, LinearFit) {
  const auto f = linear_fit({1, 2, 3}, {3, 5, 7});
  EXPECT_NEAR(f.slope, 2, 1e-12);
  EXPECT_NEAR(f.intercept, 1, 1e-12);
  EXPECT_NEAR(f.correlation, 1, 1e-12);
  // x = (0, 1, 2), y = (1, 0, 2): slope 0.5, intercept 0.5, r = 0.5.
  const auto g = linear_fit({0, 1, 2}, {1, 0, 2});
  EXPECT_NEAR(g.slope, 0.5, 1e-12);
  EXPECT_NEAR(g.intercept, 0.5, 1e-12);
  EXPECT_NEAR(g.correlation, 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(linear_fit({1, 1}, {2, 3}).slope));
  EXPECT_TRUE(std::isnan(linear_fit({1, 2}, {3, 3}).correlation));
}

}  // namespace
}  // namespace armstack::model::iso9283
