// Image output of the preview: OpenEXR (half RGBA) and PNG (8-bit RGBA,
// zlib-compressed).
#include "feathers/preview/preview.h"

#include "feathers/io/exr.h"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace preview {

bool encode_exr(const Image& image, std::string& out, std::string& error) {
  if (image.rgba.size() < 4 * std::size_t(image.width) * std::size_t(image.height)) {
    error = "cannot encode OpenEXR: the image holds too few pixels";
    return false;
  }
  return encode_rgba_exr(image.rgba.data(), image.width, image.height, out, error);
}

namespace {

void put32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s.push_back(char((v >> (8 * k)) & 0xff));
}

void chunk(std::string& png, const char type[4], const std::string& data) {
  put32(png, std::uint32_t(data.size()));
  std::string body(type, 4);
  body += data;
  png += body;
  const uLong crc =
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(body.data()), uInt(body.size()));
  put32(png, std::uint32_t(crc));
}

std::uint8_t srgb8(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  const float e = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return std::uint8_t(std::lround(e * 255.0f));
}

}  // namespace

void encode_png(const Image& image, std::string& out) {
  const std::size_t w = std::size_t(image.width), h = std::size_t(image.height);
  // Rows of filter type 1 (Sub): each byte less the one 4 bytes before it.
  std::string raw;
  raw.reserve(h * (1 + 4 * w));
  std::vector<std::uint8_t> row(4 * w);
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      const float* c = image.at(int(x), int(y));
      const float a = std::clamp(c[3], 0.0f, 1.0f);
      const float k = a > 0.0f ? 1.0f / a : 0.0f;
      for (int i = 0; i < 3; ++i) row[4 * x + std::size_t(i)] = srgb8(c[i] * k);
      row[4 * x + 3] = std::uint8_t(std::lround(a * 255.0f));
    }
    raw.push_back(char(1));
    for (std::size_t i = 0; i < row.size(); ++i)
      raw.push_back(char(std::uint8_t(row[i] - (i >= 4 ? row[i - 4] : 0))));
  }
  uLongf size = compressBound(uLong(raw.size()));
  std::string z(size, '\0');
  compress2(reinterpret_cast<Bytef*>(&z[0]), &size, reinterpret_cast<const Bytef*>(raw.data()),
            uLong(raw.size()), 9);
  z.resize(size);

  out.assign("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put32(ihdr, std::uint32_t(w));
  put32(ihdr, std::uint32_t(h));
  ihdr += std::string("\x08\x06\x00\x00\x00", 5);  // 8 bits, RGBA, deflate, filters, no interlace
  chunk(out, "IHDR", ihdr);
  chunk(out, "IDAT", z);
  chunk(out, "IEND", std::string());
}

}  // namespace preview
FEATHERS_NAMESPACE_END
}  // namespace feathers
