#include "stem/sim/renderer.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "stem/core/error.h"

namespace stem::sim {

namespace {

void embreeError(void* /*user*/, RTCError code, const char* message) {
  // Errors are collected and turned into stem::Error by checkDevice(); printing here would be
  // noise.
  (void)code;
  (void)message;
}

void checkDevice(RTCDevice device, const char* what) {
  const RTCError code = rtcGetDeviceError(device);
  if (code != RTC_ERROR_NONE)
    fail("Embree: ", what, " failed with error code ", static_cast<int>(code));
}

/// Owns one Embree device and scene built from a subset of a Scene's triangles.
struct EmbreeMesh {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<std::uint32_t> triangle_index;    ///< Embree primID -> Scene triangle index
  std::vector<ObjectId> object;                 ///< per primID
  std::vector<SegmentationValue> segmentation;  ///< per primID
  std::vector<Vec3f> corners;                   ///< 3 per primID (for closest-point queries)

  template <typename Keep>
  EmbreeMesh(const Scene& source, Keep keep) {
    device = rtcNewDevice("threads=1");
    if (!device)
      fail("Embree: rtcNewDevice failed (error ", static_cast<int>(rtcGetDeviceError(nullptr)),
           ")");
    rtcSetDeviceErrorFunction(device, embreeError, nullptr);
    scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    const auto& tris = source.triangles();
    for (std::size_t i = 0; i < tris.size(); ++i) {
      if (!keep(source.object(source.tags()[i].object))) continue;
      triangle_index.push_back(static_cast<std::uint32_t>(i));
      object.push_back(source.tags()[i].object);
      segmentation.push_back(source.tags()[i].segmentation);
      for (int k = 0; k < 3; ++k) corners.push_back(source.vertices()[tris[i][k]]);
    }
    if (!triangle_index.empty()) {
      RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      const std::size_t n = triangle_index.size();
      // Unshared vertices: three per triangle, so primID indexes `corners` directly.
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
      auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
      checkDevice(device, "allocating geometry buffers");
      for (std::size_t c = 0; c < 3 * n; ++c) {
        vertices[3 * c + 0] = corners[c].x();
        vertices[3 * c + 1] = corners[c].y();
        vertices[3 * c + 2] = corners[c].z();
        indices[c] = static_cast<unsigned>(c);
      }
      rtcCommitGeometry(geometry);
      rtcAttachGeometry(scene, geometry);
      rtcReleaseGeometry(geometry);
    }
    rtcCommitScene(scene);
    checkDevice(device, "building the scene");
  }
  ~EmbreeMesh() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  EmbreeMesh(const EmbreeMesh&) = delete;
  EmbreeMesh& operator=(const EmbreeMesh&) = delete;

