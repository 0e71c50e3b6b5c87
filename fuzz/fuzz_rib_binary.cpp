// The RIB reader on binary-encoded RIB (RISpec 3.2 appendix C) and ASCII
// mixed with it: any bytes give requests or an error naming the file and
// byte (or line), never a crash, a hang or more memory than the limit.
#include <string_view>

#include "feathers/io/rib_reader.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Binary from the first byte: a leading gzip magic is the other target's.
  if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  feathers::RibReader reader(text, "fuzz.rib");
  reader.set_max_bytes(std::size_t(16) << 20);
  const bool ok = reader.read(
      [&](const feathers::RibRequest& r) {
        if (r.name.empty()) fuzz::fail("a request without a name");
        if (r.offset >= size) fuzz::fail("a request beyond the input");
        for (const auto& a : r.args)
          if (a.kind == feathers::RibValue::Kind::kNumberArray &&
              a.numbers.size() != a.numbers_text.size())
            fuzz::fail("number array and its text differ in length");
        return true;
      },
      [](const feathers::RibComment&) {});
  if (!ok && reader.error().rfind("fuzz.rib:", 0) != 0)
    fuzz::fail("error without the file name: " + reader.error());
  return 0;
}
