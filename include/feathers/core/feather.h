// The feather model: a rachis, control barbs on each side, and attributes.
//
// No Ri, no I/O. A feather is what ribgen computes per follicle per frame and
// what the payload carries to feather_detail; the DSO grows the barbs between
// the control barbs at render time (see expand.h).
#pragma once

#include "feathers/core/bezier.h"

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Hard limits of the model. Inputs beyond them are refused, never clamped.
struct Limits {
  /// Control barbs on one side of a feather (at least 2 to interpolate).
  static constexpr int kMaxControlBarbs = 8;
  /// Motion samples (shutter times) per payload.
  static constexpr int kMaxMotionSamples = 16;
  /// Barbs on one side of one feather at full detail.
  static constexpr int kMaxBarbsPerSide = 20000;
  /// Feathers in one payload.
  static constexpr int kMaxFeathersPerPayload = 100000;
  /// Barbs one payload may grow at full detail, counted once per motion
  /// sample (bounds the memory of one Subdivide to a few hundred MB).
  static constexpr long long kMaxBarbSamplesPerPayload = 4LL << 20;
  /// Largest magnitude of any coordinate, width or density: beyond it the
  /// arithmetic of expansion and bounds could overflow single precision.
  static constexpr float kMaxMagnitude = 1e15f;
  /// Shortest rachis arc length (in any scene unit, a feather shorter than a
  /// millionth of it is a mistake); it keeps every length the expansion
  /// divides by well inside single precision.
  static constexpr float kMinRachisLength = 1e-6f;
  /// Pattern files one payload may name.
  static constexpr int kMaxPatternsPerPayload = 256;
  /// Bytes of one pattern file path.
  static constexpr int kMaxPatternPathLength = 4096;
};

/// The sides of the vane, looking down the rachis from root to tip with the
/// skin normal up: left is -side, right is +side of the rachis frame.
enum Side : int { kLeft = 0, kRight = 1 };

/// Default rachis parameters of the control barbs: 0.2, 0.3, 0.8 and 1.0,
/// as in the "Start to Finish Feathers Solution" feather pipeline.
inline constexpr std::array<float, 4> kDefaultControlParams = {0.2f, 0.3f, 0.8f, 1.0f};

/// Where the control barbs of one side sit on the rachis.
struct ControlParams {
  int count = 0;                                   ///< 2 ..  Limits::kMaxControlBarbs
  std::array<float, Limits::kMaxControlBarbs> t{};  ///< strictly increasing, in [0, 1]
};

/// The geometry of a feather at one motion sample.
struct FeatherPose {
  Cubic3 rachis{};  ///< root first
  /// Control barbs per side, root CV first; barbs[s][k] belongs at
  /// rachis parameter params[s].t[k]. Only the first params[s].count are used.
  std::array<std::array<Cubic3, Limits::kMaxControlBarbs>, 2> barbs{};
  glm::vec3 skin_normal{0.0f, 1.0f, 0.0f};  ///< unit skin normal at the root
};

/// One feather.
struct Feather {
  std::uint64_t id = 0;          ///< stable across frames (ribgen's follicle id)
  float barb_density = 0.0f;     ///< barbs per unit of rachis arc length, per side
  float barb_width_root = 0.0f;  ///< width of a barb at its root
  float barb_width_tip = 0.0f;   ///< width of a barb at its tip
  float rachis_width_root = 0.0f;
  float rachis_width_tip = 0.0f;
  glm::vec3 color{1.0f};            ///< base colour (linear RGB)
  std::array<ControlParams, 2> params{};  ///< per side
  /// Index into FeatherSet::patterns of the feather's pigmentation pattern,
  /// or -1 for none (the feather is its base colour).
  std::int32_t pattern = -1;
  std::vector<FeatherPose> poses;  ///< one per motion sample of the set, at least one
};

/// Several feathers that travel in one payload and share its motion samples.
struct FeatherSet {
  std::vector<float> times{0.0f};  ///< shutter times; size() == poses per feather
  bool ribbons = true;   ///< emit N so that barbs lie in the vane (else face the camera)
  float lod = 1.0f;      ///< barbs per side per pixel of rachis length on screen
  /// Pattern files (pattern.h) the feathers refer to by index: at most
  /// Limits::kMaxPatternsPerPayload, each 1 .. Limits::kMaxPatternPathLength
  /// bytes with no control character (bytes below 0x20, or 0x7f).
  std::vector<std::string> patterns;
  std::vector<Feather> feathers;

  int samples() const { return int(times.size()); }
};

/// Why a feather (or set) is not valid, or empty when it is.
std::string validate(const Feather& f, int samples);
std::string validate(const FeatherSet& s);
/// Why a pattern file path is not valid for FeatherSet::patterns, or empty.
std::string validate_pattern_path(std::string_view path);

FEATHERS_NAMESPACE_END
}  // namespace feathers
