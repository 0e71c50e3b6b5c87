// Painted maps: OpenEXR images read with the OpenEXR library and sampled
// bilinearly at a UV.
#pragma once

#include "feathers/core/input_error.h"

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// An image of float RGBA texels. UV (0, 0) is the bottom-left corner of the
/// image and (1, 1) the top-right (the EXR's first scanline is v = 1); texel
/// centres sit at ((i + 0.5) / width, 1 - (j + 0.5) / height). Sampling is
/// bilinear and clamps to the edge.
class TextureMap {
 public:
  /// Reads an OpenEXR file (scanline or tiled, any pixel type). Missing
  /// channels read as R = G = B = 0 and A = 1, except that a single-channel
  /// image (Y, or any one channel) fills R, G and B. Throws InputError naming
  /// the file on a missing, unreadable or corrupt file.
  static TextureMap load(const std::string& path);

  /// A map from texels in memory, row 0 at the top (v = 1).
  TextureMap(int width, int height, std::vector<glm::vec4> texels, std::string name = {});

  glm::vec4 sample(const glm::vec2& uv) const;
  /// The texel in column x of row y (row 0 at the top), both in range.
  const glm::vec4& texel(int x, int y) const {
    return texels_[std::size_t(y) * std::size_t(width_) + std::size_t(x)];
  }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::string& name() const { return name_; }

  /// Writes RGBA half-float OpenEXR (for the example and tests), atomically.
  void save(const std::string& path) const;

 private:
  int width_ = 0, height_ = 0;
  std::vector<glm::vec4> texels_;
  std::string name_;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
