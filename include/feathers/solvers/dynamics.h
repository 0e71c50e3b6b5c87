// Rachis dynamics: each rachis is a short chain of particles pinned at its
// follicle and pulled toward the groomed (rest-shaped) rachis of the frame,
// simulated by position-based dynamics with sub-steps. The follicle holds
// the chain's first segment as groomed (with 3 or more particles, particle 1
// follows its goal exactly) and the fitted rachis leaves the skin in the
// groomed direction, so that inertia bends the rachis rather than swinging
// it about its root when the skin moves fast. Plus a versioned state
// cache, so that frames simulated once in order can be generated later in any
// order, and a temporal-coherence helper for the follicle frame.
//
// Units: lengths and positions in scene units, times in seconds (so gravity
// and wind are accelerations in scene units per second squared). Everything is
// deterministic: fixed iteration order, no threads, no global random state;
// the same inputs give bit-identical results.
#pragma once

#include "feathers/core/bezier.h"
#include "feathers/io/solver_settings.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The state of every rachis chain, per follicle id.
///
/// Invariants after step(): size() chains, in the order of the ids given;
/// each chain has settings().particles particles, the root particle exactly
/// at its target's root, consecutive particles exactly (up to round-off) at
/// the distances of the goals; every position and velocity finite.
class RachisDynamics {
 public:
  static constexpr int kMaxParticles = kMaxDynamicsParticles;
  static constexpr int kMaxSubsteps = kMaxDynamicsSubsteps;
  /// Version of the state cache format written by serialize().
  static constexpr std::uint32_t kCacheVersion = 1;
  /// Largest displacement of a particle relative to its root in one
  /// sub-step, and largest relative speed times the sub-step, as a fraction
  /// of its segment's length: keeps a jerk of the skin from exploding.
  static constexpr float kMaxStepFraction = 0.5f;
  static constexpr std::size_t npos = std::size_t(-1);

  explicit RachisDynamics(const DynamicsSettings& settings = DynamicsSettings());

  /// Advance every chain by dt seconds (> 0) to the targets of the new
  /// frame. ids, target_rachises and stiffness have one entry per follicle
  /// (ids unique; stiffness in [0, 1]: 1 follows the target rigidly, 0 hangs
  /// freely; in between the goal spring has a natural frequency of
  /// 2 Hz * s / (1 - s)). Over the step the goals move linearly from the
  /// previous targets to the new ones. A follicle seen for the first time
  /// starts at rest on its target; one no longer listed is forgotten.
  /// Throws std::invalid_argument on mismatched sizes, duplicate ids, a bad
  /// dt or stiffness, or a non-finite target (naming the index and id).
  void step(const std::vector<std::uint64_t>& ids, const std::vector<Cubic3>& target_rachises,
            const std::vector<float>& stiffness, float dt);

  /// The simulated rachis of chain i (i < size()): a cubic Bezier fitted to
  /// the particles by least squares with fixed ends (root exactly at the
  /// follicle point, tip at the last particle), each particle at the
  /// parameter of its goal on the target, with a weak pull of the inner
  /// control points toward the target's handles turned and scaled with the
  /// chord (what decides them for 2 or 3 particles). A chain at rest on a
  /// target gives back that target up to round-off.
  Cubic3 rachis(std::size_t i) const;

  std::size_t size() const { return ids_.size(); }
  const std::vector<std::uint64_t>& ids() const { return ids_; }
  /// Index of the chain of a follicle id, or npos.
  std::size_t find(std::uint64_t id) const;

  /// Particle k (0 = root) of chain i: position, velocity, goal (the point
  /// of the last target at equal arc length k / (particles - 1)), and the
  /// target of the last step.
  const glm::vec3& position(std::size_t i, int k) const { return x_[at(i, k)]; }
  const glm::vec3& velocity(std::size_t i, int k) const { return v_[at(i, k)]; }
  const glm::vec3& goal(std::size_t i, int k) const { return goal_[at(i, k)]; }
  const Cubic3& target(std::size_t i) const { return targets_[i]; }

  /// Stiffness (per unit mass) of the goal spring, 1/s^2, for a feather
  /// stiffness s in [0, 1]; infinite at s = 1.
  static double goal_spring(float stiffness);

  const DynamicsSettings& settings() const { return settings_; }
  /// Seconds simulated so far (the time of the turbulence).
  double time() const { return time_; }
  /// The number of the frame the state holds: step() adds one, set_frame()
  /// names it (the caller's frame number, written by save()).
  std::int64_t frame() const { return frame_; }
  void set_frame(std::int64_t frame) { frame_ = frame; }

