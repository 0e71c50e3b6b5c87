// The preview's rasteriser: shaded triangles in raster space, binned into
// tiles and resolved with N coverage samples per pixel against a depth
// buffer.
//
// Raster space: x right, y down, in pixels; pixel (i, j) covers
// [i, i+1] x [j, j+1]. Depth is 1/z of camera space (larger is nearer), which
// interpolates linearly across a projected triangle. Colours are shaded at
// the vertices and interpolated (Gouraud), as the micropolygons of a
// renderer's grid are. Triangles are kept in groups (one curve, one face);
// tiles hold the groups that overlap them, in draw order, and each tile is
// rasterised on its own, so the image is the same for any thread count.
// Each triangle carries a flag, skin or not; on request the rasteriser
// counts, per pixel, the samples covered and those whose nearest triangle is
// skin (the preview's skin check).
#pragma once

#include "feathers/core/version.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace preview {

/// A shaded vertex in raster space.
struct RasterVertex {
  float x = 0, y = 0;  ///< raster position
  float invz = 0;      ///< 1 / camera-space z, > 0
  float r = 0, g = 0, b = 0;
};

/// Triangles in groups. Invariant: indices.size() is a multiple of 3, and
/// skin() has one flag per triangle; each
/// group covers whole triangles, contiguous and in order, and its box holds
/// every vertex of them.
class DrawList {
 public:
  struct Group {
    std::uint32_t first = 0, count = 0;  ///< triangles [first, first + count)
    float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };

  std::uint32_t add_vertex(const RasterVertex& v) {
    vertices_.push_back(v);
    return std::uint32_t(vertices_.size() - 1);
  }
  /// A triangle of the open group; skin: part of the skin (any primitive
  /// but a curve), which Coverage counts.
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, bool skin = false);
  /// Closes the triangles added since the last call into a group (none: no group).
  void end_group();

  const std::vector<RasterVertex>& vertices() const { return vertices_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }
  /// Per triangle: 1 when it is skin.
  const std::vector<std::uint8_t>& skin() const { return skin_; }
  const std::vector<Group>& groups() const { return groups_; }
  std::size_t triangles() const { return indices_.size() / 3; }

 private:
  std::vector<RasterVertex> vertices_;
  std::vector<std::uint32_t> indices_;
  std::vector<std::uint8_t> skin_;
  std::vector<Group> groups_;
  std::uint32_t open_ = 0;  ///< first triangle of the open group
};

/// An image: width x height pixels, RGBA floats, row 0 at the top. Colours
/// are premultiplied by alpha (coverage).
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgba;
  float* at(int x, int y) {
    return &rgba[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
  }
  const float* at(int x, int y) const {
    return &rgba[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
  }
};

struct RasterOptions {
  int width = 640, height = 480;
  int samples = 16;  ///< coverage samples per pixel, 1..256
  int threads = 1;   ///< 0: all cores
  int tile = 32;     ///< tile side in pixels
};

/// Per pixel (row 0 at the top), the samples that a triangle covers and,
/// of those, the samples whose nearest triangle is skin.
struct Coverage {
  int width = 0, height = 0;
  std::vector<std::uint16_t> covered, skin;
  std::size_t index(int x, int y) const {
    return std::size_t(y) * std::size_t(width) + std::size_t(x);
  }
};

/// Renders the list into image (resized, cleared to transparent black): per
/// sample, the nearest triangle covering it wins; a pixel is the mean of its
/// samples. Sample positions are a fixed low-discrepancy pattern, rotated per
/// pixel by a hash of its position: deterministic. With coverage, also
/// counts each pixel's covered and skin samples into it (resized); the
/// counts, as the image, are the same for any thread count and tile size.
void rasterize(const DrawList& list, const RasterOptions& options, Image& image,
               Coverage* coverage = nullptr);

}  // namespace preview
FEATHERS_NAMESPACE_END
}  // namespace feathers
