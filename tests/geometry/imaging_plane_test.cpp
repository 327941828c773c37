#include "tapeline/geometry/core/imaging_plane.hpp"

#include <gtest/gtest.h>

using tapeline::geometry::check_plane;
using tapeline::geometry::ImagingPlane;

TEST(ImagingPlane, DefaultIsTheDriversView) {
  ImagingPlane p;
  EXPECT_TRUE(check_plane(p).has_value());
  EXPECT_DOUBLE_EQ(p.to_plane({3, 4, -7}).x, 3.0);
  EXPECT_DOUBLE_EQ(p.to_plane({3, 4, -7}).y, 4.0);
  EXPECT_DOUBLE_EQ(p.depth({3, 4, -7}), 7.0);  // forward is -z: a point at z = -7 is 7 mm in front
}

TEST(ImagingPlane, RoundTripThroughThePlane) {
  ImagingPlane p{.origin = {10, -5, 3}, .right = {0, 0, 1}, .up = {0, 1, 0}, .forward = {1, 0, 0}};
  ASSERT_TRUE(check_plane(p).has_value());
  const glm::dvec2 uv{12.5, -3.25};
  const glm::dvec3 w = p.from_plane(uv);
  EXPECT_NEAR(p.to_plane(w).x, uv.x, 1e-12);
  EXPECT_NEAR(p.to_plane(w).y, uv.y, 1e-12);
  EXPECT_NEAR(p.depth(w), 0.0, 1e-12);
}

TEST(ImagingPlane, RejectsNonOrthonormalAndMirroredFrames) {
  ImagingPlane bad_len{.right = {2, 0, 0}};
  EXPECT_NE(check_plane(bad_len).error().find("unit"), std::string::npos);
  ImagingPlane skew{.right = {1, 0, 0}, .up = {0.1, std::sqrt(0.99), 0}, .forward = {0, 0, -1}};
  EXPECT_NE(check_plane(skew).error().find("orthogonal"), std::string::npos);
  ImagingPlane mirrored{.forward = {0, 0, 1}};
  EXPECT_NE(check_plane(mirrored).error().find("mirrored"), std::string::npos);
  EXPECT_TRUE(is_left_handed(mirrored));
  EXPECT_TRUE(check_plane(mirrored, {.allow_left_handed = true}).has_value());
  EXPECT_FALSE(check_plane(skew, {.allow_left_handed = true}).has_value());  // still orthonormal or refused
  ImagingPlane nan{.origin = {std::nan(""), 0, 0}};
  EXPECT_FALSE(check_plane(nan).has_value());
}
