// Growing a feather at a follicle in one frame: the skin frame there, the
// rachis from the grooming attributes, the control barbs along it.
#pragma once

#include <cstdint>

#include "feathers/core/feather.h"
#include "feathers/io/groom.h"
#include "feathers/io/mesh.h"
#include "feathers/solvers/placement.h"

#include <glm/mat3x3.hpp>

#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The skin at a follicle: the surface point, the smooth normal
/// (interpolated vertex normals), and the +u tangent of the UV
/// parameterisation made perpendicular to that normal, so a feather keeps its
/// direction on the skin as the skin stretches. bitangent = cross(normal, tangent).
struct SkinFrame {
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f, 1.0f, 0.0f};
  glm::vec3 tangent{1.0f, 0.0f, 0.0f};
  glm::vec3 bitangent{0.0f, 0.0f, 1.0f};
};

SkinFrame skin_frame(const Mesh& mesh, const std::vector<glm::vec3>& points,
                     const std::vector<glm::vec3>& vertex_normals, const Follicle& f);

/// `current` turned back toward `previous` so that the frame (normal and
/// tangent together) rotates by at most max_turn degrees from one frame to
/// the next: where the skin creases and its normals flip, a feather's frame
/// follows over several frames instead of flicking. The position is
/// current's.
SkinFrame coherent_frame(const SkinFrame& previous, const SkinFrame& current, float max_turn);

/// The skin around each of `centres` (rest positions of follicles): the
/// indices of the rest points within radii[i] of centre i, or the
/// kPatchMinimum nearest when fewer lie that close, in increasing index.
/// Its summed vertex normals (patch_normal) turn with the skin as a whole,
/// not with a crease inside it. Throws std::invalid_argument when the sizes
/// differ or there are no points.
inline constexpr std::size_t kPatchMinimum = 8;
std::vector<std::vector<std::uint32_t>> skin_patches(const std::vector<glm::vec3>& rest_points,
                                                     const std::vector<glm::vec3>& centres,
                                                     const std::vector<float>& radii);

/// The unit sum of the vertex normals of a patch ((0, 1, 0) when they cancel).
glm::vec3 patch_normal(const std::vector<glm::vec3>& vertex_normals,
                       const std::vector<std::uint32_t>& patch);

/// f's axes (normal, tangent, bitangent) turned by the least rotation that
/// takes the unit vector `from` to `to` (none when they are opposite): where
/// the skin around a follicle carried its frame. The position is f's.
SkinFrame carried_frame(const SkinFrame& f, const glm::vec3& from, const glm::vec3& to);

/// v turned by the least rotation that takes unit `from` to unit `to`.
glm::vec3 carried(const glm::vec3& v, const glm::vec3& from, const glm::vec3& to);

/// The rotation that best carries the skin around a follicle from one shape
/// to another (points and vertex normals of the same mesh, over the patch's
/// vertices): the rotation R that minimises the summed squared distances
/// between R (p - centre) and their new places, each vertex counted twice,
/// at its point and at its point lifted by `scale` along its normal, so that
/// a flat patch has one (the rotational part of the polar decomposition of
/// their cross-covariance). Identity when the patch is empty, degenerate or
/// mirrored, or `scale` is not positive and finite.
glm::mat3 patch_rotation(const std::vector<glm::vec3>& from_points,
                         const std::vector<glm::vec3>& from_normals,
                         const std::vector<glm::vec3>& to_points,
                         const std::vector<glm::vec3>& to_normals,
                         const std::vector<std::uint32_t>& patch, float scale);

/// `local` (the skin frame at the follicle now) with its tangent turned to
/// follow the skin around the follicle rather than the UV frame under it:
/// rest's tangent carried by `rotation` (patch_rotation from the rest shape)
/// and made perpendicular to local's normal; local's own when that is
/// degenerate. The position and normal are local's: the feather still
/// grows from the skin under it.
SkinFrame slid_frame(const SkinFrame& local, const SkinFrame& rest, const glm::mat3& rotation);

/// The rachis in a skin frame: it leaves the skin in the direction `polar`
/// degrees about the normal from the tangent (toward the bitangent), rising
/// `inclination` degrees above the tangent plane, and bends toward the skin
/// along a circular arc that turns by `curvature` degrees over its `length`.
Cubic3 groom_rachis(const SkinFrame& skin, float length, float inclination, float polar,
                    float curvature);

/// The grooming attributes of a system at a UV, clamped to their documented
/// ranges (maps can hold any value).
struct GroomValues {
  float length, inclination, polar, roll, curvature, stiffness, layer;
  float barbs, barb_width_root, barb_width_tip, rachis_width_root, rachis_width_tip;
  glm::vec3 color;
};
GroomValues groom_values(const FeatherSystem& system, const glm::vec2& uv);

/// The feather a system grows at a follicle (one pose, at the skin frame):
/// rachis, control barbs of the system's vane shape rolled by `roll` about
/// the rachis, widths scaled by the length, barb density from the barb count
/// and the vane's arc length, colour from the colour map, skin normal for
/// shading, and the follicle's id.
/// With `rachis`, the feather grows along that rachis (e.g. one from the
/// dynamics) instead of the groomed one.
Feather groom_feather(const FeatherSystem& system, const Follicle& f, const SkinFrame& skin,
                      const Cubic3* rachis = nullptr);

FEATHERS_NAMESPACE_END
}  // namespace feathers
