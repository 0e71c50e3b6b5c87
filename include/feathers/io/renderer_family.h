// The names RenderMan renderers disagree on: display drivers.
//
// RISpec 3.2 names two display types every renderer knows ("framebuffer"
// and "file"); the rest are each renderer's own. A groom names a driver by
// a portable name and the renderer family it is rendered with, and the
// frame is written with that family's name for it:
//
//   portable       any            prman       3delight     aqsis
//   "tiff"         "tiff"         "tiff"      "tiff"       "tiff"
//   "exr"          (none)         "openexr"   "exr"        "exr"
//   "framebuffer"  "framebuffer"  "it"        "idisplay"   "framebuffer"
//
// Any other driver name is written as given. The shadow passes' maps:
//
//   depth map      "shadow" "z"   "shadow"    "shadowmap"  "shadow"
//   deep shadows   "deepshad"     "deepshad"  "dsm"        (none)
//                  "deepopacity"  "deepopacity" "rgbaz"
#pragma once

#include "feathers/core/version.h"

#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

enum class RendererFamily { kAny, kPRMan, k3Delight, kAqsis };

/// "any", "prman", "3delight" or "aqsis"; false for anything else.
bool parse_renderer_family(std::string_view name, RendererFamily& out);
const char* renderer_family_name(RendererFamily family);

/// The Display type to write for `driver` (a portable name above, or a
/// renderer's own name, written as given) in the family's renderers.
/// Empty, with *why saying what to do, when the family has no name for it.
std::string display_driver(const std::string& driver, RendererFamily family, std::string* why);

/// The Display type and mode of a shadow pass's map (deep: a deep shadow
/// map, else a depth map). Empty type, with *why, when the family has none.
struct ShadowDisplay {
  std::string driver, mode;
};
ShadowDisplay shadow_display(bool deep, RendererFamily family, std::string* why);

FEATHERS_NAMESPACE_END
}  // namespace feathers
