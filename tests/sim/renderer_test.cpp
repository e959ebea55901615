#include "stem/sim/renderer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "stem/core/error.h"
#include "stem/core/pose.h"

namespace stem::sim {
namespace {

/// Camera at the body pose with the optical axis along body +x.
Transform cameraAt(const Vec3& p, double yaw = 0.0) {
  return Pose{p, yaw}.toTransform() * cameraMount(Vec3::Zero());
}

CameraIntrinsics smallCamera() {
  CameraIntrinsics c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 40.0;
  c.cx = 31.5;
  c.cy = 23.5;
  return c;
}

/// A wall (plane x = wall_x, facing -x) and a labelled box in front of it.
Scene wallScene(double wall_x, SegmentationMode box_mode) {
  Scene scene;
  SceneObject wall{"wall", scene.labelValue("wall")};
  const ObjectId w = scene.addObject(wall);
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(-kPi / 2, Vec3::UnitY()).toRotationMatrix();
  T.translation() = Vec3(wall_x, 0, 0);
  scene.addMesh(w, makePlane(Vec2(40, 40)), T);
  SceneObject box{"human", scene.labelValue("human"), box_mode};
  const ObjectId b = scene.addObject(box);
  scene.addMesh(b, makeBox(Vec3(0.4, 0.4, 0.4)),
                Transform(Eigen::Translation3d(wall_x - 1.0, 0, 0)));
  scene.addMarkerCube(b, Vec3(wall_x - 1.25, 0, 0.3), 0.1);
  return scene;
}

TEST(Renderer, DepthOfAPlaneIsExactAlongOpticalAxis) {
  Scene scene;
  const ObjectId w = scene.addObject({"wall"});
  Transform T = Transform::Identity();
  T.linear() = Eigen::AngleAxisd(-kPi / 2, Vec3::UnitY()).toRotationMatrix();
  T.translation() = Vec3(2.5, 0, 1);
  scene.addMesh(w, makePlane(Vec2(50, 50)), T);
  Renderer renderer(scene);
  const CameraIntrinsics cam = smallCamera();
  const RenderedFrame frame = renderer.render(cam, cameraAt(Vec3(0, 0, 1)));
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      ASSERT_NEAR(frame.depth.at(u, v), 2.5, 1e-5) << u << "," << v;
      ASSERT_EQ(frame.objects.at(u, v), w);
      ASSERT_EQ(frame.labels.at(u, v), kBackground);  // unlabelled object
    }
  }
}

TEST(Renderer, DepthOfASphereMatchesAnalyticIntersection) {
  Scene scene;
  const ObjectId s = scene.addObject({"ball", scene.labelValue("ball")});
  const double r = 1.0;
  const Vec3 c(4, 0, 0);
  scene.addMesh(s, makeSphere(r, 64), Transform(Eigen::Translation3d(c)));
  Renderer renderer(scene);
  const CameraIntrinsics cam = smallCamera();
  const Transform T_W_C = cameraAt(Vec3::Zero());
  const RenderedFrame frame = renderer.render(cam, T_W_C);
  int hits = 0;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Vec3 d_W = T_W_C.linear() * cam.pixelRay(u, v);  // optical z = 1
      // |t d - c|^2 = r^2: smallest root.
      // The inscribed 64-ring UV sphere lies between radius r and r - delta, delta = r (1 -
      // cos(pi/64)), so the depth must lie between the intersections with those two spheres (t =
      // depth, z = 1).
      const double delta = r * (1 - std::cos(kPi / 64));
      auto firstRoot = [&](double radius) {
        const double a = d_W.squaredNorm(), b = -2 * d_W.dot(c),
                     q = c.squaredNorm() - radius * radius;
        const double disc = b * b - 4 * a * q;
        return disc < 0 ? std::nan("") : (-b - std::sqrt(disc)) / (2 * a);
      };
      const double t_outer = firstRoot(r), t_inner = firstRoot(r - delta);
      const float depth = frame.depth.at(u, v);
      if (std::isnan(t_inner)) continue;  // silhouette band: may or may not hit a facet
      ++hits;
      EXPECT_GE(depth, t_outer - 1e-5) << u << "," << v;
      EXPECT_LE(depth, t_inner + 1e-5) << u << "," << v;
      EXPECT_EQ(frame.labels.at(u, v), *scene.labels().value("ball"));
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_TRUE(std::isinf(frame.depth.at(0, 0)));
  EXPECT_EQ(frame.labels.at(0, 0), kBackground);
  EXPECT_EQ(frame.objects.at(0, 0), kNoObject);
}

