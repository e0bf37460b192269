// The paper's rod geometry (paper §2.2): 11 spheres of 0.25d per ring on a 0.875d circle,
// a ring every 0.25d, effective diameter 1.125d.
#include <gtest/gtest.h>

#include <cmath>

#include "rodpull/geometry/rod.hpp"

namespace rodpull {
namespace {

TEST(Rod, PaperGeometry) {
  RodSpec rod;
  rod.bottom_z = 25e-3;
  rod.length = 25e-3;
  EXPECT_DOUBLE_EQ(rod.effective_diameter(), 1.125e-3);
  const auto c = rod_sphere_centres(rod);
  EXPECT_EQ(rod.ring_count(), 100);
  ASSERT_EQ(c.size(), 1100u);
  for (const Vec3& x : c) EXPECT_NEAR(std::hypot(x.x, x.y), 0.4375e-3, 1e-15);
  EXPECT_NEAR(c[11].z - c[0].z, 0.25e-3, 1e-15);
  EXPECT_NEAR(c[0].z - 0.125e-3, 25e-3, 1e-15);      // lowest point at bottom_z
  EXPECT_NEAR(c.back().z + 0.125e-3, 50e-3, 1e-12);  // top at bottom + length
  // Alternate rings are rotated by half a sphere spacing.
  EXPECT_NEAR(std::atan2(c[11].y, c[11].x), M_PI / 11.0, 1e-12);
}

}  // namespace
}  // namespace rodpull
