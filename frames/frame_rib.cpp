#include "frame_rib.h"

#include "feathers/frames/generator.h"

#include <glm/geometric.hpp>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

void write_frame_begin(RibWriter& rib, const RibgenOptions& options, int frame) {
  if (!options.procedural_searchpath.empty()) {
    const char* sp[1] = {options.procedural_searchpath.c_str()};
    rib.request("Option").str("searchpath").str("string procedural").strings(sp, 1);
  }
  if (!options.shader_searchpath.empty()) {
    const char* sp[1] = {options.shader_searchpath.c_str()};
    rib.request("Option").str("searchpath").str("string shader").strings(sp, 1);
  }
  const std::string archive_path = options.archive_searchpath + ":&";
  const char* ap[1] = {archive_path.c_str()};
  rib.request("Option").str("searchpath").str("string archive").strings(ap, 1);
  rib.request("FrameBegin").num(frame);
}

void write_world_to_camera(RibWriter& rib, const glm::vec3& p, const glm::vec3& r,
                           const glm::vec3& u, const glm::vec3& f) {
  const float m[16] = {r.x, u.x, f.x, 0, r.y, u.y, f.y, 0, r.z, u.z, f.z, 0,
                       -glm::dot(r, p), -glm::dot(u, p), -glm::dot(f, p), 1};
  rib.request("Transform").floats(m, 16);
}

void write_vec(RibWriter& rib, const glm::vec3& v) {
  const float a[3] = {v.x, v.y, v.z};
  rib.floats(a, 3);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
