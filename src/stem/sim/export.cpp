#include "stem/sim/export.h"

#include <array>
#include <cmath>
#include <fstream>

#include "stem/core/error.h"

namespace stem::sim {

namespace {

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

void chunk(std::vector<std::uint8_t>& png, const char* type,
           const std::vector<std::uint8_t>& data) {
  putU32(png, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  putU32(png, crc32(png.data() + start, png.size() - start));
}

}  // namespace

void writePng(const std::string& path, int width, int height, int channels,
              const std::vector<std::uint8_t>& pixels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3)) {
    fail(path, ": writePng: bad size ", width, " x ", height, " x ", channels);
  }
  const std::size_t row = static_cast<std::size_t>(width) * channels;
  if (pixels.size() != row * static_cast<std::size_t>(height))
    fail(path, ": writePng: pixel count mismatch");
  // Raw scanlines with filter byte 0, then zlib with stored (uncompressed) deflate blocks.
  std::vector<std::uint8_t> raw;
  raw.reserve((row + 1) * height);
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), pixels.begin() + static_cast<std::ptrdiff_t>(y * row),
               pixels.begin() + static_cast<std::ptrdiff_t>((y + 1) * row));
  }
  std::vector<std::uint8_t> z{0x78, 0x01};
  for (std::size_t pos = 0; pos < raw.size() || pos == 0;) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + n >= raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(n & 0xFF));
    z.push_back(static_cast<std::uint8_t>(n >> 8));
    z.push_back(static_cast<std::uint8_t>(~n & 0xFF));
    z.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xFF));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(pos),
             raw.begin() + static_cast<std::ptrdiff_t>(pos + n));
    pos += n;
    if (last) break;
  }
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t v : raw) {
    a = (a + v) % 65521;
    b = (b + a) % 65521;
  }
  putU32(z, (b << 16) | a);
  std::vector<std::uint8_t> png{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> header;
  putU32(header, static_cast<std::uint32_t>(width));
  putU32(header, static_cast<std::uint32_t>(height));
  header.insert(header.end(), {8, static_cast<std::uint8_t>(channels == 3 ? 2 : 0), 0, 0, 0});
  chunk(png, "IHDR", header);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", {});
  std::ofstream out(path, std::ios::binary);
  if (!out) fail(path, ": cannot open for writing");
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  if (!out) fail(path, ": write failed");
}

std::vector<std::uint8_t> depthToGrey(const DepthImage& depth, double max_depth_m) {
  std::vector<std::uint8_t> out(depth.size(), 0);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const float d = depth.pixels()[i];
    if (d > 0 && std::isfinite(d)) {
      out[i] = static_cast<std::uint8_t>(std::lround(255.0 * std::min(1.0, d / max_depth_m)));
    }
  }
  return out;
}

std::vector<std::uint8_t> labelsToRgb(const LabelImage& labels) {
  std::vector<std::uint8_t> out(labels.size() * 3, 0);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::uint32_t v = labels.pixels()[i];
    if (v == kBackground) continue;
    // Golden-ratio hue walk: distinct, fixed colours per value.
    const double h = std::fmod(v * 0.618033988749895, 1.0) * 6.0;
    const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
    double r = 0, g = 0, b = 0;
    switch (static_cast<int>(h)) {
      case 0:
        r = 1;
        g = x;
        break;
      case 1:
        r = x;
        g = 1;
        break;
      case 2:
        g = 1;
        b = x;
        break;
      case 3:
        g = x;
        b = 1;
        break;
      case 4:
        r = x;
        b = 1;
        break;
      default:
        r = 1;
        b = x;
        break;
    }
    out[3 * i] = static_cast<std::uint8_t>(55 + 200 * r);
    out[3 * i + 1] = static_cast<std::uint8_t>(55 + 200 * g);
    out[3 * i + 2] = static_cast<std::uint8_t>(55 + 200 * b);
  }
  return out;
}

void writeObj(const Scene& scene, const std::string& path) {
  std::ofstream out(path);
  if (!out) fail(path, ": cannot open for writing");
  out << "# stem scene '" << scene.name << "': " << scene.numTriangles()
      << " triangles, metres, world frame z up\n";
  for (const Vec3f& v : scene.vertices())
    out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  ObjectId current = kNoObject;
  for (std::size_t i = 0; i < scene.numTriangles(); ++i) {
    const ObjectId o = scene.tags()[i].object;
    if (o != current) {
      current = o;
      const SceneObject& obj = scene.object(o);
      out << "o " << obj.name;
      if (obj.label != kBackground) out << "[" << scene.labels().name(obj.label - 1u) << "]";
      out << "\n";
    }
    const auto& t = scene.triangles()[i];
    out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  if (!out) fail(path, ": write failed");
}

}  // namespace stem::sim
