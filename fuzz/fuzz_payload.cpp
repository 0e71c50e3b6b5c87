// The payload decoder: never crashes, allocates in proportion to the input,
// and whatever it accepts is a valid set that encodes and decodes back to
// the same bytes.
#include <string_view>

#include "feathers/core/feather.h"
#include "feathers/core/payload.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace f = feathers;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const f::DecodeResult r = f::decode_payload(text);
  if (!r.ok) {
    if (r.error.empty()) fuzz::fail("refused without a message");
    if (r.offset > size) fuzz::fail("error offset past the end of the payload");
    return 0;
  }
  if (const std::string why = f::validate(r.set); !why.empty())
    fuzz::fail("decoded an invalid set: " + why);
  const std::string once = f::encode_payload(r.set);
  const f::DecodeResult again = f::decode_payload(once);
  if (!again.ok) fuzz::fail("re-encoded payload refused: " + again.error);
  if (f::encode_payload(again.set) != once) fuzz::fail("encode/decode does not round-trip");
  return 0;
}
