#pragma once
// Semantic RGB-D camera and ground-truth geometry queries by Embree 3 ray casting. Embree stays out
// of this header (PIMPL). Both classes copy what they need from the Scene at construction; the
// Scene may be destroyed afterwards. Rendering and queries are const and thread-safe.

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>

#include "stem/core/camera.h"
#include "stem/core/image.h"
#include "stem/core/random.h"
#include "stem/sim/scene.h"

namespace stem::sim {

/// Optional sensor noise (the sensor faults of `stem bench --preset robustness`), all off by
/// default. Renderer::render(..., Random*) draws every fault from the one generator it is given;
/// Renderer::applyNoise draws each fault from its own stream (SensorNoiseStreams).
struct SensorNoiseConfig {
  /// Depth noise standard deviation [m] = depth_noise_std_per_m2 * z^2 (stereo-like growth).
  double depth_noise_std_per_m2 = 0.0;
  /// Probability that a pixel with a return reports no return (depth 0, label kept).
  double dropout_probability = 0.0;
  /// Probability that a labelled object is missed in a frame (its pixels become background).
  double missed_detection_probability = 0.0;
  /// Probability per labelled pixel to report another (uniformly drawn) label of the set.
  double label_confusion_probability = 0.0;
  /// Probability per frame of one false-positive blob: a disc of a uniformly drawn label at a
  /// uniformly drawn pixel, painted over the labels (depth unchanged).
  double false_positive_blob_probability = 0.0;
  double false_positive_blob_radius_px = 10.0;

  bool enabled() const {
    return depth_noise_std_per_m2 > 0 || dropout_probability > 0 ||
           missed_detection_probability > 0 || label_confusion_probability > 0 ||
           false_positive_blob_probability > 0;
  }
  void validate() const;
};

/// One independent generator per sensor fault, derived from an episode seed: enabling, disabling or
/// changing one fault never changes the draws of another, and none of them touches the episode's
/// other streams (start pose, solvers), so a fault-free episode is the same bit for bit whatever
/// the fault code does.
struct SensorNoiseStreams {
  explicit SensorNoiseStreams(std::uint64_t seed);
  Random depth;      ///< depth noise (one normal per valid pixel)
  Random dropout;    ///< pixel dropouts (one draw per valid pixel)
  Random missed;     ///< missed detections (one draw per object and frame)
  Random confusion;  ///< label confusions (per labelled pixel, plus the replacement label)
  Random blob;       ///< false-positive blobs (per frame, plus centre and label)
};

/// Renderer settings beyond the intrinsics.
struct RenderConfig {
  /// Surfaces closer than this report depth 0 ("too close", unknown) [m]. Gazebo D455 model: 0.2.
  double clip_near_m = 0.2;
  /// No surface within this distance along the optical axis reports +infinity ("free up to here
  /// and beyond") [m]. Gazebo D455 model: 7.0. The planner's max_range_m (3 m) is separate.
  double clip_far_m = 7.0;
  /// Labels are reported for hits up to this depth [m] (the RGB camera has no far clip).
  double label_max_range_m = std::numeric_limits<double>::infinity();
  /// Worker threads for one frame (1 = the calling thread only). Results do not depend on it.
  int threads = 1;
  SensorNoiseConfig noise;

  void validate() const;
};

/// One camera frame. depth: metres along the optical z axis, +inf = nothing within clip_far_m,
/// 0 = surface closer than clip_near_m (or a dropout). labels: segmentation value of the visible
/// surface (0 = background or nothing). objects: ObjectId of the first surface within
/// max(clip_far_m, label_max_range_m) (kNoObject = none).
struct RenderedFrame {
  DepthImage depth;
  LabelImage labels;
  Image<ObjectId> objects;
};

/// First intersection along a ray.
struct RayHit {
  double distance_m = std::numeric_limits<double>::infinity();  ///< along the normalised direction
  Vec3 point_W = Vec3::Zero();
  ObjectId object = kNoObject;
  SegmentationValue segmentation = kBackground;
  bool hit() const { return object != kNoObject; }
};

class Renderer {
 public:
  /// Builds the ray-casting structure of the scene's visible triangles. Throws stem::Error on an
  /// invalid config or an Embree failure.
  explicit Renderer(const Scene& scene, RenderConfig config = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  const RenderConfig& config() const { return config_; }

  /// Renders depth, labels and object ids for the camera pose T_W_C (optical frame). Reuses the
  /// images of `frame` when they already have the right size. `noise_rng` is required iff
  /// config().noise.enabled(). Deterministic: the same inputs give the same images.
  void render(const CameraIntrinsics& intrinsics, const Transform& T_W_C, RenderedFrame& frame,
              Random* noise_rng = nullptr) const;
  RenderedFrame render(const CameraIntrinsics& intrinsics, const Transform& T_W_C,
                       Random* noise_rng = nullptr) const;

  /// Applies `noise` to a noise-free frame rendered by this renderer (depth, labels and objects of
  /// the same frame), each fault drawing from its own stream of `streams`. Sequential, in a fixed
  /// pixel order: the result depends only on the frame and the stream states.
  void applyNoise(const SensorNoiseConfig& noise, RenderedFrame& frame,
                  SensorNoiseStreams& streams) const;

  /// First visible surface along origin + t * direction, t in [0, max_distance_m].
  RayHit castRay(const Vec3& origin_W, const Vec3& direction_W,
                 double max_distance_m = std::numeric_limits<double>::infinity()) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  RenderConfig config_;
};

/// Fraction of the image's pixels showing `value` (the paper's area(class) / (w h)).
double pixelFraction(const LabelImage& labels, SegmentationValue value);

/// Ground-truth geometry queries on the scene's collision triangles (objects with collision =
/// true).
class CollisionChecker {
 public:
  explicit CollisionChecker(const Scene& scene);
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  struct Nearest {
    double distance_m = std::numeric_limits<double>::infinity();
    Vec3 point_W = Vec3::Zero();  ///< closest point on the nearest triangle
    ObjectId object = kNoObject;
  };
  /// Closest collision triangle to p_W within max_distance_m (distance inf / kNoObject if none).
  Nearest nearest(const Vec3& p_W, double max_distance_m) const;
  /// True when a sphere of radius_m at p_W touches or intersects collision geometry.
  bool sphereCollides(const Vec3& p_W, double radius_m) const {
    return nearest(p_W, radius_m).object != kNoObject;
  }
  /// First collision surface on the segment a -> b (nullopt when the segment is free).
  std::optional<RayHit> segmentHit(const Vec3& a_W, const Vec3& b_W) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stem::sim
