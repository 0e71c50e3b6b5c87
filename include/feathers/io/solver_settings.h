// The solvers' settings as a groom holds them: plain values that the groom
// reader fills in and checks, and that the solvers (feathers_solvers) take.
// docs/groom.md gives each key's range and default.
#pragma once

#include "feathers/core/version.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The barbs per side of the sheets the interpenetration solver sees: the
/// default and the most.
inline constexpr int kDefaultSheetBarbs = 12;
inline constexpr int kMaxSheetBarbs = 64;

/// The most particles per rachis chain (root included) and sub-steps per
/// step of the rachis dynamics.
inline constexpr int kMaxDynamicsParticles = 64;
inline constexpr int kMaxDynamicsSubsteps = 1000;

/// Settings of the simulation. The constructor of RachisDynamics refuses
/// (std::invalid_argument) values outside the ranges below.
struct DynamicsSettings {
  /// When false, step() puts every chain at rest on its target.
  bool enabled = true;
  /// Particles per chain, root included: 2 .. kMaxDynamicsParticles.
  int particles = 4;
  /// Sub-steps per step(): 1 .. kMaxDynamicsSubsteps.
  int substeps = 8;
  /// Fraction in [0, 1] of a particle's velocity relative to its root lost
  /// over every 1/frame_rate seconds (independent of dt and sub-steps).
  float damping = 0.1f;
  /// Acceleration of gravity, scene units / s^2.
  glm::vec3 gravity{0, -9.8f, 0};
  /// Direction of the wind (normalised internally; zero means no wind).
  glm::vec3 wind_direction{1, 0, 0};
  /// Acceleration of the wind along its direction, scene units / s^2 (>= 0).
  float wind_strength = 0;
  /// Amplitude (>= 0, relative to wind_strength) of the gusts: a smooth
  /// vector noise in space and time, each component in [-1, 1], added to
  /// the wind direction. Its waves have wavelengths of about 4 to 12 scene
  /// units and periods of about 2 to 6 seconds; their directions, speeds and
  /// phases come from `seed`. Sampled once per particle per step (where the
  /// particle starts, at the middle of the step), as the wind changes over
  /// seconds rather than sub-steps.
  float wind_turbulence = 0;
  /// Frames per second (> 0): the unit of time of `damping`, and what a
  /// caller stepping one frame passes as dt = 1 / frame_rate.
  float frame_rate = 24;
  /// Seed of the turbulence.
  std::uint64_t seed = 1;
};

/// The stages that make feathers behave; each can be switched off.
struct SolverSettings {
  bool barbs = true;           ///< keep control-barb CVs outside the skin
  float skin_offset = 0.01f;   ///< how far outside, as a fraction of the rachis length
  bool interpenetration = false;
  /// The gap kept between layered feathers (InterpenetrationOptions::gap),
  /// scene units; 0: from the feathers' size.
  float interpenetration_gap = 0.0f;
  int interpenetration_iterations = 64;
  /// Barbs a side of the sheets it sees (InterpenetrationOptions::sheet_barbs).
  int interpenetration_sheet_barbs = kDefaultSheetBarbs;
  /// Caps of what interpenetration may lift a rachis (fraction of its
  /// length) and turn a barb (degrees) over all its rounds
  /// (InterpenetrationOptions::max_lift, max_barb_turn).
  float interpenetration_max_lift = std::numeric_limits<float>::infinity();
  float interpenetration_max_barb_turn = std::numeric_limits<float>::infinity();
  bool coherence = true;       ///< limit how far a follicle's frame turns in one frame
  float max_turn = 15.0f;      ///< degrees per frame, beyond the turn of the skin around the follicle
  /// Feathers follow the skin around them (patch_rotation from the rest
  /// shape carries their direction) rather than the UV frame under their
  /// root: where the skin twists and shears, as on a turning neck, they slide
  /// with it instead of swinging about their roots.
  bool slide = false;
  DynamicsSettings dynamics = [] {
    DynamicsSettings d;
    d.enabled = false;
    return d;
  }();                         ///< dynamics.enabled switches the simulation
  /// Steps at the first simulated frame before it is recorded, so that the
  /// feathers start settled under gravity instead of falling.
  int preroll = 24;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
