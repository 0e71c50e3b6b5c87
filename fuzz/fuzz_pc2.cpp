// The PC2 reader, behind a fixed one-triangle rest OBJ: any bytes give a
// cache or an InputError; every frame it claims reads or throws InputError.
#include <climits>
#include <cstring>
#include <memory>

#include "feathers/io/cache.h"
#include "fuzz_support.h"

namespace {

const std::string& rest_obj() {
  static const std::string path = [] {
    static const char obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    return fuzz::write_file("rest.obj", reinterpret_cast<const std::uint8_t*>(obj),
                            std::strlen(obj));
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& rest = rest_obj();
  const std::string path = fuzz::write_file("cache.pc2", data, size);
  std::unique_ptr<feathers::AnimationCache> cache;
  try {
    cache = feathers::AnimationCache::pc2(rest, path);
  } catch (const feathers::InputError&) {
    return 0;
  }
  // A cache's frames may reach either end of int: the frames around them
  // are counted in a wider type, and those past int are not asked for.
  const long long first = cache->first_frame(), last = cache->last_frame();
  for (const long long frame : {first - 1, first, first + 1, last, last + 1}) {
    if (frame < INT_MIN || frame > INT_MAX) continue;
    try {
      const auto p = cache->positions(int(frame));
      if (p.size() != cache->rest().points.size()) fuzz::fail("frame has the wrong point count");
    } catch (const feathers::InputError&) {
    }
  }
  return 0;
}
