// The Clonal Mosaic model (MCLONE; Walter, Fournier and Reimers 1998, on 3D
// surfaces Walter, Fournier and Menevaux 2001) on the feather's pattern mesh.
//
// No Ri, no I/O. Deterministic: the same parameters, shape and seed give the
// same cells bit for bit, whatever the thread count.
//
// The model, per segment of the feather, stage after stage:
//  * Cells lie on the segment's closed mesh and carry a type (at most
//    kMaxPatternTypes). The first stage starts from `initial` cells placed
//    uniformly at random by area plus the `seeds` at given barb coordinates;
//    a later stage (a cascade) starts from the cells the previous one left,
//    and its seeds turn the cell nearest to each seed point into the seed's
//    type.
//  * Division. A cell of type k divides when its division time comes; the
//    time between two divisions is drawn around mitosis_time[k] (Gaussian
//    with relative spread `spread`, or exponential with that mean); every
//    cell counts as born at the start of a stage, so a type whose
//    mitosis_time exceeds the stage's time does not divide in it (with a
//    Gaussian law). mitosis_time <= 0 never divides. The daughter is put at a tenth
//    of the repulsion radius from its mother and takes type j != k with
//    probability switching[k][j] (the mother keeps her type). Divisions are
//    handled before each relaxation step, in cell order.
//  * Relaxation, rho steps per unit of time: every cell within
//    r = w_r * sqrt(area / cells) of cell i pushes it by
//      w_d * |1 - d / r| * (1 - adhesion[a][b]) * r * v,
//    v the unit vector from the other cell to it; all cells move at once from
//    the positions of the step's start, each along the surface: the push is
//    taken into the plane of the cell's triangle and followed across edges
//    into the neighbouring triangles (turned into each one's plane), so a
//    cell never leaves the mesh and flows over the feather's borders from
//    one face to the other. Anisotropy is a metric: lengths along the unit
//    direction dir count 1 / (1 + w_a) (area and r included), so the cells
//    settle (1 + w_a) times farther apart along dir than across it, and
//    clusters stretch along dir; the push, computed in that metric, is taken
//    back to rest space (its component along dir grows by 1 + w_a). Two cells whose
//    surface normals are more than 120 degrees apart (the two faces of the
//    thin feather) do not interact. Before the first stage, relax_steps
//    steps without adhesion even out the random start.
//  * Growth. The surface grows from its rest size to growth.x times wider
//    and growth.y times longer over the stage (linearly in time); distances
//    and the repulsion radius are measured on the grown surface, positions
//    are kept in rest space.
#pragma once

#include "feathers/core/hash.h"
#include "feathers/pattern/shape.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

inline constexpr int kMaxPatternTypes = 4;
inline constexpr int kMaxPatternSegments = 8;
inline constexpr int kMaxPatternStages = 8;
inline constexpr std::uint32_t kMaxPatternCells = 1000000;

enum class DivisionLaw : int { kGaussian = 0, kExponential = 1 };

/// A cell placed at barb coordinates (see rest_point()).
struct PatternSeed {
  int type = 0;
  int side = kLeft;
  float t = 0.5f;
  float s = 0.0f;
};

/// One simulation of a cascade. Invariants: time >= 0, rho > 0, w_r > 0,
/// adhesion in [0, 1] and symmetric, every row of switching sums to <= 1.
struct PatternStage {
  float time = 30.0f;   ///< duration, in units of mitosis_time
  float rho = 18.0f;    ///< relaxation steps per unit of time
  float w_r = 3.0f;     ///< repulsion radius factor
  float w_d = 0.1f;     ///< repulsion weight
  float w_a = 0.0f;     ///< anisotropy weight, > -0.9
  glm::vec3 anisotropy_dir{1.0f, 0.0f, 0.0f};  ///< rest space, projected on the surface
  glm::vec2 growth{1.0f, 1.0f};               ///< final size / rest size, across and along
  DivisionLaw law = DivisionLaw::kGaussian;
  float spread = 0.1f;  ///< Gaussian: standard deviation / mean
  std::array<float, kMaxPatternTypes> mitosis_time{};  ///< mean time between divisions
  std::array<std::array<float, kMaxPatternTypes>, kMaxPatternTypes> adhesion{};
  std::array<std::array<float, kMaxPatternTypes>, kMaxPatternTypes> switching{};
  std::array<int, kMaxPatternTypes> initial{};  ///< random cells per type (first stage)
  std::vector<PatternSeed> seeds;
};

/// The part of the feather from rachis parameter `begin` to the next
/// segment's begin (or 1), with its own cascade. Invariant: 1..kMaxPatternStages stages.
struct PatternSegment {
  float begin = 0.0f;
  std::vector<PatternStage> stages;
};

/// Everything one pattern is made from. Invariants: 1..kMaxPatternTypes
/// colours; 1..kMaxPatternSegments segments, the first beginning at 0 and
/// strictly increasing; validate_params() is empty.
struct PatternParams {
  std::vector<glm::vec3> colors;  ///< linear RGB per type
  std::vector<PatternSegment> segments;
  MeshSettings mesh;
  int relax_steps = 20;  ///< initial relaxation without adhesion
};

/// Why the parameters are unusable (naming the field), or empty.
std::string validate_params(const PatternParams& p);

/// A cell of a pattern, in rest space. Invariants: type < colour count,
/// segment < segment count; position finite.
struct PatternCell {
  glm::vec3 position{0.0f};
  std::uint8_t type = 0;
  std::uint8_t segment = 0;
};

/// What a simulation leaves, per segment in order.
struct SimulationResult {
  std::vector<PatternCell> cells;
  std::vector<float> segment_begin;  ///< one per segment, the first 0
  float area = 0.0f;                 ///< rest area of all segment meshes
};

/// Runs every segment's cascade. Requires validate_params(p) to be empty.
/// threads <= 1 runs on the calling thread; the result does not depend on it.
SimulationResult simulate_mclone(const PatternParams& p, const PatternShape& shape,
                                 std::uint64_t seed, int threads = 1);

/// Small deterministic random numbers (splitmix64), identical on every
/// platform and standard library.
class PatternRandom {
 public:
  explicit PatternRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() { return splitmix64(state_); }
  /// Uniform in [0, 1).
  double uniform() { return unit_interval(next()); }
  /// Approximately standard normal: the sum of twelve uniform() less six
  /// (no library distribution, no transcendental function).
  double normal();

 private:
  std::uint64_t state_;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
