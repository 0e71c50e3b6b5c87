// The groom reader (a JSON parse, then every key checked): any bytes give a
// groom or an InputError, never a crash or another exception. Maps a groom
// names are looked up beside it, in the fuzzer's scratch folder.
#include "feathers/io/groom.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("groom.json", data, size);
  try {
    (void)feathers::read_groom(path);
  } catch (const feathers::InputError&) {
  }
  return 0;
}
