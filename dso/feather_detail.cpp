// feather_detail: the RenderMan procedural primitive DSO, with both ABIs.
//
// Classic (RiProcDynamicLoad): ConvertParameters decodes the payload once;
// Subdivide grows the barbs for the detail the renderer asks for and emits
// them with RiCurves; Free releases the data. The data is never modified
// after ConvertParameters, so any number of threads may subdivide it at once.
//
// Procedural2 (RenderMan 21 and later): Subdivide2 finds the payload in its
// parameter list and does what ConvertParameters, Subdivide and Free do in
// one call; Bound gives the payload's bound to the "DSOBound" bounder. They
// keep nothing between calls but the process's read-only pattern cache.
//
// Every entry point catches every exception: a bad feather renders nothing
// and the renderer goes on. The work itself is procedural.h's.
#include "feathers/dso/feather_detail.h"

#include "feathers/dso/procedural.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#define FEATHER_DETAIL_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

using namespace feathers;

/// The one message function of the DSO: one line on the renderer's standard
/// error, prefixed so that it is found in a farm log.
void report(const std::string& what) noexcept {
  std::fprintf(stderr, "feather_detail: %s\n", what.c_str());
  std::fflush(stderr);
}

/// Reports an exception that escaped `entry`, with what follows from it.
void report_failure(const char* entry, const char* consequence) noexcept {
  try {
    throw;
  } catch (const std::exception& e) {
    try {
      report(std::string("error: ") + entry + " failed" + consequence + ": " + e.what());
    } catch (...) {
      report("error: an entry point failed, nothing rendered");
    }
  } catch (...) {
    try {
      report(std::string("error: ") + entry + " failed" + consequence);
    } catch (...) {
      report("error: an entry point failed, nothing rendered");
    }
  }
}

/// The payload of a Procedural2 parameter list, or null after a message
/// naming the entry point.
const char* payload_of(const char* entry, RtInt n, RtToken const tokens[],
                       RtPointer const values[]) {
  std::string why;
  const char* payload = procedural2_payload(n, tokens, values, why);
  if (!payload) report(std::string("error: ") + entry + ": " + why + ", nothing rendered");
  return payload;
}

}  // namespace

FEATHER_DETAIL_EXPORT RtPointer ConvertParameters(RtString paramstr) {
  try {
    if (!paramstr) {
      report("error: no payload (the parameter string is NULL)");
      return nullptr;
    }
    return prepare_procedural(std::string_view(paramstr, std::strlen(paramstr)), report).release();
  } catch (...) {
    report_failure("ConvertParameters", ", nothing rendered");
  }
  return nullptr;
}

FEATHER_DETAIL_EXPORT RtVoid Subdivide(RtPointer blind, RtFloat detail) {
  if (!blind) return;
  try {
    emit_procedural(*static_cast<const ProceduralData*>(blind), detail);
  } catch (...) {
    report_failure("Subdivide", "");
  }
}

FEATHER_DETAIL_EXPORT RtVoid Free(RtPointer blind) {
  delete static_cast<ProceduralData*>(blind);
}

FEATHER_DETAIL_EXPORT RtVoid Subdivide2(RtContextHandle, RtFloat detail, RtInt n,
                                        RtToken const tokens[], RtPointer const values[]) {
  try {
    const char* payload = payload_of("Subdivide2", n, tokens, values);
    if (!payload) return;
    const auto data = prepare_procedural(std::string_view(payload, std::strlen(payload)), report);
    if (data) emit_procedural(*data, detail);
  } catch (...) {
    report_failure("Subdivide2", ", nothing rendered");
  }
}

FEATHER_DETAIL_EXPORT RtVoid Bound(RtInt n, RtToken const tokens[], RtPointer const values[],
                                   RtBound result[2]) {
  try {
    if (!result) {
      report("error: Bound: no result boxes (NULL)");
      return;
    }
    // Until the payload is known good: an empty box at the origin, which
    // holds nothing and so renders nothing.
    for (int k = 0; k < 2; ++k) std::memset(result[k], 0, sizeof(RtBound));
    const char* payload = payload_of("Bound", n, tokens, values);
    if (!payload) return;
    Bounds b;
    std::string why;
    if (!payload_bound(std::string_view(payload, std::strlen(payload)), b, why)) {
      report("error: Bound: bad payload, nothing rendered for it: " + why);
      return;
    }
    if (b.empty()) return;  // no feather: nothing to render
    // Both boxes hold every motion sample (feather_detail.h says why).
    const RtFloat box[6] = {b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z};
    for (int k = 0; k < 2; ++k) std::memcpy(result[k], box, sizeof box);
  } catch (...) {
    report_failure("Bound", ", nothing rendered");
  }
}
