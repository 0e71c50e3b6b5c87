#include "feathers/io/renderer_family.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

bool parse_renderer_family(std::string_view name, RendererFamily& out) {
  if (name == "any") out = RendererFamily::kAny;
  else if (name == "prman") out = RendererFamily::kPRMan;
  else if (name == "3delight") out = RendererFamily::k3Delight;
  else if (name == "aqsis") out = RendererFamily::kAqsis;
  else return false;
  return true;
}

const char* renderer_family_name(RendererFamily family) {
  switch (family) {
    case RendererFamily::kPRMan: return "prman";
    case RendererFamily::k3Delight: return "3delight";
    case RendererFamily::kAqsis: return "aqsis";
    case RendererFamily::kAny: break;
  }
  return "any";
}

std::string display_driver(const std::string& driver, RendererFamily family, std::string* why) {
  using F = RendererFamily;
  if (driver == "exr") {
    switch (family) {
      case F::kPRMan: return "openexr";
      case F::k3Delight:
      case F::kAqsis: return "exr";
      case F::kAny: break;
    }
    if (why)
      *why = "the driver \"exr\" has no name every renderer knows (\"openexr\" in prman, \"exr\" "
             "in 3delight and aqsis): name the renderer (the groom's \"renderer\", or "
             "ribgen --renderer), or use \"tiff\"";
    return {};
  }
  if (driver == "framebuffer") {
    switch (family) {
      case F::kPRMan: return "it";
      case F::k3Delight: return "idisplay";
      case F::kAqsis:
      case F::kAny: return "framebuffer";
    }
  }
  return driver;
}

ShadowDisplay shadow_display(bool deep, RendererFamily family, std::string* why) {
  using F = RendererFamily;
  if (!deep) return {family == F::k3Delight ? "shadowmap" : "shadow", "z"};
  switch (family) {
    case F::k3Delight: return {"dsm", "rgbaz"};
    case F::kAqsis:
      if (why) *why = "aqsis writes no deep shadow maps: use depth maps (shadows.deep false)";
      return {};
    case F::kAny:
    case F::kPRMan: break;
  }
  return {"deepshad", "deepopacity"};
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
