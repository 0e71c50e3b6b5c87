// The RIB reader on gzip streams: whatever follows the magic bytes, the
// reader inflates it within its limit and reads what it holds, or refuses
// it naming the file and byte; never a crash, a hang or a bomb's worth of
// memory.
#include <string>
#include <string_view>

#include "feathers/io/rib_reader.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Always a gzip stream: the magic bytes, then the input.
  std::string text("\x1f\x8b", 2);
  if (size >= 2 && data[0] == 0x1f && data[1] == 0x8b)
    text.assign(reinterpret_cast<const char*>(data), size);
  else
    text.append(reinterpret_cast<const char*>(data), size);
  feathers::RibReader reader(text, "fuzz.rib");
  reader.set_max_bytes(std::size_t(16) << 20);
  const bool ok = reader.read([](const feathers::RibRequest& r) {
    if (r.name.empty()) fuzz::fail("a request without a name");
    return true;
  });
  if (!reader.compressed()) fuzz::fail("a gzip stream not taken as one");
  if (!ok && reader.error().rfind("fuzz.rib:", 0) != 0)
    fuzz::fail("error without the file name: " + reader.error());
  return 0;
}
