#pragma once
// Shared fixtures of the planner tests: the camera mount, a small camera and the test map.

#include "stem/core/camera.h"
#include "stem/core/grid.h"
#include "stem/core/types.h"

namespace stem::planner::test {

/// Camera mount: optical frame (z forward, x right, y down) on a body that is x forward, z up.
inline Transform mount() {
  Transform T = Transform::Identity();
  Mat3 R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.linear() = R;
  return T;
}

/// D455 intrinsics scaled to 106 x 60 (1/8), one ray per pixel with pixel_skip 1.
inline CameraIntrinsics smallCamera() {
  CameraIntrinsics c;
  c.fx /= 8;
  c.fy /= 8;
  c.cx /= 8;
  c.cy /= 8;
  c.width = 106;
  c.height = 60;
  return c;
}

inline const AlignedBox kMap{Vec3(-2, -4, -0.2), Vec3(10, 4, 2.0)};
inline const AlignedBox kBox{Vec3(-2, -4, 0), Vec3(10, 4, 1.8)};

}  // namespace stem::planner::test
