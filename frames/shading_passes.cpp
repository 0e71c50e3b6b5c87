#include "feathers/frames/shading_passes.h"

#include "frame_rib.h"

#include "feathers/core/input_error.h"
#include "feathers/core/shading.h"
#include "feathers/frames/generator.h"
#include "feathers/io/frame_range.h"
#include "feathers/io/output_file.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

constexpr float kPi = 3.14159265358979f;

/// An orthonormal frame whose third axis is f (unit), left-handed as
/// RenderMan's camera space: x right, y up, z forward.
void frame_along(const glm::vec3& f, glm::vec3& r, glm::vec3& u) {
  glm::vec3 up(0.0f, 1.0f, 0.0f);
  if (std::fabs(glm::dot(up, f)) > 0.999f) up = glm::vec3(1.0f, 0.0f, 0.0f);
  r = glm::normalize(glm::cross(up, f));
  u = glm::cross(f, r);
}

/// World-to-camera for a camera at p looking along f, as Transform takes it
/// (row vectors).
void write_view(RibWriter& rib, const glm::vec3& p, const glm::vec3& f) {
  glm::vec3 r, u;
  frame_along(f, r, u);
  write_world_to_camera(rib, p, r, u, f);
}

/// Object-to-world placing an object at p with its +z along f.
void write_placement(RibWriter& rib, const glm::vec3& p, const glm::vec3& f) {
  glm::vec3 r, u;
  frame_along(f, r, u);
  const float m[16] = {r.x, r.y, r.z, 0, u.x, u.y, u.z, 0, f.x, f.y, f.z, 0, p.x, p.y, p.z, 1};
  rib.request("ConcatTransform").floats(m, 16);
}

std::string shadow_folder(const RibgenOptions& options) {
  if (!options.shadow_folder.empty()) return options.shadow_folder;
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(options.out_dir, ec);
  return ec ? options.out_dir : p.lexically_normal().string();
}

