// The payload: the control-barb string that ribgen writes into
// Procedural "DynamicLoad" ["feather_detail" "<payload>"] and that
// feather_detail's ConvertParameters reads.
//
// Format version 1. ASCII tokens separated by white space (space, tab, CR,
// LF). Integers are decimal; floats are written shortest-round-trip
// (std::to_chars) and read with std::from_chars, so encode/decode round-trips
// every float exactly and no locale is involved.
//
//   payload  = "FD1" feathers samples time{samples} ribbons lod feather{feathers}
//   feather  = "F" id density barb_w_root barb_w_tip rachis_w_root rachis_w_tip
//              r g b nleft t{nleft} nright t{nright} pose{samples}
//   pose     = "P" rachis{12} skin_normal{3} left_barbs{12 * nleft} right_barbs{12 * nright}
//
//   feathers        1 .. Limits::kMaxFeathersPerPayload
//   samples         1 .. Limits::kMaxMotionSamples; times non-decreasing
//   (all feathers together grow at most Limits::kMaxBarbSamplesPerPayload barbs
//   at full detail, counting each motion sample)
//   ribbons         0 (barbs face the camera) or 1 (barbs carry N and lie in the vane)
//   lod             > 0: barbs per side per pixel of rachis length on screen
//   id              unsigned 64-bit decimal
//   density         >= 0: barbs per unit of rachis arc length, per side
//   widths, r g b   >= 0
//   nleft, nright   2 .. Limits::kMaxControlBarbs; t strictly increasing in [0, 1]
//   rachis          4 CVs, x y z each, root first, arc length >= 1e-6; a barb likewise
//
// Every number is finite and at most Limits::kMaxMagnitude in magnitude.
// "F" and "P" are markers that make a misaligned payload fail at once.
#pragma once

#include "feathers/feather.h"

#include <cstddef>
#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The version written by encode() and the only one decode() accepts.
inline constexpr int kPayloadVersion = 1;
inline constexpr std::string_view kPayloadMagic = "FD1";

/// Writes a set as a payload. The set must be valid (validate()).
std::string encode_payload(const FeatherSet& set);

/// The outcome of decoding: either a set, or an error with the byte offset
/// where it was found and what was expected there.
struct DecodeResult {
  bool ok = false;
  FeatherSet set;
  std::size_t offset = 0;  ///< byte offset of the error in the payload
  std::string error;       ///< what is wrong, naming the feather and field
};

/// Reads a payload. Never throws for any input; allocates at most in
/// proportion to the payload's length.
DecodeResult decode_payload(std::string_view text);

FEATHERS_NAMESPACE_END
}  // namespace feathers
