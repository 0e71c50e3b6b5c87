// The expansion that feather_detail's entry points and feather-runprogram
// share: decode once, then grow and emit through Ri for any detail.
#include "feathers/dso/procedural.h"

#include "feathers/core/expand.h"
#include "feathers/core/payload.h"
#include "feathers/core/scratch.h"
#include "feathers/core/shading.h"
#include "feathers/pattern/pattern.h"

#include <cstring>
#include <exception>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// Every pattern file is read once per process, whichever payloads name it.
PatternCache& pattern_cache() {
  static PatternCache cache;
  return cache;
}

/// The report of the prepare_procedural running on this thread: the pattern
/// cache takes a plain function, which forwards to it.
thread_local const ProceduralReport* t_report = nullptr;

void report_pattern(const char* what) {
  if (!t_report || !*t_report) return;
  try {
    (*t_report)(std::string("warning: ") + what);
  } catch (...) {
    (*t_report)("warning: a pattern file could not be loaded");
  }
}

RtBasis kBezierBasis = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};

RtToken token(const char* s) { return const_cast<RtToken>(s); }

/// The most scratch memory a render thread keeps between calls.
constexpr std::size_t kKeepBytes = std::size_t(16) << 20;

std::size_t bytes(const CurveBatch& b) {
  std::size_t n = b.width.capacity() + b.s.capacity() + b.t.capacity() + b.Cs.capacity();
  for (const auto& v : b.P) n += v.capacity();
  for (const auto& v : b.N) n += v.capacity();
  for (const auto& v : b.Nskin) n += v.capacity();
  return n * sizeof(float);
}

std::size_t bytes(const Expansion& e) {
  return bytes(e.rachis) + bytes(e.barbs) + e.ranges.capacity() * sizeof(BarbRange);
}

/// What emit_procedural keeps per thread between calls: the expansion, and
/// the vertex counts handed to RiCurves.
struct Scratch {
  Expansion ex;
  std::vector<RtInt> nvertices;
};

/// Emits one batch of cubic curves: one RiCurves per motion sample, inside a
/// motion block when there are several. P, N and Nskin are the sample's own;
/// width, s, t and Cs are shared by the samples.
void emit(const CurveBatch& batch, const FeatherSet& set, std::vector<RtInt>& nvertices) {
  if (batch.curves == 0) return;
  nvertices.assign(std::size_t(batch.curves), batch.vertices_per_curve());
  const int samples = set.samples();
  const bool motion = samples > 1;
  if (motion) RiMotionBeginV(samples, const_cast<RtFloat*>(set.times.data()));
  for (int s = 0; s < samples; ++s) {
    RtToken tokens[7];
    RtPointer params[7];
    int n = 0;
    const auto add = [&](const char* name, const std::vector<float>& values) {
      tokens[n] = token(name);
      params[n++] = const_cast<float*>(values.data());
    };
    add("P", batch.P[std::size_t(s)]);
    add("width", batch.width);
    add(batch.varying_color ? shading::kColorVaryingDecl : shading::kColorDecl, batch.Cs);
    if (!batch.N.empty()) add(shading::kRibbonNormalDecl, batch.N[std::size_t(s)]);
    add(shading::kSkinNormalDecl, batch.Nskin[std::size_t(s)]);
    add(shading::kBarbParamDecl, batch.s);
    add(shading::kRachisParamDecl, batch.t);
    RiCurvesV(token("cubic"), batch.curves, nvertices.data(), token("nonperiodic"), n, tokens,
              params);
  }
  if (motion) RiMotionEnd();
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::unique_ptr<ProceduralData> prepare_procedural(std::string_view payload,
                                                   const ProceduralReport& report) {
  DecodeResult r = decode_payload(payload);
  if (!r.ok) {
    report("error: bad payload, nothing rendered for it: " + r.error);
    return nullptr;
  }
  auto data = std::make_unique<ProceduralData>();
  data->set = std::move(r.set);
  data->bound = control_bound(data->set);
  data->patterns.reserve(data->set.patterns.size());
  struct Scope {
    const ProceduralReport* saved = t_report;
    explicit Scope(const ProceduralReport& now) { t_report = &now; }
    ~Scope() { t_report = saved; }
  } scope(report);
  for (const std::string& path : data->set.patterns)
    data->patterns.push_back(pattern_cache().get(path, report_pattern));
  for (const Feather& f : data->set.feathers)
    if (f.pattern >= 0 && data->patterns[std::size_t(f.pattern)]) data->colored = true;
  return data;
}

void emit_procedural(const ProceduralData& data, RtFloat detail) {
  // The arrays are reused by the next call on this thread: giving megabytes
  // back to the allocator on every call, only to fault them in again, would
  // cost more than growing the barbs. Beyond kKeepBytes they are released,
  // so a thread never holds more than that between calls. A call entered
  // again on the same thread (a host that subdivides from inside RiCurves)
  // uses arrays of its own.
  ScratchLease<Scratch> lease;
  Scratch& scratch = lease.get();
  Expansion& ex = scratch.ex;
  struct Trim {
    Scratch& scratch;
    bool kept;
    ~Trim() {
      if (kept && bytes(scratch.ex) + scratch.nvertices.capacity() * sizeof(RtInt) > kKeepBytes)
        scratch = Scratch{};
    }
  } trim{scratch, lease.kept()};
  ExpandOptions options;
  if (data.colored) {
    options.barb_segments = 4;
    options.varying_color = true;
  }
  expand(data.set, data.bound, detail, ex, options);
  if (data.colored) apply_patterns(data.set, data.patterns, ex);
  RiAttributeBegin();
  RiBasis(kBezierBasis, 3, kBezierBasis, 3);
  emit(ex.rachis, data.set, scratch.nvertices);
  emit(ex.barbs, data.set, scratch.nvertices);
  RiAttributeEnd();
}

bool payload_bound(std::string_view payload, Bounds& out, std::string& why) {
  const DecodeResult r = decode_payload(payload);
  if (!r.ok) {
    why = r.error;
    return false;
  }
  out = set_bound(r.set);
  return true;
}

const char* procedural2_payload(RtInt n, RtToken const tokens[], RtPointer const values[],
                                std::string& why) {
  for (RtInt i = 0; i < n && tokens; ++i) {
    if (!tokens[i]) continue;
    std::string_view t = trim(tokens[i]);
    const std::size_t space = t.find_last_of(" \t");
    if (t.substr(space == std::string_view::npos ? 0 : space + 1) != "payload") continue;
    if (space != std::string_view::npos) {
      // "[class] string payload": the word before the name is the type.
      std::string_view decl = trim(t.substr(0, space));
      const std::size_t cut = decl.find_last_of(" \t");
      const std::string_view type = decl.substr(cut == std::string_view::npos ? 0 : cut + 1);
      if (type != "string") {
        why = "the parameter \"" + std::string(tokens[i]) + "\" is not a string";
        return nullptr;
      }
    }
    const auto* strings = values ? static_cast<const RtString*>(values[i]) : nullptr;
    if (!strings || !strings[0]) {
      why = "the parameter \"" + std::string(tokens[i]) + "\" has no value";
      return nullptr;
    }
    return strings[0];
  }
  why = "no \"string payload\" parameter among the " + std::to_string(n < 0 ? 0 : n) +
        " of the list";
  return nullptr;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
