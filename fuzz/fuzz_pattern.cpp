// The pattern-file decoder: false with a message for anything it refuses,
// and a decoded pattern re-encodes to bytes that decode again.
#include <string_view>

#include "feathers/pattern/pattern.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  feathers::Pattern p;
  std::string error;
  if (!feathers::decode_pattern(bytes, p, &error)) {
    if (error.empty()) fuzz::fail("refused without a message");
    return 0;
  }
  for (float t : {0.0f, 0.37f, 1.0f}) {
    (void)p.segment_of(t);
    (void)p.color(0, t, 0.5f);
    (void)p.color(1, t, 0.1f);
  }
  const std::string again = feathers::encode_pattern(p);
  feathers::Pattern q;
  if (!feathers::decode_pattern(again, q, &error))
    fuzz::fail("re-encoded pattern refused: " + error);
  if (feathers::encode_pattern(q) != again) fuzz::fail("encode/decode does not round-trip");
  return 0;
}
