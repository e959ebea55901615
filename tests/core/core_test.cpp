#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "stem/core/camera.h"
#include "stem/core/error.h"
#include "stem/core/labels.h"
#include "stem/core/pose.h"
#include "stem/core/random.h"
#include "stem/core/types.h"

namespace stem {
namespace {

TEST(Angles, WrapAndDistance) {
  EXPECT_NEAR(wrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(0.5), 0.5, 1e-15);
  EXPECT_NEAR(angleDistance(kPi - 0.1, -kPi + 0.1), 0.2, 1e-12);
}

TEST(Pose, TransformRoundTripAndCameraAxes) {
  const Pose pose{Vec3(1, 2, 3), 0.7};
  const Pose back = Pose::fromTransform(pose.toTransform());
  EXPECT_TRUE(back.position_W.isApprox(pose.position_W));
  EXPECT_NEAR(back.yaw_rad, 0.7, 1e-12);
  // The optical axis (C +z) must point along body +x, image right (C +x) along body -y.
  const Mat3 R_B_C = opticalToBodyRotation();
  EXPECT_TRUE((R_B_C * Vec3::UnitZ()).isApprox(Vec3::UnitX()));
  EXPECT_TRUE((R_B_C * Vec3::UnitX()).isApprox(-Vec3::UnitY()));
  EXPECT_TRUE((R_B_C * Vec3::UnitY()).isApprox(-Vec3::UnitZ()));
  EXPECT_FALSE((Pose{Vec3(std::nan(""), 0, 0), 0}).isFinite());
}

TEST(Camera, ProjectInvertsPixelRayAndValidates) {
  const CameraIntrinsics camera;
  EXPECT_NO_THROW(camera.validate());
  const Vec3 p_C = camera.pixelRay(100.0, 50.0) * 2.0;
  const auto uv = camera.project(p_C);
  ASSERT_TRUE(uv.has_value());
  EXPECT_NEAR(uv->x(), 100.0, 1e-9);
  EXPECT_NEAR(uv->y(), 50.0, 1e-9);
  EXPECT_FALSE(camera.project(Vec3(0, 0, -1)).has_value());
  EXPECT_TRUE(camera.isInFrustum(Vec3(0, 0, 1.0)));
  EXPECT_FALSE(camera.isInFrustum(Vec3(0, 0, 3.5)));
  EXPECT_FALSE(camera.isInFrustum(Vec3(0, 0, 0.1)));
  // D455 at 848 px: about 89 deg horizontal field of view.
  EXPECT_NEAR(2 * camera.halfFovX() * 180 / kPi, 89.5, 1.0);

  CameraIntrinsics bad = camera;
  bad.fx = 0.0;
  EXPECT_THROW(bad.validate(), Error);
  try {
    bad.validate();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fx"), std::string::npos);
  }
  bad = camera;
  bad.min_range_m = 5.0;
  EXPECT_THROW(bad.validate(), Error);
  bad = camera;
  bad.width = 0;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(Labels, DefaultSetMatchesOriginalOrder) {
  const LabelSet labels = LabelSet::defaults();
  ASSERT_EQ(labels.size(), 23u);
  EXPECT_EQ(labels.value("human"), SegmentationValue{1});
  EXPECT_EQ(labels.value("plant"), SegmentationValue{23});
  EXPECT_EQ(labels.nameOfValue(3), std::string("blood"));
  EXPECT_FALSE(labels.nameOfValue(kBackground).has_value());
  EXPECT_FALSE(labels.find("unicorn").has_value());
  EXPECT_THROW(LabelSet({"a", "a"}), Error);
  EXPECT_THROW(LabelSet({""}), Error);
}

TEST(Random, SameSeedSameSequenceAndSaneMoments) {
  Random a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    ASSERT_EQ(x, b.uniform());
    differs |= x != c.uniform();
  }
  EXPECT_TRUE(differs);
  Random r(1);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  std::set<std::int64_t> seen;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    sum += z;
    sum2 += z * z;
    const std::int64_t k = r.uniformInt(-3, 3);
    ASSERT_GE(k, -3);
    ASSERT_LE(k, 3);
    seen.insert(k);
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
  EXPECT_EQ(seen.size(), 7u);
}

}  // namespace
}  // namespace stem
