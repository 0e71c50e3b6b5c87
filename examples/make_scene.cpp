// Writes examples/scene.rib: a camera, lights, a round body and a fan of
// feathers on it, each feather a Procedural "DynamicLoad" call to
// feather_detail with its payload and the bound the core computes for it.
//
//   feather-example-scene -o examples/scene.rib
//
// The scene is committed; a test checks that this program still writes it
// byte for byte.
#include "feathers/core/expand.h"
#include "feathers/core/payload.h"
#include "feathers/core/rib_writer.h"
#include "feathers/core/vane.h"
#include "feathers/io/output_file.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>

using namespace feathers;

namespace {

constexpr float kPi = 3.14159265358979323846f;

/// A feather rooted on the unit sphere at (longitude, latitude) in degrees,
/// lying down along the body (toward -y) and rising `incline` degrees.
Feather make_feather(std::uint64_t id, float longitude, float latitude, float length,
                     float incline, const glm::vec3& color) {
  const float lo = longitude * kPi / 180.0f, la = latitude * kPi / 180.0f;
  const glm::vec3 n(std::cos(la) * std::sin(lo), std::sin(la), std::cos(la) * std::cos(lo));
  const glm::vec3 root = n;
  glm::vec3 back = glm::vec3(0, -1, 0) - glm::dot(glm::vec3(0, -1, 0), n) * n;
  back = glm::length(back) > 1e-4f ? glm::normalize(back) : glm::vec3(0, 0, -1);
  const float inc = incline * kPi / 180.0f;
  const glm::vec3 dir = std::cos(inc) * back + std::sin(inc) * n;
  FeatherPose pose;
  pose.skin_normal = n;
  pose.rachis = {root, root + dir * (length / 3.0f),
                 root + dir * (2.0f * length / 3.0f) - n * (0.02f * length),
                 root + dir * length - n * (0.08f * length)};
  VaneShape shape;
  shape.side_scale = {1.0f, 0.8f};
  build_vane(shape, pose);
  Feather f;
  f.id = id;
  f.barb_density = 90.0f;
  f.barb_width_root = 0.006f;
  f.barb_width_tip = 0.002f;
  f.rachis_width_root = 0.025f;
  f.rachis_width_tip = 0.006f;
  f.color = color;
  f.params[kLeft] = f.params[kRight] = vane_params(shape);
  f.poses.push_back(pose);
  return f;
}

void bound_array(const Bounds& b, float out[6]) {
  out[0] = b.lo.x;
  out[1] = b.hi.x;
  out[2] = b.lo.y;
  out[3] = b.hi.y;
  out[4] = b.lo.z;
  out[5] = b.hi.z;
}

std::string scene() {
  std::string out;
  RibWriter rib(out);
  rib.header();
  rib.comment(
      "A fan of feathers on a round body. Each feather is a Procedural \"DynamicLoad\"\n"
      "call to feather_detail. The search path below finds feather_detail.so in the\n"
      "build tree when the renderer runs from the top of the source tree (a relative\n"
      "path is taken from the renderer's working directory); elsewhere, put the folder\n"
      "holding it (e.g. <prefix>/lib/feathers) in front of the \"@\".");
  const char* searchpath[] = {"build/dso:@"};
  rib.request("Option").str("searchpath").str("string procedural").strings(searchpath, 1);
  const char* display[] = {"rgba"};
  rib.request("Display").str("scene.tif").str("tiff").str(display[0]);
  rib.request("Format").num(640).num(480).num(1.0f);
  rib.request("PixelSamples").num(4.0f).num(4.0f);
  rib.request("ShadingRate").num(1.0f);
  const float fov = 32.0f;
  rib.request("Projection").str("perspective").str("fov").floats(&fov, 1);
  // The camera looks down +z at the body's front (its -z side).
  rib.request("Translate").num(0.0f).num(0.45f).num(6.0f);
  rib.request("WorldBegin");
  const float ambient = 0.12f, key = 1.1f, fill = 0.35f;
  const float key_from[3] = {-2, 3, -3}, fill_from[3] = {2, 0, -2}, origin[3] = {0, 0, 0};
  rib.request("LightSource").str("ambientlight").num(1).str("intensity").floats(&ambient, 1);
  rib.request("LightSource").str("distantlight").num(2).str("intensity").floats(&key, 1)
      .str("from").floats(key_from, 3).str("to").floats(origin, 3);
  rib.request("LightSource").str("distantlight").num(3).str("intensity").floats(&fill, 1)
      .str("from").floats(fill_from, 3).str("to").floats(origin, 3);
  rib.request("AttributeBegin");
  rib.comment("The body.");
  const float body[3] = {0.32f, 0.27f, 0.22f};
  rib.request("Color").floats(body, 3);
  rib.request("Surface").str("matte");
  rib.request("Sphere").num(1.0f).num(-1.0f).num(1.0f).num(360.0f);
  rib.request("AttributeEnd");
  rib.request("AttributeBegin");
  rib.comment("The feathers, one procedural each, bound from feathers::set_bound.");
  const float ks = 0.15f, rough = 0.15f;
  rib.request("Surface").str("plastic").str("Ks").floats(&ks, 1).str("roughness").floats(&rough, 1);
  std::uint64_t id = 1;
  for (int row = 0; row < 3; ++row) {
    for (int k = -2; k <= 2; ++k) {
      const float longitude = 180.0f + 16.0f * float(k) + 8.0f * float(row % 2);
      const float latitude = 35.0f - 17.0f * float(row);
      const float length = 1.1f + 0.25f * float(row);
      const glm::vec3 color(0.55f - 0.1f * float(row), 0.36f - 0.05f * float(row) + 0.02f * float(k),
                            0.2f);
      FeatherSet set;
      set.feathers.push_back(make_feather(id++, longitude, latitude, length, 18.0f, color));
      float b[6];
      bound_array(set_bound(set), b);
      const std::string payload = encode_payload(set);
      const char* args[] = {"feather_detail", payload.c_str()};
      rib.request("Procedural").str("DynamicLoad").strings(args, 2).floats(b, 6);
    }
  }
  rib.request("AttributeEnd");
  rib.request("WorldEnd");
  rib.finish();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h"))) {
    std::cout << "usage: feather-example-scene -o FILE.rib\n"
                 "Writes the example RIB scene (camera, lights, a body and 15 feathers as\n"
                 "Procedural \"DynamicLoad\" calls to feather_detail). '-' writes to stdout.\n";
    return 0;
  }
  if (argc != 3 || std::strcmp(argv[1], "-o") != 0) {
    std::cerr << "feather-example-scene: error: usage: feather-example-scene -o FILE.rib\n";
    return 1;
  }
  const std::string text = scene();
  if (!std::strcmp(argv[2], "-")) {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return std::fflush(stdout) == 0 ? 0 : 1;
  }
  std::string error;
  if (!write_file_atomically(argv[2], text, error)) {
    std::cerr << "feather-example-scene: error: " << error << "\n";
    return 1;
  }
  return 0;
}
