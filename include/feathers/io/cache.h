// Animation caches: an OBJ sequence (one file per frame, named by a pattern
// such as bird.####.obj or bird.%04d.obj), or a rest OBJ plus a PC2 point
// cache. Every reader throws InputError naming the file, frame and element.
#pragma once

#include "feathers/core/input_error.h"
#include "feathers/io/mesh.h"

#include <memory>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Reads a Wavefront OBJ file: v, vt, f (v, v/vt, v//vn, v/vt/vn; negative
/// indices count back from the end), other statements ignored. Polygons with
/// more than three vertices are fanned into triangles. Throws InputError on
/// a missing file, a malformed or non-finite number, a face index out of
/// range, a face with fewer than 3 vertices, or faces that mix with and
/// without uvs.
Mesh read_obj(const std::string& path);

/// The file name of a frame: "####" (any run of #, zero-padded to its
/// length) or a printf "%0Nd" in the pattern is replaced by the frame
/// number. Throws InputError when the pattern has neither.
std::string frame_path(const std::string& pattern, int frame);

class AnimationCache {
 public:
  virtual ~AnimationCache() = default;

  /// Topology, uvs and rest positions.
  const Mesh& rest() const { return rest_; }

  /// Vertex positions at an integer frame. Thread-safe. Throws InputError on
  /// a missing frame, a vertex or face count that differs from the rest, a
  /// non-finite position.
  virtual std::vector<glm::vec3> positions(int frame) const = 0;

  /// Frames the cache holds, for messages and defaults.
  virtual int first_frame() const = 0;
  virtual int last_frame() const = 0;

  /// An OBJ sequence; its rest is the given rest frame of the sequence. The
  /// first and last frames are found by probing the files that exist.
  static std::unique_ptr<AnimationCache> obj_sequence(const std::string& pattern, int rest_frame);
  /// A rest OBJ plus a PC2 file (header "POINTCACHE2\0", int32 version 1,
  /// int32 points, float start frame, float sample rate, int32 samples, then
  /// samples x points x 3 little-endian floats). Sample s is at frame
  /// start + s * rate.
  static std::unique_ptr<AnimationCache> pc2(const std::string& rest_obj, const std::string& pc2);

 protected:
  Mesh rest_;
};

/// Writes a mesh as OBJ (v, vt, f) and positions for each frame as PC2, for
/// the example creature and the tests. Files are written atomically.
void write_obj(const std::string& path, const Mesh& mesh, const std::vector<glm::vec3>& points);
void write_pc2(const std::string& path, const std::vector<std::vector<glm::vec3>>& frames,
               float start_frame, float sample_rate);

FEATHERS_NAMESPACE_END
}  // namespace feathers
