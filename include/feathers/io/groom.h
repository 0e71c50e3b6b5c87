// The groom: a JSON file naming the animation cache, the frames, the camera
// and lights, and one or more feather systems. docs/groom.md lists every
// key, its type and its default. Paths are relative to the groom file.
#pragma once

#include "feathers/core/input_error.h"
#include "feathers/core/vane.h"
#include "feathers/io/renderer_family.h"
#include "feathers/io/solver_settings.h"
#include "feathers/io/texture_map.h"

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// A per-feather value: a constant, or one channel of a map at the
/// follicle's UV, times scale plus offset.
struct Attribute {
  Attribute() = default;
  /// A constant attribute.
  Attribute(float value) : constant(value) {}  // NOLINT: implicit on purpose

  float constant = 0.0f;
  std::shared_ptr<const TextureMap> map;
  int channel = 0;  ///< 0..3: r, g, b, a
  float scale = 1.0f;
  float offset = 0.0f;

  float at(const glm::vec2& uv) const {
    return map ? map->sample(uv)[channel] * scale + offset : constant;
  }
  bool is_map() const { return map != nullptr; }
};

/// A per-feather colour: a constant, or a map's RGB at the UV times scale.
struct ColorAttribute {
  glm::vec3 constant{1.0f};
  std::shared_ptr<const TextureMap> map;
  float scale = 1.0f;

  glm::vec3 at(const glm::vec2& uv) const {
    return map ? glm::vec3(map->sample(uv)) * scale : constant;
  }
  bool is_map() const { return map != nullptr; }
};

/// A shader parameter as the groom sets it: an RSL type ("float", "color",
/// "string"), the name, and its value (1 float, 3 floats, or text).
struct ShaderParam {
  std::string type;
  std::string name;
  std::vector<float> values;
  std::string text;
};

struct FeatherSystem {
  std::string name;
  std::uint64_t seed = 1;

  /// Where feathers grow: texels whose red channel is >= 0.5; nullptr: everywhere.
  std::shared_ptr<const TextureMap> region;
  /// The groom's bare skin (Groom::bare), where no follicle of any system
  /// grows: texels whose red channel is >= 0.5; nullptr: none.
  std::shared_ptr<const TextureMap> bare;
  /// Multiplies the follicle density, in [0, 1]: 0 grows nothing there.
  Attribute density{1.0f};
  /// Distance between neighbouring follicles as a fraction of the rachis
  /// length there (where density is 1): spacing = spacing_factor * length / sqrt(density).
  float spacing_factor = 0.5f;
  /// Explicit follicles (UV pairs), placed in addition to the sampled ones.
  std::vector<glm::vec2> follicles;
  /// Refuse a groom that would place more follicles than this.
  int max_follicles = 2000000;

  // Grooming, in degrees and scene units.
  Attribute length{1.0f};       ///< rachis length: the feather-size map
  Attribute inclination{20.0f}; ///< angle of the rachis above the skin's tangent plane
  Attribute polar{0.0f};        ///< direction about the normal, from the skin's +u tangent
  Attribute roll{0.0f};         ///< twist of the vane about the rachis
  Attribute curvature{10.0f};   ///< bend of the rachis toward the skin over its length
  Attribute stiffness{0.9f};    ///< for dynamics, in [0, 1]
  /// Interpenetration's layering: where feathers of different layers meet,
  /// the higher one lies on top, whatever their positions (coverts over
  /// flight feathers, a wing over the body's feathers); feathers of the same
  /// layer are layered by position. Any number in [-1e6, 1e6].
  Attribute layer{0.0f};

  // Barbs; widths are fractions of the rachis length.
  Attribute barbs{60.0f};  ///< barbs per side at full detail
  Attribute barb_width_root{0.004f};
  Attribute barb_width_tip{0.0015f};
  Attribute rachis_width_root{0.02f};
  Attribute rachis_width_tip{0.005f};
  ColorAttribute color;
  VaneShape vane;
  bool ribbons = true;  ///< barbs lie in the vane (payload flag)
  float lod = 1.0f;     ///< payload lod: barbs per side per pixel of rachis length

  /// Pigmentation pattern: a preset name ("eyespot", "stripes", "spots") or
  /// a parameter file (relative to the groom's folder); empty for none.
  /// ribgen simulates it once per variation on this system's vane shape.
  std::string pattern;
  /// Variations of the pattern, 1 .. 64; each feather takes one by its
  /// follicle id.
  int pattern_variations = 4;

  /// The parameters of Surface "feather" this system's groom sets
  /// (`shading`), in the order written; the others keep the shader's defaults.
  std::vector<ShaderParam> shading;
};

struct Light {
  std::string type = "distant";  ///< "distant", "spot", "point" or "ambient"
  std::string name;              ///< names its shadow map files; "light<i>" by default
  glm::vec3 from{0.0f, 10.0f, -10.0f};
  glm::vec3 to{0.0f};
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
  // A spot light's cone, in degrees: full light within cone_angle -
  // cone_delta of the axis, none beyond cone_angle.
  float cone_angle = 30.0f;
  float cone_delta = 5.0f;
  float beam_distribution = 2.0f;
  bool shadow = true;  ///< casts a shadow when shadows are on (distant and spot lights)
};

