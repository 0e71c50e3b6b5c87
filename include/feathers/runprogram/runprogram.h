// The RunProgram procedural (RISpec 3.2, section 5.7, RiProcRunProgram):
// what feather-runprogram does with the requests a renderer writes on its
// standard input.
//
// A renderer meets, in RIB,
//   Procedural "RunProgram" ["feather-runprogram" "<payload>"] [bound]
// starts the program once, and for each such call whose bound reaches the
// screen writes one request line, "detail data\n": the detail (the bound's
// raster area) as a decimal float, one space, and the data string (our
// payload) to the end of the line. For each request the program writes the
// RIB for the payload at that detail, then one byte '\377', and flushes; it
// exits when its input ends.
//
// The RIB is byte for byte what feather_detail emits for the same payload
// and detail through the stub Ri layer's RIB writer: both run the same
// expansion (procedural.h) into the same Ri calls. A bad payload or a
// malformed line gives one message and an empty reply (just '\377').
#pragma once

#include "feathers/dso/procedural.h"

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The byte that ends each reply.
inline constexpr char kRunProgramEnd = '\377';

/// One request line, parsed.
struct RunProgramRequest {
  RtFloat detail = 0.0f;
  std::string_view data;  ///< the payload: a view into the line
};

/// Parses one request line (without its '\n'): a decimal float (as
/// std::from_chars reads it: "100", "1e+38", "inf"), one space, and the data,
/// which is the rest of the line and may not be empty. False, with why
/// naming what was expected, for anything else.
bool parse_runprogram_request(std::string_view line, RunProgramRequest& out, std::string& why);

/// The RIB for one payload at one detail, without the framing, into rib
/// (replacing it). False, after one message through report, for a bad
/// payload (rib is then empty). Throws std::bad_alloc only.
bool runprogram_reply(std::string_view payload, RtFloat detail, std::string& rib,
                      const ProceduralReport& report);

/// What serve_runprogram did.
struct RunProgramStats {
  std::size_t requests = 0;  ///< replies written, empty ones included
  std::size_t refused = 0;   ///< of which empty: a malformed, too long or bad request
};

/// Serves requests from in until its end: for each line, its reply and
/// kRunProgramEnd on out, flushed. A line longer than max_line bytes is
/// refused (a message, an empty reply) and its bytes skipped as they come,
/// so no more than max_line bytes of a request are ever held. A last line
/// without its '\n' is served too. Messages go through report, each
/// prefixed with "request N: " (N counts from 1). Stops early only when out
/// cannot be written (false).
bool serve_runprogram(std::FILE* in, std::FILE* out, std::size_t max_line,
                      const ProceduralReport& report, RunProgramStats& stats);

FEATHERS_NAMESPACE_END
}  // namespace feathers