const ShaderParam* find_param(const FeatherSystem& s, const char* name) {
  for (const ShaderParam& p : s.shading)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace

ShadingMode parse_shading_mode(const std::string& text, const std::string& what) {
  if (text == "rsl") return ShadingMode::kRsl;
  if (text == "ris") return ShadingMode::kRis;
  if (text == "none") return ShadingMode::kNone;
  throw InputError(what + ": expected \"rsl\", \"ris\" or \"none\", got \"" + text + "\"");
}

ShadingMode shading_mode(const Groom& groom, const RibgenOptions& options) {
  if (!options.shading_mode.empty()) return parse_shading_mode(options.shading_mode, "--shading");
  return parse_shading_mode(groom.shading_mode, groom.path + ": shading.mode");
}

const std::vector<BoundParam>& feather_bound_params() {
  static const std::vector<BoundParam> params = {
      {"Ka", "float"},           {"Kd", "float"},           {"Ks", "float"},
      {"roughness", "float"},    {"fibrediffuse", "float"}, {"specularcolor", "color"},
      {"rootcolor", "color"},    {"tipcolor", "color"},     {"tipfadestart", "float"},
      {"tipfadeend", "float"},   {"specbandstart", "float"}, {"specbandend", "float"},
      {"specbandfade", "float"}, {shading::kTextureParam, "string"}};
  return params;
}

bool write_feather_binding(RibWriter& rib, const Groom& groom, const FeatherSystem& system,
                           ShadingMode mode) {
  if (mode == ShadingMode::kNone) return false;
  rib.request("AttributeBegin");
  if (mode == ShadingMode::kRsl) {
    rib.request("Surface").str(groom.feather_surface);
    for (const BoundParam& b : feather_bound_params()) {
      const ShaderParam* p = find_param(system, b.name);
      if (!p) continue;
      rib.str(std::string(b.type) + " " + b.name);
      if (p->type == "string") {
        const char* text[1] = {p->text.c_str()};
        rib.strings(text, 1);
      } else {
        rib.floats(p->values.data(), p->values.size());
      }
    }
    return true;
  }
  // RIS: the DSO's per-barb colour reaches the BxDF through a PxrPrimvar
  // pattern; the groom's weights map onto the hair lobes.
  const std::string cs = "feathers_" + system.name + "_Cs";
  rib.request("Pattern").str("PxrPrimvar").str(cs).str("string varname");
  const char* varname[1] = {shading::kColor};
  rib.strings(varname, 1).str("string type");
  const char* type[1] = {"color"};
  rib.strings(type, 1);
  const std::string ref = cs + ":resultRGB";
  const char* refs[1] = {ref.c_str()};
  rib.request("Bxdf").str("PxrMarschnerHair").str("feathers_" + system.name + "_bxdf");
  for (const char* lobe : {"diffuseColor", "specularColorTRT", "specularColorTT"})
    rib.str(std::string("reference color ") + lobe).strings(refs, 1);
  if (const ShaderParam* kd = find_param(system, "Kd"))
    rib.str("float diffuseGain").floats(kd->values.data(), 1);
  if (const ShaderParam* ks = find_param(system, "Ks"))
    rib.str("float specularGainR").floats(ks->values.data(), 1);
  if (const ShaderParam* sc = find_param(system, "specularcolor"))
    rib.str("color specularColorR").floats(sc->values.data(), 3);
  return true;
}

void write_skin_binding(RibWriter& rib, const Groom& groom, ShadingMode mode) {
  if (mode != ShadingMode::kRis) {
    rib.request("Surface").str(groom.skin_surface);
    return;
  }
  rib.request("Bxdf").str("PxrDiffuse").str("feathers_skin_bxdf").str("color diffuseColor");
  write_vec(rib, groom.skin_color);
}

void write_render_options(RibWriter& rib, ShadingMode mode) {
  if (mode != ShadingMode::kRis) return;
  rib.request("Hider").str("raytrace");
  rib.request("Integrator").str("PxrPathTracer").str("feathers_integrator");
}

std::vector<ShadowMap> shadow_maps(const Groom& groom, const RibgenOptions& options, int frame) {
  std::vector<ShadowMap> maps;
  if (!(groom.shadows.enabled || options.shadows) || options.archives_only || !groom.header.empty())
    return maps;
  if (shading_mode(groom, options) == ShadingMode::kRis) return maps;  // RIS traces its shadows
  const bool deep = groom.shadows.deep || options.deep_shadows;
  const std::string stem = groom.name + "." + frame_digits(frame);
  const std::string folder = shadow_folder(options);
  for (std::size_t i = 0; i < groom.lights.size(); ++i) {
    const Light& l = groom.lights[i];
    if (!l.shadow || (l.type != "distant" && l.type != "spot")) continue;
    ShadowMap m;
    m.light = i;
    m.map = folder + "/" + stem + "." + l.name + (deep ? ".dsm" : ".shd");
    m.pass = stem + ".shadow_" + l.name + ".rib";
    maps.push_back(std::move(m));
  }
  return maps;
}

void write_lights(RibWriter& rib, const Groom& groom, ShadingMode mode,
                  const std::vector<ShadowMap>& maps) {
  if (mode == ShadingMode::kRis) {
    for (const Light& l : groom.lights) {
      const glm::vec3 dir = l.to - l.from;
      if (l.type == "ambient") {
        rib.request("Light").str("PxrDomeLight").str(l.name);
      } else {
        rib.request("AttributeBegin");
        if (l.type == "point")
          rib.request("Translate").num(l.from.x).num(l.from.y).num(l.from.z);
        else
          write_placement(rib, l.from, glm::normalize(dir));
        const char* shader = l.type == "distant" ? "PxrDistantLight"
                             : l.type == "spot"  ? "PxrDiskLight"
                                                 : "PxrSphereLight";
        rib.request("Light").str(shader).str(l.name);
      }
      rib.str("float intensity").floats(&l.intensity, 1).str("color lightColor");
      write_vec(rib, l.color);
      if (l.type == "spot") {
        const float softness = l.cone_angle > 0.0f ? l.cone_delta / l.cone_angle : 0.0f;
        rib.str("float coneAngle").floats(&l.cone_angle, 1);
        rib.str("float coneSoftness").floats(&softness, 1);
      }
      if (l.type != "ambient") rib.request("AttributeEnd");
    }
    return;
  }
  int handle = 1;
  for (std::size_t i = 0; i < groom.lights.size(); ++i) {
    const Light& l = groom.lights[i];
    const ShadowMap* map = nullptr;
    for (const ShadowMap& m : maps)
      if (m.light == i) map = &m;
    const std::string shader = map ? "shadow" + l.type : l.type + "light";
    rib.request("LightSource").str(shader).num(handle++).str("intensity").floats(&l.intensity, 1);
    rib.str("lightcolor");
    write_vec(rib, l.color);
    if (l.type != "ambient") {
      rib.str("from");
      write_vec(rib, l.from);
    }
    if (l.type == "distant" || l.type == "spot") {
      rib.str("to");
      write_vec(rib, l.to);
    }
    if (l.type == "spot") {
      // The standard spotlight takes its angles in radians.
      const float cone = l.cone_angle * kPi / 180.0f, delta = l.cone_delta * kPi / 180.0f;
      rib.str("coneangle").floats(&cone, 1);
      rib.str("conedeltaangle").floats(&delta, 1);
      rib.str("beamdistribution").floats(&l.beam_distribution, 1);
    }
    if (map) {
      const char* name[1] = {map->map.c_str()};
      rib.str("string shadowname").strings(name, 1);
    }
  }
}

std::size_t write_shadow_passes(const Groom& groom, const RibgenOptions& options, int frame,
                                const std::vector<ShadowMap>& maps, const ShadowScene& scene) {
  std::size_t bytes = 0;
  const bool deep = groom.shadows.deep || options.deep_shadows;
  Bounds bound = scene.bound;
  if (bound.empty()) bound.add(glm::vec3(0.0f));
  const glm::vec3 center = 0.5f * (bound.lo + bound.hi);
  const float radius = std::max(0.5f * glm::length(bound.extent()), 1e-3f);
  for (const ShadowMap& m : maps) {
    const Light& l = groom.lights[m.light];
    const glm::vec3 f = glm::normalize(l.to - l.from);
    // The light's camera: a spot light's own position; for a distant light,
    // outside the bound, looking along the light.
    const glm::vec3 eye = l.type == "spot" ? l.from : center - f * (2.0f * radius);
    glm::vec3 r, u;
    frame_along(f, r, u);
    float w = 0.0f, znear = std::numeric_limits<float>::infinity(), zfar = 0.0f;
    for (int c = 0; c < 8; ++c) {
      const glm::vec3 p((c & 1) ? bound.hi.x : bound.lo.x, (c & 2) ? bound.hi.y : bound.lo.y,
                        (c & 4) ? bound.hi.z : bound.lo.z);
      const glm::vec3 q = p - eye;
      w = std::max({w, std::fabs(glm::dot(r, q)), std::fabs(glm::dot(u, q))});
      znear = std::min(znear, glm::dot(f, q));
      zfar = std::max(zfar, glm::dot(f, q));
    }
    w = std::max(w * 1.02f, 1e-6f);
    zfar = std::max(zfar * 1.02f, 1e-2f);
    znear = std::clamp(znear * 0.98f, zfar * 1e-4f, zfar * 0.5f);

    std::string text;
    {
      RibWriter rib(text, options.rib_format);
      rib.header();
      rib.comment("shadow pass of light \"" + l.name + "\" (" + l.type + ") for " + groom.name +
                  " frame " + std::to_string(frame) + (deep ? ": a deep shadow map" : ": a depth map"));
      write_frame_begin(rib, options, frame);
      const ShadowDisplay display = shadow_display(deep, groom.renderer, nullptr);
      rib.request("Display").str(m.map).str(display.driver).str(display.mode);
      rib.request("Format").num(groom.shadows.resolution).num(groom.shadows.resolution).num(1.0f);
      const float samples = deep ? 4.0f : 1.0f;
      rib.request("PixelSamples").num(samples).num(samples);
      rib.request("PixelFilter").str("box").num(1.0f).num(1.0f);
      rib.request("ShadingRate").num(groom.shading_rate);
      if (l.type == "spot") {
        const float fov = std::min(2.0f * l.cone_angle, 179.0f);
        rib.request("Projection").str("perspective").str("fov").floats(&fov, 1);
      } else {
        rib.request("Projection").str("orthographic");
        rib.request("ScreenWindow").num(-w).num(w).num(-w).num(w);
      }
      rib.request("Clipping").num(znear).num(zfar);
      write_view(rib, eye, f);
      rib.request("WorldBegin");
      if (scene.mesh && scene.skin_points) {
        rib.request("AttributeBegin");
        rib.comment("the skin");
        std::vector<float> P;
        P.reserve(scene.skin_points->size() * 3);
        for (const glm::vec3& p : *scene.skin_points) P.insert(P.end(), {p.x, p.y, p.z});
        rib.request("PointsPolygons")
            .ints(scene.mesh->polygon_sizes.data(), scene.mesh->polygon_sizes.size());
        rib.ints(scene.mesh->polygon_vertices.data(), scene.mesh->polygon_vertices.size());
        rib.str("P").floats(P.data(), P.size());
        rib.request("AttributeEnd");
      }
      rib.request("AttributeBegin");
      rib.comment("the feathers");
      rib.splice(scene.calls);
      rib.request("AttributeEnd");
      rib.request("WorldEnd");
      rib.request("FrameEnd");
    }
    std::string error;
    std::size_t written = 0;
    if (!write_rib_file(options.out_dir + "/" + m.pass, text, options.rib_compression, written,
                        error))
      throw InputError(error);
    bytes += written;
  }
  return bytes;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
