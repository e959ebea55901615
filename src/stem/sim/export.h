#pragma once
// Writing simulator output: PNG images (8-bit grey or RGB, uncompressed deflate, no dependency)
// and Wavefront OBJ export of a scene (one `o` group per object).

#include <cstdint>
#include <string>
#include <vector>

#include "stem/core/image.h"
#include "stem/sim/scene.h"

namespace stem::sim {

/// Writes `pixels` (row-major, `channels` = 1 grey or 3 RGB bytes per pixel). Throws stem::Error
/// naming the file on I/O failure or inconsistent sizes.
void writePng(const std::string& path, int width, int height, int channels,
              const std::vector<std::uint8_t>& pixels);
/// Depth as grey: 0 m black ... max_depth_m white; no return (0, inf, NaN) is black.
std::vector<std::uint8_t> depthToGrey(const DepthImage& depth, double max_depth_m);
/// Segmentation values as RGB: background black, each value a fixed distinct colour.
std::vector<std::uint8_t> labelsToRgb(const LabelImage& labels);
/// Writes the scene's triangles as OBJ (metres, world frame), one group per object named
/// "<name>[<label>]".
void writeObj(const Scene& scene, const std::string& path);

}  // namespace stem::sim
