// What every RIB file of a frame writes alike, the beauty pass and each
// shadow pass: how the file opens (the search paths and FrameBegin) and the
// camera's transform. Private to feathers_frames.
#pragma once

#include "feathers/core/rib_writer.h"

#include <glm/vec3.hpp>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct RibgenOptions;

/// Option "searchpath" "string procedural" and "string shader" when the
/// options set them, "string archive" always (the archive search path, then
/// "&"), then FrameBegin frame.
void write_frame_begin(RibWriter& rib, const RibgenOptions& options, int frame);

/// World-to-camera for a camera at p whose right, up and forward axes are r,
/// u and f (orthonormal, left-handed as RenderMan's camera space), as the
/// row-vector matrix Transform takes.
void write_world_to_camera(RibWriter& rib, const glm::vec3& p, const glm::vec3& r,
                           const glm::vec3& u, const glm::vec3& f);

/// The three floats of v.
void write_vec(RibWriter& rib, const glm::vec3& v);

FEATHERS_NAMESPACE_END
}  // namespace feathers
