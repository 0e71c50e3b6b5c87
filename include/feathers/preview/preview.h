// The preview: renders a RIB frame (as ribgen writes it, or a studio's scene
// header around it) through the real feather_detail DSO, without a RenderMan
// renderer.
//
// The RIB is interpreted as a renderer would: the camera from Format,
// ScreenWindow, Projection, Clipping and the transforms before WorldBegin;
// lights; attribute and transform blocks; ReadArchive; DelayedReadArchive
// opened only when its bound reaches the screen; Procedural "DynamicLoad"
// loaded with dlopen and called through ConvertParameters, Subdivide (with
// the bound's raster area as detail) and Free. Curves become ribbons (facing
// N when given, the camera otherwise), shaded with feathers::shading at their
// tessellation vertices (with Surface "feather"'s texture, when it is an
// OpenEXR image, looked up at the curves' s and t); polygons, meshes and
// spheres are shaded as skin (Surface "constant": Cs, unlit). The skin check
// draws the skin pure blue and counts the pixels where it shows.
// docs/preview.md lists every request and what the preview makes of it.
#pragma once

#include "feathers/core/version.h"
#include "feathers/preview/raster.h"

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace preview {

struct PreviewOptions {
  std::string procedural_path;  ///< what '@' means in a procedural search path
  std::string archive_path;     ///< what '@' means in an archive search path
  int width = 0, height = 0;    ///< 0: the RIB's Format
  int samples = 0;              ///< per pixel; 0: the RIB's PixelSamples x * y (16 without)
  int threads = 1;              ///< rasterising threads; 0: all cores
  /// Draws every primitive but curves (the skin) constant pure blue (0 0 1),
  /// unlit, and counts where it shows: PreviewStats' skin_pixels,
  /// covered_pixels and skin_sample_fraction.
  bool skin_check = false;
};

struct PreviewStats {
  std::size_t requests = 0;
  std::size_t archives_opened = 0;     ///< ReadArchive and DelayedReadArchive files read
  std::size_t archives_culled = 0;     ///< DelayedReadArchive bounds off screen, never opened
  std::size_t procedurals = 0;         ///< DynamicLoad procedurals subdivided
  std::size_t procedurals_culled = 0;  ///< off screen, never converted
  std::size_t procedurals_failed = 0;  ///< DSO not found, or payload refused
  std::size_t curves = 0;              ///< curves rasterised
  std::size_t triangles = 0;
  // With skin_check (0 without). A pixel belongs to the creature when a
  // sample of it is covered; it shows skin when more than half of its
  // covered samples have skin nearest.
  std::size_t covered_pixels = 0;     ///< the creature's pixels
  std::size_t skin_pixels = 0;        ///< of those, the pixels that show skin
  double skin_sample_fraction = 0.0;  ///< mean over the creature's pixels of skin / covered samples
  std::vector<std::string> opened;    ///< archive paths, in the order opened
  std::vector<std::string> warnings;  ///< "file:line: what", in order
};

/// The camera as a renderer derives it from the RIB's options.
struct Camera {
  int width = 640, height = 480;
  float pixel_aspect = 1.0f;
  bool perspective = false;
  float fov = 90.0f;  ///< degrees, across the smaller side of the screen window
  std::array<float, 4> screen{-4.0f / 3.0f, 4.0f / 3.0f, -1.0f, 1.0f};  ///< l r b t
  bool screen_given = false;
  float near = 1e-4f, far = 1e30f;

  /// Sets the screen window to RISpec's default for the frame aspect ratio
  /// (unless ScreenWindow gave one).
  void finish();
  /// Camera space (x right, y up, z forward) to raster (x right, y down,
  /// pixels); z must be > 0 for a perspective camera.
  glm::vec3 to_raster(glm::vec3 p) const;
  /// Whether the object-space box [x0 x1 y0 y1 z0 z1] under object_to_camera
  /// can reach the visible volume (false only when all eight corners lie
  /// outside one plane of the viewing frustum).
  bool visible(const glm::mat4& object_to_camera, const float bound[6]) const;
  /// The detail a renderer passes to Subdivide: the area in pixels of the
  /// raster-space box of the bound's eight corners, not clipped to the
  /// screen; RI_INFINITY (1e38) when a corner is not in front of the eye.
  float detail(const glm::mat4& object_to_camera, const float bound[6]) const;
};

/// Renders the RIB file at path into image. False, with error ("file:line:
/// what"), when the file or an archive it reads cannot be parsed, or the
/// file cannot be read; requests that the preview does not understand are
/// warned about once each in stats.warnings, and skipped.
bool render_preview(const std::string& path, const PreviewOptions& options, Image& image,
                    PreviewStats& stats, std::string& error);

/// The image as OpenEXR, half-float RGBA, scanline, ZIP-compressed
/// (encode_rgba_exr, io/exr.h). False, with error, when it holds fewer than
/// width x height pixels or OpenEXR refuses it.
bool encode_exr(const Image& image, std::string& out, std::string& error);

/// The image as an 8-bit RGBA PNG: colours un-premultiplied, clamped to
/// [0, 1] and sRGB-encoded; alpha linear.
void encode_png(const Image& image, std::string& out);

}  // namespace preview
FEATHERS_NAMESPACE_END
}  // namespace feathers
