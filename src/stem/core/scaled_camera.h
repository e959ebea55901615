#pragma once
// Intrinsics of sub-sampled images (render stride, CameraInfo binning).

#include "stem/core/camera.h"

namespace stem {

/// Intrinsics of images sampled at 1/stride resolution: pixel k of the small image is pixel
/// k * stride of the full one (fx, fy, cx, cy scaled by 1/stride, sizes divided). stride <= 1
/// returns `camera`. Used by the simulator (render stride) and the ROS node (CameraInfo binning).
CameraIntrinsics scaledCamera(const CameraIntrinsics& camera, int stride);

}  // namespace stem
