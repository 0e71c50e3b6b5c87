// A small pigmentation pattern built in code for the DSO's tests: twelve
// cells on the default vane's rest shape, three types in a checker of rachis
// parameter and barb parameter, so that a barb's colour changes along it.
#pragma once

#include "feathers/core/vane.h"
#include "feathers/pattern/pattern.h"
#include "feathers/pattern/shape.h"

#include <cstdio>
#include <string>

namespace feathers {
namespace test {

/// The pattern: cells at t = 0.3, 0.6, 0.9 and s = 0.2, 0.7 on each side,
/// type (t index + s index + side) % 3; colours red, cream, dark brown.
inline Pattern small_pattern() {
  SimulationResult sim;
  sim.segment_begin = {0.0f};
  const PatternShape shape = pattern_shape(VaneShape{});
  const float ts[3] = {0.3f, 0.6f, 0.9f};
  const float ss[2] = {0.2f, 0.7f};
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 2; ++j) {
        PatternCell c;
        c.position = rest_point(shape, side, ts[i], ss[j]);
        c.type = std::uint8_t((i + j + side) % 3);
        sim.cells.push_back(c);
      }
  return make_pattern(sim, shape,
                      {glm::vec3(0.8f, 0.1f, 0.05f), glm::vec3(0.9f, 0.85f, 0.7f),
                       glm::vec3(0.15f, 0.08f, 0.03f)},
                      0.01f);
}

/// Writes small_pattern() to path; false on failure.
inline bool write_small_pattern(const std::string& path) {
  const std::string bytes = encode_pattern(small_pattern());
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace test
}  // namespace feathers
