// The ASCII RIB reader of feather-bake and feather-preview: any bytes give
// requests or an error naming the line, never a crash.
#include <string_view>

#include "feathers/io/rib_reader.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  feathers::RibReader reader(text, "fuzz.rib");
  std::size_t requests = 0;
  const bool ok = reader.read(
      [&](const feathers::RibRequest& r) {
        if (r.name.empty()) fuzz::fail("a request without a name");
        for (const auto& a : r.args)
          if (a.kind == feathers::RibValue::Kind::kNumberArray &&
              a.numbers.size() != a.numbers_text.size())
            fuzz::fail("number array and its text differ in length");
        ++requests;
        return true;
      },
      [](const feathers::RibComment&) {});
  if (!ok && reader.error().rfind("fuzz.rib:", 0) != 0)
    fuzz::fail("error without the file name: " + reader.error());
  return 0;
}
