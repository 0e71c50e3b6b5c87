// What every way of running feather_detail's expansion shares: the payload
// decoded into read-only data, the barbs grown for a detail and emitted
// through the Ri calls of ri.h, and the payload found in a Procedural2
// parameter list.
//
// feather_detail.so (both of its ABIs) and feather-runprogram are thin
// fronts over these functions, so that each emits exactly the same Ri calls
// for the same payload and detail. The Ri calls resolve to whichever host
// provides them: a renderer, or the stub Ri layer (ri_stub.h).
#pragma once

#include "feathers/core/bezier.h"
#include "feathers/core/feather.h"
#include "feathers/ri/ri.h"

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct Pattern;

/// The one message function of a front: one line of text, without its
/// newline ("error: ..." or "warning: ..."). Must not throw.
using ProceduralReport = std::function<void(const std::string& what)>;

/// A decoded payload, ready for any number of emit_procedural calls from any
/// number of threads at once: it is never modified after
/// prepare_procedural.
struct ProceduralData {
  FeatherSet set;
  Bounds bound;  ///< control_bound(set): the scale that detail is measured against
  /// Per entry of set.patterns, the loaded pattern, or null when its file is
  /// missing or corrupt (those feathers keep their base colour).
  std::vector<const Pattern*> patterns;
  /// Whether some feather has a loaded pattern: the barbs are then split into
  /// 4 segments and carry varying Cs.
  bool colored = false;
};

/// Decodes a payload (payload.h) and loads the pattern files it names, each
/// once per process (a thread-safe cache). A bad payload gives null, after
/// one "error: bad payload ..." line through report; a pattern file that
/// cannot be loaded is reported once as a warning and its feathers keep
/// their base colour. Throws only std::bad_alloc.
std::unique_ptr<ProceduralData> prepare_procedural(std::string_view payload,
                                                   const ProceduralReport& report);

/// Grows the barbs for `detail` (the raster area of the bound; RI_INFINITY:
/// everything) and emits them: RiAttributeBegin, RiBasis (Bezier, step 3),
/// RiCurvesV per batch (rachis, then barbs), one per motion sample inside
/// RiMotionBeginV/RiMotionEnd when there are several, RiAttributeEnd. The
/// arrays are kept per thread between calls (at most 16 MiB). May throw
/// std::bad_alloc.
void emit_procedural(const ProceduralData& data, RtFloat detail);

/// The bound of everything emit_procedural can emit for the payload at any
/// detail and every motion sample: set_bound (expand.h). False, with why,
/// for a bad payload.
bool payload_bound(std::string_view payload, Bounds& out, std::string& why);

/// The payload parameter of a Procedural2 parameter list: the token
/// "string payload" (or the bare "payload", or with a class, "constant
/// string payload"), whose value points to an array of one RtString. The
/// first such parameter counts; others ("string dsoname", "float[6] bound")
/// are ignored. Null, with why, when there is none, its value is null, or
/// "payload" is declared with a type other than string.
const char* procedural2_payload(RtInt n, RtToken const tokens[], RtPointer const values[],
                                std::string& why);

FEATHERS_NAMESPACE_END
}  // namespace feathers
