// Keeping a feather's control barbs out of the skin.
//
// Barbs grown from a rachis that lies close to the skin, or on a skin that
// bends toward the feather, can pass through the body. solve_barbs() pushes
// the control-barb CVs out along the skin's smooth normal; the rachis is left
// to dynamics and only counted. Where closed shells of the skin overlap, a CV
// inside one is pushed along the normal of that shell's nearest point, out of
// it (and then out of any other it is still in; see SkinQuery::closest()).
#pragma once

#include "feathers/core/feather.h"
#include "feathers/solvers/skin_query.h"

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// What solve_barbs() saw and did, summed over poses, sides and control
/// barbs. "Inside" is SkinQuery::inside() (strictly inside the skin).
struct BarbSolverStats {
  std::size_t cvs = 0;            ///< control-barb CVs examined (every CV but the root)
  std::size_t inside_before = 0;  ///< of them, inside the skin before solving
  std::size_t inside_after = 0;   ///< of them, inside the skin after solving
  std::size_t moved = 0;          ///< of them, changed by the solver
  std::size_t rachis_cvs = 0;     ///< rachis CVs examined (1..3 of each pose)
  std::size_t rachis_inside = 0;  ///< of them, inside the skin (never moved)
};

/// One pose's CVs as the last solve_barbs() left them, with what it found
/// at each, so that a solve of the same pose again, against the same skin
/// and offset, queries only the CVs that have moved since: a CV exactly
/// where the last solve left it, settled there, gets the same answer and
/// stays (a query's answer depends on the point and the skin alone).
/// ribgen keeps one per feather and motion sample through a frame's
/// interpenetration, which solves again every feather it moves.
struct BarbSolverMemo {
  static constexpr std::uint8_t kInside = 1, kSettled = 2;
  bool valid = false;   ///< set by the first solve that fills it
  float offset = 0.0f;  ///< the offset it was filled with (another starts it afresh)
  std::array<glm::vec3, 3> rachis{};        ///< CVs 1..3
  std::array<std::uint8_t, 3> rachis_in{};  ///< whether each was inside
  /// Per side, control barb and CV 1..3: where it was left, and kInside
  /// and kSettled (at least the offset outside, so a solve leaves it).
  std::array<std::array<std::array<glm::vec3, 3>, Limits::kMaxControlBarbs>, 2> cvs{};
  std::array<std::array<std::array<std::uint8_t, 3>, Limits::kMaxControlBarbs>, 2> state{};
};

/// Keeps every control-barb CV but the root (CV 0, on the rachis) at a
/// signed distance of at least `offset` from the skin, in every pose, on
/// both sides; nothing is assumed about which way the feather or the
/// creature faces.
///
/// The CVs of a barb are visited root to tip. A CV whose signed distance is
/// below `offset` moves along the smooth normal at its closest point by the
/// shortfall (divided by the cosine between that normal and the direction in
/// which the distance grows, at least 1/4), up to 8 times, as each move can
/// change the closest point. The smoothness rule: once a CV has moved, every
/// CV further out along the barb is first carried by the same displacement
/// (the outer part of the barb moves rigidly with it, so no CV beyond a
/// pushed one is left nearer the skin than the push forces it to be and no
/// kink appears past it), and then pushed itself if it is still short. A
/// barb none of whose CVs falls short is left exactly as it was.
///
/// Rachis CVs 1..3 are counted (rachis_cvs, rachis_inside) and never moved.
/// Throws std::invalid_argument for a non-finite offset or CV.
///
/// `memo`, when given, is an array of one BarbSolverMemo per pose, read
/// (where valid, for the same offset) and written by the solve: the results
/// are exactly those of a solve without it, provided every valid memo was
/// written by a solve of the same pose against the same skin.
BarbSolverStats solve_barbs(Feather& f, const SkinQuery& skin, float offset,
                            BarbSolverMemo* memo = nullptr);

/// The control-barb CVs but the roots, of every pose and side, strictly
/// inside the skin (the count solve_barbs() reports as inside_*).
std::size_t count_cvs_inside(const Feather& f, const SkinQuery& skin);

/// What solve_emitted() saw and did: the CVs feather_detail emits for the
/// feather at full detail (feathers::expand at RI_INFINITY, the barbs it
/// interpolates between the control barbs included), every pose.
struct EmittedSolverStats {
  std::size_t cvs = 0;            ///< CVs examined: rachis CVs 1..3 and every barb CV but its root
  std::size_t inside_before = 0;  ///< of them, inside the skin of their pose before solving
  std::size_t inside_after = 0;   ///< of them, inside after solving (0 unless it gave up)
  std::size_t queries = 0;        ///< skin queries made (the others were certified outside)
  int rounds = 0;                 ///< rounds of moves made
};

/// Keeps every CV that feather_detail emits for f at full detail outside the
/// skin, each curve's root excepted: the rachis's CVs 1..3 and every CV of
/// every barb, those it interpolates between control barbs included, at
/// every pose. Pose k is tested against skins[k] (`poses` of them, one per
/// pose of f). With split_barbs, barbs are tested as the DSO writes them
/// for a payload whose pattern file loads (ExpandOptions::barb_segments 4:
/// the same curve as 13 CVs) rather than as their own 4 CVs.
///
/// A CV inside moves out along the smooth normal at its closest point (the
/// nearest way out of the shells that hold it, SkinQuery::closest), or,
/// where that normal points against the feather's skin normal (out of a
/// thin part's far face, or down from a part lying over the feather toward
/// the skin it grows from), along the feather's skin normal: by its depth
/// plus half the offset. A rachis CV inside moves so and carries every
/// control barb rigidly by the move of its root on the rachis (so barbs stay
/// rooted). A barb CV inside, at rachis parameter t between control barbs k
/// and k+1 (t's fraction w between them), asks the CV of the same rank of
/// both to rise by the least-norm shares of that move, (1 - w) / ((1 - w)^2
/// + w^2) and w / ((1 - w)^2 + w^2) of it; each control CV takes the
/// largest rise asked of it and carries the CVs beyond it on its barb (the
/// barb solver's smoothness rule). Rounds of moves repeat, each from a new
/// expansion, until nothing is inside, at most 24, each round asking half as
/// much again as the first, up to three times as much; no CV moves farther
/// over all rounds than half its rachis's arc length (a barb caught deep in
/// another part is left counted rather than stretched). Nothing moves when
/// nothing is inside.
///
/// A CV is certified outside without a query when the distance it is known
/// to lie outside, from the last queried (or certified) CV of the same rank
/// on the neighbouring barb of its side or the last CV of its own barb, is
/// still positive (90% of that CV's distance less the distance between
/// them): the distance to the boundary of a union of closed shells falls by
/// at most the distance moved. f must be
/// valid (validate()). Throws std::invalid_argument for a non-finite offset,
/// or poses != f.poses.size().
///
/// `only`, when a pose index, solves that pose alone (the others are neither
/// examined nor moved). `sparse`, when positive, examines a coarser copy of
/// the feather instead, whose longer side grows at most that many barbs (a
/// quick solve between the rounds of another solver; the stats count that
/// copy's CVs).
EmittedSolverStats solve_emitted(Feather& f, const SkinQuery* skins, std::size_t poses,
                                 float offset, bool split_barbs, int only = -1, int sparse = 0);

/// The CVs solve_emitted() examines, inside the skin (inside_before of a
/// solve), without moving anything.
std::size_t count_emitted_inside(const Feather& f, const SkinQuery* skins, std::size_t poses,
                                 bool split_barbs);

FEATHERS_NAMESPACE_END
}  // namespace feathers