TEST(Renderer, ClipRangesGiveZeroAndInfinity) {
  Scene near_scene = wallScene(0.1, SegmentationMode::kObject);
  Renderer near_renderer(near_scene);
  const RenderedFrame near_frame = near_renderer.render(smallCamera(), cameraAt(Vec3(-0.05, 0, 0)));
  EXPECT_EQ(near_frame.depth.at(5, 5), 0.0f);  // wall at 0.15 m < clip_near 0.2 m
  EXPECT_EQ(near_frame.labels.at(5, 5), *near_scene.labels().value("wall"));

  Scene far_scene = wallScene(9.0, SegmentationMode::kObject);
  RenderConfig config;
  config.label_max_range_m = 8.0;
  Renderer far_renderer(far_scene, config);
  const RenderedFrame far_frame = far_renderer.render(smallCamera(), cameraAt(Vec3::Zero()));
  EXPECT_TRUE(std::isinf(far_frame.depth.at(5, 5)));  // wall at 9 m > clip_far 7 m
  EXPECT_EQ(far_frame.labels.at(5, 5), kBackground);  // beyond label range
  EXPECT_EQ(far_frame.objects.at(5, 5), kNoObject);   // nothing within max(clip_far, label range)

  Renderer rgb_renderer(far_scene);  // default: labels at any range, like the RGB camera
  const RenderedFrame rgb_frame = rgb_renderer.render(smallCamera(), cameraAt(Vec3::Zero()));
  EXPECT_TRUE(std::isinf(rgb_frame.depth.at(5, 5)));
  EXPECT_EQ(rgb_frame.labels.at(5, 5), *far_scene.labels().value("wall"));
  EXPECT_EQ(rgb_frame.objects.at(5, 5), far_scene.findObject("wall"));
}

TEST(Renderer, MarkerModeLabelsOnlyTheMarker) {
  for (const SegmentationMode mode : {SegmentationMode::kObject, SegmentationMode::kMarker}) {
    Scene scene = wallScene(3.0, mode);
    Renderer renderer(scene);
    const CameraIntrinsics cam = smallCamera();
    const RenderedFrame frame = renderer.render(cam, cameraAt(Vec3::Zero()));
    const ObjectId human = scene.findObject("human");
    const SegmentationValue value = *scene.labels().value("human");
    int body_pixels = 0, body_labelled = 0, marker_labelled = 0;
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        if (frame.objects.at(u, v) != human) continue;
        // Marker face is at x = 1.7 (cube centre 1.75, edge 0.1); box front face at x = 1.8.
        const bool marker = frame.depth.at(u, v) < 1.75f;
        if (marker) {
          marker_labelled += frame.labels.at(u, v) == value;
          EXPECT_EQ(frame.labels.at(u, v), value);
        } else {
          ++body_pixels;
          body_labelled += frame.labels.at(u, v) == value;
        }
      }
    }
    EXPECT_GT(marker_labelled, 0);
    EXPECT_GT(body_pixels, 20);
    if (mode == SegmentationMode::kObject) {
      EXPECT_EQ(body_labelled, body_pixels);
    } else {
      EXPECT_EQ(body_labelled, 0);
    }
    const double fraction = pixelFraction(frame.labels, value);
    EXPECT_NEAR(
        fraction,
        (mode == SegmentationMode::kObject ? body_pixels + marker_labelled : marker_labelled) /
            double(cam.width * cam.height),
        1e-12);
  }
}

TEST(Renderer, DeterministicAndThreadIndependent) {
  Scene scene = wallScene(3.0, SegmentationMode::kObject);
  Renderer one(scene);
  RenderConfig config;
  config.threads = 3;
  Renderer three(scene, config);
  const CameraIntrinsics cam;  // full D455 size
  const Transform T = cameraAt(Vec3(0.1, 0.2, 0.1), 0.05);
  const RenderedFrame a = one.render(cam, T), b = three.render(cam, T), c = one.render(cam, T);
  EXPECT_EQ(a.depth.pixels(), c.depth.pixels());
  EXPECT_EQ(a.depth.pixels(), b.depth.pixels());
  EXPECT_EQ(a.labels.pixels(), b.labels.pixels());
  EXPECT_EQ(a.objects.pixels(), b.objects.pixels());
}