/// Shadow passes: one depth map (or deep shadow map) per distant or spot
/// light, per frame, bound in the beauty pass (RSL shading only).
struct ShadowSettings {
  bool enabled = false;
  int resolution = 1024;  ///< square maps
  bool deep = false;      ///< deep shadow maps ("deepshad") instead of depth maps
};

/// The beauty frame's image: Display, Quantize and Exposure, written in
/// the frame header before WorldBegin (not with `header`, which writes its
/// own). The defaults give a display-encoded 8-bit image (gamma 2.2) that
/// looks as the preview's PNG does; gamma 1 with float quantisation gives
/// linear floats, as the preview's EXR holds.
struct DisplaySettings {
  /// The values quantised to: Quantize's "one" and "max" are 255 (8-bit),
  /// 65535 (16-bit) or 0 (float: not quantised).
  enum class Quantize { k8Bit, k16Bit, kFloat };

  std::string file = "NAME.####.tif";  ///< Display's name; NAME and #### are replaced
  /// Display's type: a portable name ("tiff", "exr", "framebuffer") written
  /// as Groom::renderer names it, or a renderer's own driver, as given.
  std::string driver = "tiff";
  std::string mode = "rgba";           ///< one of RISpec's modes: rgb rgba rgbz rgbaz a z az
  Quantize quantize = Quantize::k8Bit;
  float gamma = 2.2f;  ///< Exposure 1 gamma: the image holds colour^(1/gamma)
};

struct Groom {
  std::string path;  ///< of the groom file itself
  std::string folder;  ///< its folder, which relative paths start from

  // The cache: an OBJ sequence, or a rest OBJ and a PC2 file (paths resolved).
  std::string obj_sequence;
  std::string rest_obj;
  std::string pc2;
  int rest_frame = 1;
  std::string frames;  ///< default frame range ("1-24"); empty: the cache's range

  // The scene header, unless `header` names a RIB file included as is.
  std::string header;
  int width = 640, height = 480;
  float pixel_aspect = 1.0f;
  int pixel_samples = 4;
  float shading_rate = 1.0f;
  DisplaySettings display;
  glm::vec3 camera_position{0.0f, 0.0f, -10.0f};
  glm::vec3 camera_look_at{0.0f};
  glm::vec3 camera_up{0.0f, 1.0f, 0.0f};
  float fov = 35.0f;
  std::vector<Light> lights;
  bool skin = true;                    ///< write the skin as PointsPolygons
  glm::vec3 skin_color{0.3f, 0.25f, 0.2f};
  std::string skin_surface = "feather_skin";
  std::string feather_surface = "feather";
  /// How feathers, skin and lights are shaded: "rsl" (Surface and
  /// LightSource shaders), "ris" (RenderMan 21+ Bxdf and Light) or "none"
  /// (RSL lights and skin, the feathers left to the scene's own binding).
  std::string shading_mode = "rsl";
  ShadowSettings shadows;

  // Output.
  std::string name = "feathers";  ///< NAME of NAME.####.rib
  int group_size = 200;           ///< feathers per DelayedReadArchive
  int feathers_per_procedural = 1;

  // Motion blur: the shutter, in frames relative to the frame (e.g. 0 to
  // 0.5), sampled at motion_samples evenly spaced times. Open == close, or
  // one sample, is no motion blur.
  float shutter_open = 0.0f;
  float shutter_close = 0.0f;
  int motion_samples = 2;

  bool motion_blur() const { return shutter_close > shutter_open && motion_samples > 1; }

  SolverSettings solvers;

  /// The creature's bare skin (beak, eyes, legs and feet): texels whose red
  /// channel is >= 0.5. No system grows a follicle there (each system holds
  /// it as FeatherSystem::bare), and the coverage measure leaves it out.
  /// nullptr: no bare skin.
  std::shared_ptr<const TextureMap> bare;

  /// The renderers the frames are written for, where they disagree on names
  /// (display and shadow-map drivers: renderer_family.h).
  RendererFamily renderer = RendererFamily::kAny;

  std::vector<FeatherSystem> systems;
};

/// Reads and checks a groom. Throws InputError naming the file and the key
/// ("bird.groom.json: systems[0].inclination: expected a number or a map")
/// for unknown keys, wrong types, out-of-range values and unreadable maps.
Groom read_groom(const std::string& path);

/// Checks a groom given as JSON text, as read_groom() does a file: `path`
/// names it in messages and as Groom::path, and the groom's relative paths
/// (cache, maps, patterns, header) are taken from `folder` (empty: ".").
Groom parse_groom(const std::string& text, const std::string& path, const std::string& folder);

FEATHERS_NAMESPACE_END
}  // namespace feathers
