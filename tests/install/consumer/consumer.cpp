// Encodes a feather with the installed core, expands it through the
// installed feather_detail.so under the stub Ri layer, and prints what came
// back. Exit 0 only when the DSO emitted curves and no Ri misuse.
#include <feathers/core/expand.h>
#include <feathers/core/payload.h>
#include <feathers/ri/procedural_host.h>
#include <feathers/ri/ri_stub.h>
#include <feathers/core/vane.h>

#include <cstdio>

int main() {
  using namespace feathers;
  FeatherSet set;
  Feather f;
  f.id = 1;
  f.barb_density = 20.0f;
  f.barb_width_root = 0.01f;
  f.barb_width_tip = 0.005f;
  f.rachis_width_root = 0.03f;
  f.rachis_width_tip = 0.01f;
  VaneShape shape;
  f.params[kLeft] = f.params[kRight] = vane_params(shape);
  FeatherPose pose;
  pose.rachis = {glm::vec3(0, 0, 0), glm::vec3(0, 0, 0.4f), glm::vec3(0, 0.1f, 0.8f),
                 glm::vec3(0, 0.2f, 1.2f)};
  build_vane(shape, pose);
  f.poses.push_back(pose);
  set.feathers.push_back(f);
  const std::string payload = encode_payload(set);

  ri::ProceduralDso dso;
  if (!dso.open(FEATHER_DETAIL_PATH)) {
    std::fprintf(stderr, "%s\n", dso.error().c_str());
    return 1;
  }
  ri::CaptureTarget capture;
  {
    ri::TargetScope scope(capture);
    RtPointer data = dso.convert(payload.c_str());
    if (!data) return 1;
    dso.subdivide(data, RI_INFINITY);
    dso.free(data);
  }
  std::size_t curves = 0;
  for (const auto& c : capture.curves()) curves += c.nvertices.size();
  std::printf("%zu curves, %zu Ri errors\n", curves, capture.errors().size());
  return curves > 0 && capture.errors().empty() ? 0 : 1;
}