  RayHit intersect(const Vec3& origin, const Vec3& direction, double tfar) const {
    RayHit out;
    if (triangle_index.empty()) return out;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = static_cast<float>(origin.x());
    rh.ray.org_y = static_cast<float>(origin.y());
    rh.ray.org_z = static_cast<float>(origin.z());
    rh.ray.dir_x = static_cast<float>(direction.x());
    rh.ray.dir_y = static_cast<float>(direction.y());
    rh.ray.dir_z = static_cast<float>(direction.z());
    rh.ray.tnear = 0.0f;
    rh.ray.tfar =
        std::isfinite(tfar) ? static_cast<float>(tfar) : std::numeric_limits<float>::infinity();
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
    out.distance_m = rh.ray.tfar;
    out.point_W = origin + out.distance_m * direction;
    out.object = object[rh.hit.primID];
    out.segmentation = segmentation[rh.hit.primID];
    return out;
  }
};

/// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

struct PointQueryState {
  const EmbreeMesh* mesh;
  Vec3 p;
  CollisionChecker::Nearest best;
};

bool pointQueryCallback(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<PointQueryState*>(args->userPtr);
  const unsigned prim = args->primID;
  const Vec3 a = state->mesh->corners[3 * prim].cast<double>();
  const Vec3 b = state->mesh->corners[3 * prim + 1].cast<double>();
  const Vec3 c = state->mesh->corners[3 * prim + 2].cast<double>();
  const Vec3 q = closestPointOnTriangle(state->p, a, b, c);
  const double d = (q - state->p).norm();
  // Ties are broken by the smaller primID so the answer does not depend on traversal order.
  if (d < state->best.distance_m ||
      (d == state->best.distance_m && state->mesh->object[prim] < state->best.object)) {
    if (d <= args->query->radius) {
      state->best.distance_m = d;
      state->best.point_W = q;
      state->best.object = state->mesh->object[prim];
      args->query->radius = static_cast<float>(d);
      return true;
    }
  }
  return false;
}

/// The generator of each fault (the same one for all in Renderer::render's single-stream mode).
struct NoiseDraws {
  Random& depth;
  Random& dropout;
  Random& missed;
  Random& confusion;
  Random& blob;
  /// Per-fault streams: every stream draws for every candidate pixel whatever the other faults
  /// did to it, so one fault's draws never depend on another fault being on.
  bool independent = false;
};

/// Applies the faults of `noise` to a rendered frame. The order of the draws per pixel (confusion,
/// dropout, depth) is the single-stream order of the original implementation.
void applyNoiseImpl(const SensorNoiseConfig& noise, RenderedFrame& frame, std::size_t num_objects,
                    std::size_t num_labels, double clip_near_m, double clip_far_m,
                    NoiseDraws& rng) {
  const int w = frame.depth.width(), h = frame.depth.height();
  std::vector<char> missed(num_objects, 0);
  if (noise.missed_detection_probability > 0) {
    for (auto& m : missed) m = rng.missed.bernoulli(noise.missed_detection_probability);
  }
  const std::size_t n = frame.depth.size();
  float* depth = frame.depth.data();
  SegmentationValue* labels = frame.labels.data();
  const ObjectId* objects = frame.objects.data();
  for (std::size_t i = 0; i < n; ++i) {
    if (labels[i] != kBackground) {
      const bool is_missed = noise.missed_detection_probability > 0 && objects[i] < missed.size() &&
                             missed[objects[i]];
      if (rng.independent) {
        if (noise.label_confusion_probability > 0) {
          const bool confuse = rng.confusion.bernoulli(noise.label_confusion_probability);
          const auto other = static_cast<SegmentationValue>(
              rng.confusion.uniformInt(1, static_cast<std::int64_t>(num_labels)));
          if (confuse) labels[i] = other;
        }
        if (is_missed) labels[i] = kBackground;
      } else if (is_missed) {
        labels[i] = kBackground;
      } else if (noise.label_confusion_probability > 0 &&
                 rng.confusion.bernoulli(noise.label_confusion_probability)) {
        labels[i] = static_cast<SegmentationValue>(
            rng.confusion.uniformInt(1, static_cast<std::int64_t>(num_labels)));
      }
    }
    if (depth[i] > 0 && std::isfinite(depth[i])) {
      if (rng.independent) {
        const bool drop =
            noise.dropout_probability > 0 && rng.dropout.bernoulli(noise.dropout_probability);
        if (noise.depth_noise_std_per_m2 > 0) {
          const double z = depth[i];
          const double noisy = z + rng.depth.normal() * noise.depth_noise_std_per_m2 * z * z;
          depth[i] = static_cast<float>(std::clamp(noisy, clip_near_m, clip_far_m));
        }
        if (drop) depth[i] = 0.0f;
      } else if (noise.dropout_probability > 0 &&
                 rng.dropout.bernoulli(noise.dropout_probability)) {
        depth[i] = 0.0f;
      } else if (noise.depth_noise_std_per_m2 > 0) {
        const double z = depth[i];
        const double noisy = z + rng.depth.normal() * noise.depth_noise_std_per_m2 * z * z;
        depth[i] = static_cast<float>(std::clamp(noisy, clip_near_m, clip_far_m));
      }
    }
  }
  if (noise.false_positive_blob_probability > 0 && num_labels > 0 &&
      rng.blob.bernoulli(noise.false_positive_blob_probability)) {
    const double cu = rng.blob.uniform(0, w), cv = rng.blob.uniform(0, h);
    const auto value = static_cast<SegmentationValue>(
        rng.blob.uniformInt(1, static_cast<std::int64_t>(num_labels)));
    const double r = noise.false_positive_blob_radius_px;
    for (int v = std::max(0, static_cast<int>(cv - r));
         v < std::min(h, static_cast<int>(cv + r) + 1); ++v) {
      for (int u = std::max(0, static_cast<int>(cu - r));
           u < std::min(w, static_cast<int>(cu + r) + 1); ++u) {
        if ((u + 0.5 - cu) * (u + 0.5 - cu) + (v + 0.5 - cv) * (v + 0.5 - cv) <= r * r) {
          frame.labels.at(u, v) = value;
        }
      }
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

SensorNoiseStreams::SensorNoiseStreams(std::uint64_t seed)
    : depth(Random(seed).split(101)),
      dropout(Random(seed).split(102)),
      missed(Random(seed).split(103)),
      confusion(Random(seed).split(104)),
      blob(Random(seed).split(105)) {}

// ---------------------------------------------------------------------------------------------

void SensorNoiseConfig::validate() const {
  constexpr const char* kOwner = "SensorNoiseConfig";
  auto prob = [&](double p, const char* field) {
    checkField(p >= 0 && p <= 1, kOwner, field, p, "must be in [0, 1]");
  };
  checkField(depth_noise_std_per_m2 >= 0 && std::isfinite(depth_noise_std_per_m2), kOwner,
             "depth_noise_std_per_m2", depth_noise_std_per_m2, "must be finite and >= 0 1/m");
  prob(dropout_probability, "dropout_probability");
  prob(missed_detection_probability, "missed_detection_probability");
  prob(label_confusion_probability, "label_confusion_probability");
  prob(false_positive_blob_probability, "false_positive_blob_probability");
  checkField(std::isfinite(false_positive_blob_radius_px) && false_positive_blob_radius_px > 0,
             kOwner, "false_positive_blob_radius_px", false_positive_blob_radius_px,
             "must be finite and > 0 px");
}

void RenderConfig::validate() const {
  constexpr const char* kOwner = "RenderConfig";
  checkField(std::isfinite(clip_near_m) && clip_near_m >= 0, kOwner, "clip_near_m", clip_near_m,
             "must be finite and >= 0 m");
  checkField(std::isfinite(clip_far_m) && clip_far_m > clip_near_m, kOwner, "clip_far_m",
             clip_far_m, "must be finite and > clip_near_m");
  checkField(label_max_range_m > 0, kOwner, "label_max_range_m", label_max_range_m,
             "must be > 0 m (inf allowed)");
  checkField(threads >= 1 && threads <= 256, kOwner, "threads", threads, "must be in [1, 256]");
  noise.validate();
}

struct Renderer::Impl {
  EmbreeMesh mesh;
  std::size_t num_objects;
  std::size_t num_labels;
  explicit Impl(const Scene& scene)
      : mesh(scene, [](const SceneObject& o) { return o.visible; }),
        num_objects(scene.objects().size()),
        num_labels(scene.labels().size()) {}
};

Renderer::Renderer(const Scene& scene, RenderConfig config) : config_(std::move(config)) {
  config_.validate();
  impl_ = std::make_unique<Impl>(scene);
}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

RenderedFrame Renderer::render(const CameraIntrinsics& intrinsics, const Transform& T_W_C,
                               Random* noise_rng) const {
  RenderedFrame frame;
  render(intrinsics, T_W_C, frame, noise_rng);
  return frame;
}

void Renderer::render(const CameraIntrinsics& intrinsics, const Transform& T_W_C,
                      RenderedFrame& frame, Random* noise_rng) const {
  intrinsics.validate();
  if (!T_W_C.matrix().allFinite()) fail("Renderer::render: camera pose T_W_C is not finite");
  if (config_.noise.enabled() && !noise_rng) {
    fail("Renderer::render: noise is enabled in RenderConfig but no random generator was given");
  }
  const int w = intrinsics.width, h = intrinsics.height;
  if (!frame.depth.sameShape(w, h)) frame.depth = DepthImage(w, h);
  if (!frame.labels.sameShape(w, h)) frame.labels = LabelImage(w, h);
  if (!frame.objects.sameShape(w, h)) frame.objects = Image<ObjectId>(w, h);

  const EmbreeMesh& mesh = impl_->mesh;
  const Eigen::Matrix3f R = T_W_C.linear().cast<float>();
  const Eigen::Vector3f o = T_W_C.translation().cast<float>();
  const float near = static_cast<float>(config_.clip_near_m);
  const float far = static_cast<float>(config_.clip_far_m);
  const float label_far = static_cast<float>(std::min(config_.label_max_range_m, 1e30));
  // The ray direction has optical z = 1, so the hit distance t is the depth along z.
  const float tfar = std::max(far, label_far);
  const float inv_fx = static_cast<float>(1.0 / intrinsics.fx);
  const float inv_fy = static_cast<float>(1.0 / intrinsics.fy);
  const float cx = static_cast<float>(intrinsics.cx), cy = static_cast<float>(intrinsics.cy);
  const float inf = std::numeric_limits<float>::infinity();

  // Rays in 4 x 4 tiles, traced as Embree packets of 16.
  const int tiles_x = (w + 3) / 4, tiles_y = (h + 3) / 4;
  auto renderTiles = [&](int tile_begin, int tile_end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[16];
    for (int tile = tile_begin; tile < tile_end; ++tile) {
      const int u0 = (tile % tiles_x) * 4, v0 = (tile / tiles_x) * 4;
      for (int k = 0; k < 16; ++k) {
        const int u = u0 + (k & 3), v = v0 + (k >> 2);
        valid[k] = (u < w && v < h) ? -1 : 0;
        const Eigen::Vector3f d = R * Eigen::Vector3f((static_cast<float>(u) - cx) * inv_fx,
                                                      (static_cast<float>(v) - cy) * inv_fy, 1.0f);
        packet.ray.org_x[k] = o.x();
        packet.ray.org_y[k] = o.y();
        packet.ray.org_z[k] = o.z();
        packet.ray.dir_x[k] = d.x();
        packet.ray.dir_y[k] = d.y();
        packet.ray.dir_z[k] = d.z();
        packet.ray.tnear[k] = 0.0f;
        packet.ray.tfar[k] = tfar;
        packet.ray.time[k] = 0.0f;
        packet.ray.mask[k] = 0xFFFFFFFFu;
        packet.ray.id[k] = static_cast<unsigned>(k);
        packet.ray.flags[k] = 0;
        packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.primID[k] = RTC_INVALID_GEOMETRY_ID;
      }
      if (!mesh.triangle_index.empty()) rtcIntersect16(valid, mesh.scene, &context, &packet);
      for (int k = 0; k < 16; ++k) {
        if (!valid[k]) continue;
        const int u = u0 + (k & 3), v = v0 + (k >> 2);
        float depth = inf;
        SegmentationValue label = kBackground;
        ObjectId object = kNoObject;
        if (packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) {
          const float t = packet.ray.tfar[k];
          const unsigned prim = packet.hit.primID[k];
          object = mesh.object[prim];
          if (t <= far) depth = t < near ? 0.0f : t;
          if (t <= label_far) label = mesh.segmentation[prim];
        }
        frame.depth.at(u, v) = depth;
        frame.labels.at(u, v) = label;
        frame.objects.at(u, v) = object;
      }
    }
  };
  const int num_tiles = tiles_x * tiles_y;
  const int threads = std::min(config_.threads, num_tiles);
  if (threads <= 1) {
    renderTiles(0, num_tiles);
  } else {
    std::vector<std::thread> workers;
    const int chunk = (num_tiles + threads - 1) / threads;
    for (int t = 0; t < threads; ++t) {
      const int begin = t * chunk, end = std::min(num_tiles, begin + chunk);
      if (begin < end) workers.emplace_back(renderTiles, begin, end);
    }
    for (auto& worker : workers) worker.join();
  }

  // Noise: sequential, in a fixed order, so the result depends only on the generator state.
  if (!config_.noise.enabled()) return;
  NoiseDraws draws{*noise_rng, *noise_rng, *noise_rng, *noise_rng, *noise_rng};
  applyNoiseImpl(config_.noise, frame, impl_->num_objects, impl_->num_labels, config_.clip_near_m,
                 config_.clip_far_m, draws);
}

void Renderer::applyNoise(const SensorNoiseConfig& noise, RenderedFrame& frame,
                          SensorNoiseStreams& streams) const {
  noise.validate();
  if (!noise.enabled()) return;
  if (!frame.depth.sameShape(frame.labels.width(), frame.labels.height()) ||
      !frame.depth.sameShape(frame.objects.width(), frame.objects.height())) {
    fail("Renderer::applyNoise: depth, labels and objects of the frame differ in size");
  }
  NoiseDraws draws{streams.depth,     streams.dropout, streams.missed,
                   streams.confusion, streams.blob,    true};
  applyNoiseImpl(noise, frame, impl_->num_objects, impl_->num_labels, config_.clip_near_m,
                 config_.clip_far_m, draws);
}

RayHit Renderer::castRay(const Vec3& origin_W, const Vec3& direction_W,
                         double max_distance_m) const {
  if (!origin_W.allFinite() || !direction_W.allFinite() || !(direction_W.norm() > 0)) {
    fail("Renderer::castRay: origin and direction must be finite and the direction non-zero");
  }
  return impl_->mesh.intersect(origin_W, direction_W.normalized(), max_distance_m);
}

double pixelFraction(const LabelImage& labels, SegmentationValue value) {
  if (labels.empty()) return 0.0;
  const auto count = std::count(labels.pixels().begin(), labels.pixels().end(), value);
  return static_cast<double>(count) / static_cast<double>(labels.size());
}

// ---------------------------------------------------------------------------------------------

struct CollisionChecker::Impl {
  EmbreeMesh mesh;
  explicit Impl(const Scene& scene)
      : mesh(scene, [](const SceneObject& o) { return o.collision; }) {}
};

CollisionChecker::CollisionChecker(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {}
CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

CollisionChecker::Nearest CollisionChecker::nearest(const Vec3& p_W, double max_distance_m) const {
  if (!p_W.allFinite()) fail("CollisionChecker::nearest: query point is not finite");
  if (!(max_distance_m >= 0)) fail("CollisionChecker::nearest: max_distance_m must be >= 0");
  PointQueryState state{&impl_->mesh, p_W, {}};
  if (impl_->mesh.triangle_index.empty()) return state.best;
  RTCPointQuery query;
  query.x = static_cast<float>(p_W.x());
  query.y = static_cast<float>(p_W.y());
  query.z = static_cast<float>(p_W.z());
  query.time = 0.0f;
  // Embree culls boxes in float; pad the radius a little and re-check exactly in the callback.
  query.radius = static_cast<float>(std::min(max_distance_m, 1e30)) * 1.0001f + 1e-6f;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->mesh.scene, &query, &context, pointQueryCallback, &state);
  if (state.best.distance_m > max_distance_m) return {};
  return state.best;
}

std::optional<RayHit> CollisionChecker::segmentHit(const Vec3& a_W, const Vec3& b_W) const {
  if (!a_W.allFinite() || !b_W.allFinite())
    fail("CollisionChecker::segmentHit: endpoints not finite");
  const Vec3 d = b_W - a_W;
  const double length = d.norm();
  if (length <= 0) return std::nullopt;
  RayHit hit = impl_->mesh.intersect(a_W, d / length, length);
  if (!hit.hit()) return std::nullopt;
  return hit;
}

}  // namespace stem::sim
