// feather_detail: the RenderMan procedural primitive DSO.
//
// ConvertParameters decodes the payload once; Subdivide grows the barbs for
// the detail the renderer asks for and emits them with RiCurves; Free
// releases the data. The data is never modified after ConvertParameters, so
// any number of threads may subdivide it at once. Every entry point catches
// every exception: a bad feather renders nothing and the renderer goes on.
#include "feathers/feather_detail.h"

#include "feathers/expand.h"
#include "feathers/payload.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <string>

#define FEATHER_DETAIL_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

using namespace feathers;

/// What ConvertParameters hands the renderer.
struct Data {
  FeatherSet set;
  Bounds bound;  ///< control_bound(set): the scale that detail is measured against
};

/// The one message function of the DSO: one line on the renderer's standard
/// error, prefixed so that it is found in a farm log.
void report(const std::string& what) noexcept {
  std::fprintf(stderr, "feather_detail: %s\n", what.c_str());
  std::fflush(stderr);
}

RtBasis kBezierBasis = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};

RtToken token(const char* s) { return const_cast<RtToken>(s); }

/// The most scratch memory a render thread keeps between Subdivide calls.
constexpr std::size_t kKeepBytes = std::size_t(16) << 20;

std::size_t bytes(const CurveBatch& b) {
  std::size_t n = b.width.capacity() + b.Cs.capacity();
  for (const auto& v : b.P) n += v.capacity();
  for (const auto& v : b.N) n += v.capacity();
  return n * sizeof(float);
}

std::size_t bytes(const Expansion& e) { return bytes(e.rachis) + bytes(e.barbs); }

/// Emits one batch of single-segment cubic curves: one RiCurves per motion
/// sample, inside a motion block when there are several.
void emit(const CurveBatch& batch, const FeatherSet& set, const char* cs_token) {
  if (batch.curves == 0) return;
  std::vector<RtInt> nvertices(std::size_t(batch.curves), 4);
  const int samples = set.samples();
  const bool motion = samples > 1;
  if (motion) RiMotionBeginV(samples, const_cast<RtFloat*>(set.times.data()));
  for (int s = 0; s < samples; ++s) {
    RtToken tokens[4];
    RtPointer params[4];
    int n = 0;
    tokens[n] = token("P");
    params[n++] = const_cast<float*>(batch.P[std::size_t(s)].data());
    tokens[n] = token("width");
    params[n++] = const_cast<float*>(batch.width.data());
    tokens[n] = token(cs_token);
    params[n++] = const_cast<float*>(batch.Cs.data());
    if (!batch.N.empty()) {
      tokens[n] = token("varying normal N");
      params[n++] = const_cast<float*>(batch.N[std::size_t(s)].data());
    }
    RiCurvesV(token("cubic"), batch.curves, nvertices.data(), token("nonperiodic"), n, tokens,
              params);
  }
  if (motion) RiMotionEnd();
}

}  // namespace

FEATHER_DETAIL_EXPORT RtPointer ConvertParameters(RtString paramstr) {
  try {
    if (!paramstr) {
      report("error: no payload (the parameter string is NULL)");
      return nullptr;
    }
    DecodeResult r = decode_payload(std::string_view(paramstr, std::strlen(paramstr)));
    if (!r.ok) {
      report("error: bad payload, nothing rendered for it: " + r.error);
      return nullptr;
    }
    auto* data = new Data{std::move(r.set), Bounds{}};
    data->bound = control_bound(data->set);
    return data;
  } catch (const std::exception& e) {
    report(std::string("error: ConvertParameters failed, nothing rendered: ") + e.what());
  } catch (...) {
    report("error: ConvertParameters failed, nothing rendered");
  }
  return nullptr;
}

FEATHER_DETAIL_EXPORT RtVoid Subdivide(RtPointer blind, RtFloat detail) {
  if (!blind) return;
  try {
    const Data& data = *static_cast<const Data*>(blind);
    // The arrays are reused by the next Subdivide on this thread: giving
    // megabytes back to the allocator on every call, only to fault them in
    // again, would cost more than growing the barbs. Beyond kKeepBytes they
    // are released, so a thread never holds more than that between calls. A
    // Subdivide entered again on the same thread (a host that subdivides
    // from inside RiCurves) uses arrays of its own.
    thread_local Expansion scratch;
    thread_local bool scratch_in_use = false;
    Expansion own;
    const bool reuse = !scratch_in_use;
    Expansion& ex = reuse ? scratch : own;
    struct Release {
      Expansion& ex;
      bool reuse;
      ~Release() {
        if (!reuse) return;
        if (bytes(ex) > kKeepBytes) ex = Expansion{};
        scratch_in_use = false;
      }
    } release{ex, reuse};
    scratch_in_use = true;
    expand(data.set, data.bound, detail, ex);
    RiAttributeBegin();
    RiBasis(kBezierBasis, 3, kBezierBasis, 3);
    emit(ex.rachis, data.set, "uniform color Cs");
    emit(ex.barbs, data.set, "uniform color Cs");
    RiAttributeEnd();
  } catch (const std::exception& e) {
    report(std::string("error: Subdivide failed: ") + e.what());
  } catch (...) {
    report("error: Subdivide failed");
  }
}

FEATHER_DETAIL_EXPORT RtVoid Free(RtPointer blind) {
  delete static_cast<Data*>(blind);
}
