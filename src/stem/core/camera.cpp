#include "stem/core/camera.h"

#include <cmath>

#include "stem/core/error.h"
#include "stem/core/scaled_camera.h"

namespace stem {

void CameraIntrinsics::validate() const {
  constexpr const char* kOwner = "CameraIntrinsics";
  checkField(std::isfinite(fx) && fx > 0, kOwner, "fx", fx, "must be finite and > 0 px");
  checkField(std::isfinite(fy) && fy > 0, kOwner, "fy", fy, "must be finite and > 0 px");
  checkField(width > 0 && width <= 16384, kOwner, "width", width, "must be in [1, 16384] px");
  checkField(height > 0 && height <= 16384, kOwner, "height", height, "must be in [1, 16384] px");
  checkField(std::isfinite(cx), kOwner, "cx", cx, "must be finite");
  checkField(std::isfinite(cy), kOwner, "cy", cy, "must be finite");
  checkField(std::isfinite(min_range_m) && min_range_m >= 0, kOwner, "min_range_m", min_range_m,
             "must be finite and >= 0 m");
  checkField(std::isfinite(max_range_m) && max_range_m > min_range_m, kOwner, "max_range_m",
             max_range_m, "must be finite and > min_range_m");
}

std::optional<Vec2> CameraIntrinsics::project(const Vec3& p_C) const {
  if (!(p_C.z() > 0.0)) return std::nullopt;
  const double u = fx * p_C.x() / p_C.z() + cx;
  const double v = fy * p_C.y() / p_C.z() + cy;
  if (u < 0.0 || v < 0.0 || u >= width || v >= height) return std::nullopt;
  return Vec2(u, v);
}

bool CameraIntrinsics::isInFrustum(const Vec3& p_C) const {
  return p_C.z() >= min_range_m && p_C.z() <= max_range_m && project(p_C).has_value();
}

double CameraIntrinsics::halfFovX() const { return std::atan(0.5 * width / fx); }
double CameraIntrinsics::halfFovY() const { return std::atan(0.5 * height / fy); }

CameraIntrinsics scaledCamera(const CameraIntrinsics& camera, int stride) {
  if (stride <= 1) return camera;
  CameraIntrinsics out = camera;
  const double s = 1.0 / stride;
  out.width = camera.width / stride;
  out.height = camera.height / stride;
  out.fx = camera.fx * s;
  out.fy = camera.fy * s;
  out.cx = camera.cx * s;
  out.cy = camera.cy * s;
  return out;
}

}  // namespace stem