TEST(Renderer, NoiseIsSeededAndBounded) {
  Scene scene = wallScene(3.0, SegmentationMode::kObject);
  RenderConfig config;
  config.noise.depth_noise_std_per_m2 = 0.01;
  config.noise.dropout_probability = 0.1;
  Renderer renderer(scene, config);
  const CameraIntrinsics cam = smallCamera();
  EXPECT_THROW(renderer.render(cam, cameraAt(Vec3::Zero())), Error);
  Random r1(7), r2(7), r3(8);
  const RenderedFrame a = renderer.render(cam, cameraAt(Vec3::Zero()), &r1);
  const RenderedFrame b = renderer.render(cam, cameraAt(Vec3::Zero()), &r2);
  const RenderedFrame c = renderer.render(cam, cameraAt(Vec3::Zero()), &r3);
  EXPECT_EQ(a.depth.pixels(), b.depth.pixels());
  EXPECT_NE(a.depth.pixels(), c.depth.pixels());
  int dropouts = 0;
  double sum_err = 0;
  int n = 0;
  const RenderedFrame clean = Renderer(scene).render(cam, cameraAt(Vec3::Zero()));
  for (std::size_t i = 0; i < a.depth.size(); ++i) {
    if (a.depth.pixels()[i] == 0.0f) {
      ++dropouts;
    } else {
      sum_err += std::abs(a.depth.pixels()[i] - clean.depth.pixels()[i]);
      ++n;
    }
  }
  EXPECT_GT(dropouts, 0);
  EXPECT_LT(dropouts, static_cast<int>(a.depth.size() / 4));
  // E|N(0, s)| = 0.8 s with s = 0.01 * z^2 <= 0.09 for z <= 3.
  EXPECT_GT(sum_err / n, 0.01);
  EXPECT_LT(sum_err / n, 0.1);
}

TEST(Renderer, LabelNoiseModels) {
  Scene scene = wallScene(3.0, SegmentationMode::kObject);
  const CameraIntrinsics cam = smallCamera();
  const RenderedFrame clean = Renderer(scene).render(cam, cameraAt(Vec3::Zero()));
  RenderConfig missed;
  missed.noise.missed_detection_probability = 1.0;
  Random rng(1);
  const RenderedFrame none = Renderer(scene, missed).render(cam, cameraAt(Vec3::Zero()), &rng);
  EXPECT_EQ(pixelFraction(none.labels, kBackground), 1.0);  // every object missed
  EXPECT_EQ(none.depth.pixels(), clean.depth.pixels());     // depth untouched
  RenderConfig blob;
  blob.noise.false_positive_blob_probability = 1.0;
  blob.noise.false_positive_blob_radius_px = 5.0;
  Scene plain;  // unlabelled wall: any label is a false positive
  const ObjectId w = plain.addObject({"wall"});
  plain.addMesh(w, makeBox(Vec3(0.1, 20, 20)), Transform(Eigen::Translation3d(3, 0, 0)));
  const RenderedFrame blobbed = Renderer(plain, blob).render(cam, cameraAt(Vec3::Zero()), &rng);
  const double labelled = 1.0 - pixelFraction(blobbed.labels, kBackground);
  EXPECT_GT(labelled, 0.0);
  EXPECT_LE(labelled * cam.width * cam.height, kPi * 6 * 6);  // at most one disc of radius ~5 px
  RenderConfig confused;
  confused.noise.label_confusion_probability = 1.0;
  const RenderedFrame c = Renderer(scene, confused).render(cam, cameraAt(Vec3::Zero()), &rng);
  int changed = 0, labelled_px = 0;
  for (std::size_t i = 0; i < c.labels.size(); ++i) {
    labelled_px += clean.labels.pixels()[i] != kBackground;
    changed += c.labels.pixels()[i] != clean.labels.pixels()[i];
    EXPECT_EQ(c.labels.pixels()[i] == kBackground, clean.labels.pixels()[i] == kBackground);
  }
  EXPECT_GT(changed, labelled_px / 2);  // a uniform draw keeps the true label 1 time in 23
}

