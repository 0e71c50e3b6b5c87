// The OBJ reader: any bytes give a mesh or an InputError, never a crash or
// another exception; an accepted mesh's indices are all in range.
#include "feathers/io/cache.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_file("mesh.obj", data, size);
  feathers::Mesh m;
  try {
    m = feathers::read_obj(path);
  } catch (const feathers::InputError&) {
    return 0;
  }
  const int points = int(m.points.size());
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= points) fuzz::fail("triangle index out of range");
  for (int v : m.polygon_vertices)
    if (v < 0 || v >= points) fuzz::fail("polygon index out of range");
  if (!m.polygon_uvs.empty() && m.polygon_uvs.size() != m.polygon_vertices.size())
    fuzz::fail("uv indices not parallel to vertex indices");
  for (int u : m.polygon_uvs)
    if (u < 0 || u >= int(m.uvs.size())) fuzz::fail("uv index out of range");
  (void)feathers::vertex_normals(m, m.points);
  return 0;
}
