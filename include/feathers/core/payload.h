// The payload: the control-barb string that ribgen writes into
// Procedural "DynamicLoad" ["feather_detail" "<payload>"] and that
// feather_detail's ConvertParameters reads.
//
// Format version 2 (a version-1 payload, "FD1", still decodes: it is
// version 2 without patterns). ASCII tokens separated by white space (space,
// tab, CR, LF), apart from pattern file paths (below). Integers are decimal;
// floats are written shortest-round-trip (std::to_chars) and read with
// std::from_chars, so encode/decode round-trips every float exactly and no
// locale is involved.
//
//   payload  = "FD1" head feather1{feathers}
//            | "FD2" head patterns path{patterns} feather2{feathers}
//   head     = feathers samples time{samples} ribbons lod
//   path     = length " " byte{length}
//   feather1 = "F" id density barb_w_root barb_w_tip rachis_w_root rachis_w_tip
//              r g b nleft t{nleft} nright t{nright} pose{samples}
//   feather2 = "F" id density barb_w_root barb_w_tip rachis_w_root rachis_w_tip
//              r g b pattern nleft t{nleft} nright t{nright} pose{samples}
//   pose     = "P" rachis{12} skin_normal{3} left_barbs{12 * nleft} right_barbs{12 * nright}
//
//   feathers        1 .. Limits::kMaxFeathersPerPayload
//   samples         1 .. Limits::kMaxMotionSamples; times non-decreasing
//   (all feathers together grow at most Limits::kMaxBarbSamplesPerPayload barbs
//   at full detail, counting each motion sample)
//   ribbons         0 (barbs face the camera) or 1 (barbs carry N and lie in the vane)
//   lod             > 0: barbs per side per pixel of rachis length on screen
//   patterns        0 .. Limits::kMaxPatternsPerPayload pattern files (pattern.h)
//   path            length 1 .. Limits::kMaxPatternPathLength; after the one
//                   space that ends `length`, exactly `length` bytes, none a
//                   control character (below 0x20, or 0x7f; spaces are
//                   allowed), followed by white space or the end
//   id              unsigned 64-bit decimal
//   density         >= 0: barbs per unit of rachis arc length, per side
//   widths, r g b   >= 0
//   pattern         -1 (none: the base colour) or an index into the paths
//   nleft, nright   2 .. Limits::kMaxControlBarbs; t strictly increasing in [0, 1]
//   rachis          4 CVs, x y z each, root first, arc length >= 1e-6; a barb likewise
//
// Every number is finite and at most Limits::kMaxMagnitude in magnitude.
// "F" and "P" are markers that make a misaligned payload fail at once.
// encode_payload() writes version 1 for a set without pattern files, so a
// payload without patterns reads the same in a version-1 feather_detail.
#pragma once

#include "feathers/core/feather.h"

#include <cstddef>
#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The newest version: encode() writes it for a set with pattern files;
/// decode() accepts it and version 1.
inline constexpr int kPayloadVersion = 2;
inline constexpr std::string_view kPayloadMagic = "FD2";
/// Version 1: no pattern files, no per-feather pattern index.
inline constexpr std::string_view kPayloadMagicV1 = "FD1";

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
