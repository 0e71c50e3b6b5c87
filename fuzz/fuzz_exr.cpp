// The painted-map reader (OpenEXR through the OpenEXR library): any bytes
// give a map or an InputError, never a crash, another exception, or an
// allocation the header asks for but the file cannot hold.
#include <cstdlib>
#include <glm/vec2.hpp>

#include "feathers/io/texture_map.h"
#include "fuzz_support.h"

// A header may claim up to the limit's texels, and the map is allocated
// before its pixels are read; the library allocates a block of lines or a
// tile (and its compressor's buffers) up to the block limit. Lower limits
// keep each input within the fuzzer's memory budget (64 MiB of float RGBA,
// 32 MiB blocks) while the same checks run.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  setenv("FEATHERS_MAX_MAP_TEXELS", "4194304", 1);
  setenv("FEATHERS_MAX_MAP_BLOCK_BYTES", "33554432", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("map.exr", data, size);
  try {
    const feathers::TextureMap m = feathers::TextureMap::load(path);
    if (m.width() < 1 || m.height() < 1) fuzz::fail("a map without texels");
    (void)m.sample(glm::vec2(0.5f, 0.5f));
    (void)m.sample(glm::vec2(-3.0f, 7.0f));
  } catch (const feathers::InputError&) {
  }
  return 0;
}
