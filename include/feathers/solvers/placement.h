// Follicles: where feathers grow, placed once on the rest frame and bound
// to a triangle and barycentric coordinates so that they ride the skin.
#pragma once

#include "feathers/io/groom.h"
#include "feathers/io/mesh.h"

#include <cstdint>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct Follicle {
  int triangle = 0;          ///< index into Mesh::triangles
  glm::vec3 barycentric{};   ///< weights of the triangle's corners, summing to 1
  glm::vec2 uv{};            ///< texture coordinates there
  std::uint64_t id = 0;      ///< stable: (system index << 40) | index within the system
};

/// Places a system's follicles on the rest mesh: blue-noise (Poisson-disk)
/// sampling over surface area whose local spacing is
/// spacing_factor * length(uv) / sqrt(density(uv)), restricted to the region,
/// plus the system's explicit UV follicles. Deterministic for the system's
/// seed, in a fixed order. Throws InputError when a map needs UVs the mesh
/// lacks, an explicit UV lies on no triangle, or the count would exceed
/// max_follicles.
std::vector<Follicle> place_follicles(const Mesh& mesh, const FeatherSystem& system,
                                      int system_index);

/// The point of the surface at a follicle for given vertex positions.
glm::vec3 follicle_position(const Mesh& mesh, const std::vector<glm::vec3>& points,
                            const Follicle& f);

FEATHERS_NAMESPACE_END
}  // namespace feathers
