// feather_detail.so end to end: ConvertParameters on any bytes, then
// Subdivide at a low, a middle and an infinite detail into the stub Ri layer;
// and the same bytes as the "string payload" parameter of Subdivide2 and
// Bound. A refused payload must give NULL (and nothing from Subdivide2); an
// accepted one must emit only correct Ri calls (the stub checks counts,
// tokens, finiteness and nesting), the same through Subdivide2.
#include <string>

#include "feathers/ri/procedural_host.h"
#include "feathers/ri/ri_stub.h"
#include "fuzz_support.h"

namespace {

const feathers::ri::ProceduralDso& dso() {
  static feathers::ri::ProceduralDso loaded;
  static const bool opened = [] {
    if (!loaded.open(FEATHERS_DSO_PATH)) fuzz::fail("cannot load the DSO: " + loaded.error());
    return true;
  }();
  (void)opened;
  return loaded;
}

}  // namespace

// The DSO reports every refused payload on standard error, where the
// sanitizers and libFuzzer report too: run.sh keeps it all in a log.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  dso();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ri = feathers::ri;
  // A RIB string argument ends at its first NUL.
  const std::string payload(reinterpret_cast<const char*>(data), size);
  RtPointer converted = dso().convert(payload.c_str());
  // The Procedural2 path: the payload as a parameter, as ribgen writes it.
  ri::Procedural2Params params;
  params.add_strings("string dsoname", {"feather_detail"});
  params.add_strings("string payload", {payload.c_str()});
  RtBound box[2];
  dso().bound(params.size(), params.tokens(), params.values(), box);
  for (const RtFloat detail : {RtFloat(1), RtFloat(2500), RtFloat(RI_INFINITY)}) {
    ri::CountingTarget classic, procedural2;
    {
      ri::TargetScope scope(procedural2);
      dso().subdivide2(detail, params.size(), params.tokens(), params.values());
    }
    if (!converted) {
      if (procedural2.calls() != 0) fuzz::fail("Subdivide2 emitted for a refused payload");
      continue;
    }
    {
      ri::TargetScope scope(classic);
      dso().subdivide(converted, detail);
    }
    for (const ri::CountingTarget* t : {&classic, &procedural2}) {
      if (!t->errors().empty()) fuzz::fail("Ri misuse: " + t->errors().front());
      if (t->open_blocks() != 0) fuzz::fail("blocks left open");
    }
    if (classic.calls() != procedural2.calls() || classic.values != procedural2.values)
      fuzz::fail("Subdivide2 emitted other calls than Subdivide");
  }
  if (converted) dso().free(converted);
  return 0;
}
