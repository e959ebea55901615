#pragma once
// Row-major images owned by value. Depth is metres along the optical axis (z of C); labels are
// segmentation values (0 = background, label index + 1 otherwise, see labels.h).

#include <cstdint>
#include <vector>

#include "stem/core/error.h"

namespace stem {

template <typename Pixel>
class Image {
 public:
  Image() = default;
  Image(int width, int height, Pixel fill = Pixel{})
      : width_(width), height_(height), pixels_(checkedSize(width, height), fill) {}

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return pixels_.empty(); }
  std::size_t size() const { return pixels_.size(); }

  Pixel& at(int u, int v) {
    STEM_ASSERT(contains(u, v), "pixel outside image");
    return pixels_[static_cast<std::size_t>(v) * width_ + u];
  }
  const Pixel& at(int u, int v) const {
    STEM_ASSERT(contains(u, v), "pixel outside image");
    return pixels_[static_cast<std::size_t>(v) * width_ + u];
  }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width_ && v < height_; }
  bool sameShape(int width, int height) const { return width_ == width && height_ == height; }
  template <typename Other>
  bool sameShape(const Image<Other>& other) const {
    return sameShape(other.width(), other.height());
  }

  Pixel* data() { return pixels_.data(); }
  const Pixel* data() const { return pixels_.data(); }
  std::vector<Pixel>& pixels() { return pixels_; }
  const std::vector<Pixel>& pixels() const { return pixels_; }

 private:
  static std::size_t checkedSize(int width, int height) {
    if (width < 0 || height < 0) fail("Image: negative size ", width, " x ", height);
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<Pixel> pixels_;
};

/// Depth along the optical axis [m]; 0, negative, NaN or inf means "no return".
using DepthImage = Image<float>;
/// Segmentation values: 0 = background, otherwise label index + 1.
using LabelImage = Image<std::uint16_t>;
/// Per-pixel integer priority in [1, p_max]; 0 = no semantic label.
using PriorityMask = Image<std::uint8_t>;

}  // namespace stem