  /// The wind acceleration at a point and time (scene units / s^2).
  glm::vec3 wind(const glm::vec3& p, double t) const;

  /// The whole state (settings, frame, time, per chain its id, target,
  /// positions and velocities) as bytes, little-endian: magic "FTHRDYN1",
  /// version, particles, count, frame, time, settings, chains, then an
  /// FNV-1a 64 checksum of all the bytes before it (the state cache's
  /// format; frames/dynamics_cache.h writes and reads the files).
  std::string serialize() const;

  /// A state from the bytes serialize() gave; stepping it on gives
  /// bit-identical results to a run that never stopped. Throws InputError
  /// starting with `name` (the file they came from) and saying what is
  /// wrong: too short, bad magic, wrong version, invalid settings,
  /// truncated, trailing bytes, checksum mismatch, non-finite data or
  /// duplicate ids.
  static RachisDynamics deserialize(const std::string& data, const std::string& name);

 private:
  std::size_t at(std::size_t i, int k) const {
    return i * std::size_t(settings_.particles) + std::size_t(k);
  }
  void derive_goals(std::size_t i);
  glm::vec3 turbulence(const glm::vec3& p, double t) const;

  DynamicsSettings settings_;
  glm::vec3 wind_unit_{0.0f};
  // The turbulence's waves: per component and wave, wave vector,
  // angular frequency and phase.
  struct Wave {
    glm::vec3 k;
    double omega, phase;
  };
  static constexpr int kWaves = 3;
  Wave waves_[3][kWaves]{};

  std::int64_t frame_ = 0;
  double time_ = 0.0;
  std::vector<std::uint64_t> ids_;
  std::unordered_map<std::uint64_t, std::size_t> index_;
  std::vector<Cubic3> targets_;
  std::vector<glm::vec3> x_, v_;
  // Derived from the targets (not saved): goal positions, goal parameters
  // on the target, goal segment lengths (seg_[at(i, k)] is from k-1 to k).
  std::vector<glm::vec3> goal_;
  std::vector<float> param_, seg_;
};

/// The follicle tangent of this frame limited to turn at most
/// max_turn_degrees (>= 0; 180 or more: no limit) about the unit normal from
/// the previous frame's tangent, against flicking where the UV tangent
/// changes fast. Both tangents are first projected perpendicular to the
/// normal; the result is a unit vector perpendicular to the normal, the
/// projected tangent itself when it turned less than the limit, else the
/// projected previous tangent turned by the limit toward it. When the
/// previous tangent is degenerate (zero, non-finite or along the normal) the
/// projected tangent is returned; when the tangent is, the projected
/// previous one. The caller recomputes bitangent = cross(normal, tangent).
/// Throws std::invalid_argument on a negative or NaN limit.
glm::vec3 coherent_tangent(const glm::vec3& previous_tangent, const glm::vec3& tangent,
                           const glm::vec3& normal, float max_turn_degrees);

/// The angle between two vectors of any length, in degrees (0 .. 180): the
/// atan2 of the length of their cross product and their dot, accurate for
/// small and large angles alike. 0 when either is zero.
float degrees_between(const glm::vec3& a, const glm::vec3& b);

/// The largest angle, in degrees, between the root directions (unit tangents
/// at t = 0) of a[i] and b[i] over all i: how far any rachis root turned
/// between two frames. 0 for empty lists; std::invalid_argument when the
/// sizes differ.
float max_turn_degrees_between(const std::vector<Cubic3>& a, const std::vector<Cubic3>& b);

/// The largest twist, in degrees, of a feather about its own rachis between
/// two frames, over all i: the up vector na[i] (the skin normal its vane is
/// built from) carried by the least rotation that takes the root tangent of
/// a[i] to that of b[i], against nb[i], both projected on the plane
/// perpendicular to b[i]'s root tangent. A feather that only swings (its
/// vane following the rachis) twists 0; one whose vane rolls about its
/// rachis twists by the roll. Pairs whose up vector lies along the tangent
/// are skipped. 0 for empty lists; std::invalid_argument when sizes differ.
float max_twist_degrees_between(const std::vector<Cubic3>& a, const std::vector<glm::vec3>& na,
                                const std::vector<Cubic3>& b, const std::vector<glm::vec3>& nb);

FEATHERS_NAMESPACE_END
}  // namespace feathers