TEST(Renderer, PerFaultStreamsAreIndependentAndSeeded) {
  Scene scene = wallScene(3.0, SegmentationMode::kObject);
  const CameraIntrinsics cam = smallCamera();
  const Renderer renderer(scene);
  const RenderedFrame clean = renderer.render(cam, cameraAt(Vec3::Zero()));
  auto noisy = [&](const SensorNoiseConfig& noise, std::uint64_t seed) {
    RenderedFrame frame = clean;
    SensorNoiseStreams streams(seed);
    renderer.applyNoise(noise, frame, streams);
    return frame;
  };
  SensorNoiseConfig depth_only;
  depth_only.depth_noise_std_per_m2 = 0.01;
  SensorNoiseConfig with_dropout = depth_only;
  with_dropout.dropout_probability = 0.3;
  with_dropout.label_confusion_probability = 0.5;
  const RenderedFrame a = noisy(depth_only, 4), b = noisy(depth_only, 4), c = noisy(depth_only, 5);
  EXPECT_EQ(a.depth.pixels(), b.depth.pixels());
  EXPECT_NE(a.depth.pixels(), c.depth.pixels());
  EXPECT_EQ(a.labels.pixels(), clean.labels.pixels()) << "depth noise leaves the labels alone";
  // Turning dropouts and confusions on drops pixels but does not change the other pixels' noise.
  const RenderedFrame d = noisy(with_dropout, 4);
  int dropped = 0;
  for (std::size_t i = 0; i < d.depth.size(); ++i) {
    if (d.depth.pixels()[i] == 0.0f && a.depth.pixels()[i] != 0.0f) {
      ++dropped;
    } else {
      EXPECT_EQ(d.depth.pixels()[i], a.depth.pixels()[i]) << "pixel " << i;
    }
  }
  EXPECT_GT(dropped, 0);
  SensorNoiseConfig missed_all;
  missed_all.missed_detection_probability = 1.0;
  EXPECT_EQ(pixelFraction(noisy(missed_all, 4).labels, kBackground), 1.0);
  SensorNoiseConfig none;
  EXPECT_EQ(noisy(none, 4).depth.pixels(), clean.depth.pixels());
  EXPECT_EQ(noisy(none, 4).labels.pixels(), clean.labels.pixels());
}

TEST(Renderer, BadConfigAndPoseAreErrors) {
  Scene scene = wallScene(3.0, SegmentationMode::kObject);
  RenderConfig config;
  config.clip_far_m = 0.1;
  EXPECT_THROW(Renderer(scene, config), Error);
  Renderer renderer(scene);
  Transform T = cameraAt(Vec3::Zero());
  T.translation().x() = std::nan("");
  EXPECT_THROW(renderer.render(smallCamera(), T), Error);
  CameraIntrinsics cam = smallCamera();
  cam.width = 0;
  EXPECT_THROW(renderer.render(cam, cameraAt(Vec3::Zero())), Error);
}

TEST(CollisionChecker, NearestDistanceAndSegment) {
  Scene scene;
  const ObjectId box = scene.addObject({"box"});
  scene.addMesh(box, makeBox(Vec3(2, 2, 2)), Transform::Identity());
  SceneObject ghost{"ghost"};
  ghost.collision = false;
  const ObjectId g = scene.addObject(ghost);
  scene.addMesh(g, makeBox(Vec3(1, 1, 1)), Transform(Eigen::Translation3d(5, 0, 0)));
  CollisionChecker checker(scene);
  auto n = checker.nearest(Vec3(3, 0, 0), 10);
  EXPECT_NEAR(n.distance_m, 2.0, 1e-6);
  EXPECT_EQ(n.object, box);
  n = checker.nearest(Vec3(2, 2, 1), 10);  // closest to the edge x = y = 1
  EXPECT_NEAR(n.distance_m, std::sqrt(2.0), 1e-6);
  EXPECT_FALSE(checker.sphereCollides(Vec3(1.25, 0, 0), 0.2));
  EXPECT_TRUE(checker.sphereCollides(Vec3(1.15, 0, 0), 0.2));
  EXPECT_FALSE(checker.sphereCollides(Vec3(5, 0, 0), 0.2));  // visual-only object
  EXPECT_EQ(checker.nearest(Vec3(3, 0, 0), 1.5).object, kNoObject);
  auto hit = checker.segmentHit(Vec3(-3, 0, 0), Vec3(3, 0, 0));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->distance_m, 2.0, 1e-6);
  EXPECT_FALSE(checker.segmentHit(Vec3(-3, 0, 0), Vec3(-1.5, 0, 0)));
  EXPECT_THROW(checker.nearest(Vec3(std::nan(""), 0, 0), 1), Error);
}

}  // namespace
}  // namespace stem::sim
