// How ribgen binds shading: the feathers' surface (RSL Surface "feather" or
// RIS Bxdf "PxrMarschnerHair"), the skin's, the lights of the beauty pass,
// and the shadow passes that the RSL lights read. docs/shading.md lists
// exactly what each mode writes.
//
// Modes (Groom::shading_mode, or RibgenOptions::shading_mode):
// - "rsl": Surface "feather" with the system's parameters inside each
//   archive's attribute block, Surface "feather_skin" on the skin,
//   LightSource lights (shadowdistant/shadowspot with shadow passes).
// - "ris" (RenderMan 21 and later): PxrPrimvar patterns reading the DSO's
//   Cs, Bxdf "PxrMarschnerHair" on the feathers, Bxdf "PxrDiffuse" on the
//   skin, Light "PxrDistantLight" (and kin) instead of LightSource.
// - "none": nothing bound to the feathers (the scene binds its own); the
//   skin and lights as in "rsl".
#pragma once

#include "feathers/core/bezier.h"
#include "feathers/core/rib_writer.h"
#include "feathers/io/groom.h"
#include "feathers/io/mesh.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct RibgenOptions;

enum class ShadingMode { kRsl, kRis, kNone };

/// "rsl", "ris" or "none"; throws InputError naming `what` otherwise.
ShadingMode parse_shading_mode(const std::string& text, const std::string& what);

/// The mode a frame is written in: the options' when set, else the groom's.
ShadingMode shading_mode(const Groom& groom, const RibgenOptions& options);

/// A parameter ribgen may write on Surface "feather": its name and RSL type
/// (uniform, as every shader parameter but Nskin). tests/test_shader_params.cpp
/// checks each against shaders/feather.sl.
struct BoundParam {
  const char* name;
  const char* type;
};

/// Every parameter write_feather_binding can write in RSL mode, in the
/// shader's order.
const std::vector<BoundParam>& feather_bound_params();

/// Opens the feathers' attribute block in an archive and binds the system's
/// shading in it; false (nothing written) in mode "none". When it returns
/// true, the caller closes the block with AttributeEnd after the procedurals.
bool write_feather_binding(RibWriter& rib, const Groom& groom, const FeatherSystem& system,
                           ShadingMode mode);

/// The skin's shading: Surface skin.surface (RSL, "none"), or
/// Bxdf "PxrDiffuse" with the skin colour (RIS).
void write_skin_binding(RibWriter& rib, const Groom& groom, ShadingMode mode);

/// Before WorldBegin, what the mode needs of the renderer: in RIS,
/// Hider "raytrace" and Integrator "PxrPathTracer"; nothing otherwise.
void write_render_options(RibWriter& rib, ShadingMode mode);

/// One shadow map of a frame: the light it belongs to and the map's path as
/// written in the RIB (the shadow pass's Display, the beauty's shadowname).
struct ShadowMap {
  std::size_t light = 0;  ///< index in Groom::lights
  std::string map;        ///< e.g. /abs/out/bird.0001.light0.shd
  std::string pass;       ///< the pass's file name in the output folder: bird.0001.shadow_light0.rib
};

/// The shadow maps of a frame: one per distant or spot light with `shadow`,
/// when shadows are on (groom or options), the mode is RSL, and the frame
/// writes the groom's lights (no user header, not archives only). Else none.
std::vector<ShadowMap> shadow_maps(const Groom& groom, const RibgenOptions& options, int frame);

/// The beauty pass's lights, after WorldBegin: LightSource (RSL, "none"),
/// with shadowdistant/shadowspot and "string shadowname" for the lights
/// that have a map; Light (RIS).
void write_lights(RibWriter& rib, const Groom& groom, ShadingMode mode,
                  const std::vector<ShadowMap>& maps);

/// What a shadow pass draws: the skin (at the frame's first motion sample)
/// and the frame's DelayedReadArchive calls, with the bound of everything.
struct ShadowScene {
  const Mesh* mesh = nullptr;
  const std::vector<glm::vec3>* skin_points = nullptr;  ///< null: no skin
  std::string calls;  ///< RIB text: the DelayedReadArchive calls
  Bounds bound;       ///< of the skin and every feather
};

/// Writes each map's pass, NAME.####.shadow_<light>.rib in the output folder
/// (atomically): the light's camera (orthographic along a distant light,
/// fitted to the bound; perspective through a spot light's cone), Display
/// of the map ("shadow" "z", or "deepshad" "deepopacity"), the skin and the
/// archives. Returns the bytes written; throws InputError when a file cannot
/// be written.
std::size_t write_shadow_passes(const Groom& groom, const RibgenOptions& options, int frame,
                                const std::vector<ShadowMap>& maps, const ShadowScene& scene);

FEATHERS_NAMESPACE_END
}  // namespace feathers
