// The feather shading model, in C++: the same model as shaders/feather.sl,
// so that the shader, the preview and the tests agree. No Ri, no I/O.
//
// After Hanson and Bruderlin's fur shader and Goldman's fake fur: a barb is
// a thin fibre along its tangent T. Its shading normal blends the skin
// normal at the feather's follicle (Nskin) with the curve's own normal (the
// ribbon's N, or the camera-facing normal), the skin normal weighing more
// the closer T is to it. Diffuse light is a blend of Lambert on that normal
// and Kajiya-Kay's fibre term; specular is Kajiya-Kay's along the fibre,
// low (Ks) and only in a band of the curve's v (for RiCurves, v runs along
// the curve from its first vertex, 0, to its last, 1; u runs across its
// width). The colour is the curve's Cs times a ramp from rootcolor at v = 0
// to tipcolor at the tip, optionally times a texture looked up at (s, t).
// docs/shading.md gives the equations and every default.
//
// All vectors are in one space (the preview uses camera space); L and V
// point away from the shaded point, toward the light and the viewer.
#pragma once

#include "feathers/core/version.h"

#include <glm/vec3.hpp>

#include <cstddef>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace shading {

/// The names that cross from ribgen and feather_detail into the shader.
/// feather_detail emits each primitive variable with the declaration below;
/// shaders/feather.sl declares a parameter of the same name and type whose
/// storage class accepts it (tests/test_shader_params.cpp checks both).
inline constexpr const char* kFeatherShader = "feather";    ///< Surface "feather"
inline constexpr const char* kSkinShader = "feather_skin";  ///< Surface "feather_skin"
/// The skin normal at the feather's follicle, one per curve.
inline constexpr const char* kSkinNormal = "Nskin";
inline constexpr const char* kSkinNormalDecl = "uniform normal Nskin";
/// Along a barb: 0 at its root, 1 at its tip; 0 on the rachis. Binds RSL's s.
inline constexpr const char* kBarbParam = "s";
inline constexpr const char* kBarbParamDecl = "varying float s";
/// The rachis parameter: along the rachis 0..1; constant along a barb (its
/// root's rachis parameter). Binds RSL's t.
inline constexpr const char* kRachisParam = "t";
inline constexpr const char* kRachisParamDecl = "varying float t";
/// Per-curve colour (or "varying color Cs" for patterns). Binds RSL's Cs.
inline constexpr const char* kColor = "Cs";
inline constexpr const char* kColorDecl = "uniform color Cs";
/// The barbs' colour when they carry a pattern: one per segment end.
inline constexpr const char* kColorVaryingDecl = "varying color Cs";
/// The ribbon normal of curves that lie flat (barbs). Binds RSL's N.
inline constexpr const char* kRibbonNormalDecl = "varying normal N";
/// Shader parameter: a texture looked up at (s, t); "" for none.
inline constexpr const char* kTextureParam = "texturename";

/// The parameters of Surface "feather", with their defaults. Names are the
/// RSL parameter names.
struct Params {
  float Ka = 1.0f;            ///< ambient weight
  float Kd = 0.8f;            ///< diffuse weight
  float Ks = 0.12f;           ///< specular weight: low, for a bird of prey
  float roughness = 0.2f;     ///< Kajiya-Kay exponent is 1 / roughness; > 0
  float fibrediffuse = 0.3f;  ///< 0: Lambert on the shading normal; 1: Kajiya-Kay fibre diffuse
  glm::vec3 specularcolor{1.0f, 1.0f, 1.0f};
  glm::vec3 rootcolor{1.0f, 1.0f, 1.0f};    ///< white: Cs dominates at the root
  glm::vec3 tipcolor{0.25f, 0.25f, 0.25f};  ///< dark grey: the colour fades out toward the tip
  float tipfadestart = 0.3f;                ///< v where the fade to tipcolor starts
  float tipfadeend = 1.0f;                  ///< v where it is complete; >= tipfadestart
  float specbandstart = 0.25f;              ///< v where the specular band starts rising
  float specbandend = 0.85f;                ///< v where it has fallen back to 0
  float specbandfade = 0.15f;               ///< width of its soft edges, >= 0
};

/// Sets the parameter named (an RSL name, optionally declared as in
/// "uniform float Ks") from n floats: 1 for a float, 3 for a colour.
/// False when the name is unknown or n does not fit; params is then unchanged.
bool set_param(Params& params, std::string_view name, const float* values, std::size_t n);

/// One non-ambient light as seen from the shaded point.
struct Light {
  glm::vec3 L{0.0f, 0.0f, 1.0f};  ///< unit vector toward the light
  glm::vec3 Cl{1.0f};             ///< light arriving (colour x intensity x falloff)
};

/// What the shader knows at a point of a curve.
struct CurvePoint {
  glm::vec3 T{1.0f, 0.0f, 0.0f};  ///< tangent along the curve (dPdv); need not be unit
  glm::vec3 N{0.0f, 0.0f, 1.0f};  ///< the curve's own normal; need not be unit nor face V
  glm::vec3 Nskin{0.0f};          ///< skin normal at the follicle; zero when absent
  glm::vec3 V{0.0f, 0.0f, 1.0f};  ///< unit vector toward the viewer (-normalize(I))
  glm::vec3 Cs{1.0f};             ///< the curve's colour
  float v = 0.0f;                 ///< curve parameter along its length, 0..1
};

/// RSL's smoothstep: 0 below e0, 1 at or above e1, 3x^2 - 2x^3 between.
float smoothstep(float e0, float e1, float x);

/// The shading normal (unit): N faced toward V (RSL faceforward), blended
/// with unit Nskin by w = clamp(dot(T, Nskin), 0, 1), T unit:
/// normalize((1 - w) Nf + w Nskin). Without Nskin (zero), Nf itself.
glm::vec3 shading_normal(glm::vec3 T, glm::vec3 N, glm::vec3 Nskin, glm::vec3 V);

/// The specular band: smoothstep(a, a+f, v) * (1 - smoothstep(b-f, b, v)),
/// with a, b, f specbandstart, specbandend, specbandfade.
float specular_band(const Params& p, float v);

/// Cs * mix(rootcolor, tipcolor, smoothstep(tipfadestart, tipfadeend, v)).
glm::vec3 base_color(const Params& p, glm::vec3 Cs, float v);

/// Goldman's directional attenuation, 0.5 + 0.5 dot(Nshade, L): 1 for light
/// on the normal's side, 0 straight behind.
float attenuation(glm::vec3 Nshade, glm::vec3 L);

/// Diffuse of one light: (1 - fibrediffuse) max(0, Nshade.L)
/// + fibrediffuse sin(T, L) attenuation. T, L unit.
float diffuse(const Params& p, glm::vec3 T, glm::vec3 Nshade, glm::vec3 L);

/// Kajiya-Kay specular of one light, T, L, V unit:
/// max(0, sin(T,L) sin(T,V) - (T.L)(T.V))^(1/roughness) * attenuation.
float specular(const Params& p, glm::vec3 T, glm::vec3 Nshade, glm::vec3 L, glm::vec3 V);

/// Ci of Surface "feather", opaque; a texture's colour multiplies x.Cs (the
/// caller looks it up):
/// base (Ka ambient + Kd sum Cl diffuse) + specularcolor Ks band(v) sum Cl specular.
glm::vec3 shade(const Params& p, const CurvePoint& x, const Light* lights, std::size_t nlights,
                glm::vec3 ambient);

/// The parameters of Surface "feather_skin" (and the preview's reading of
/// "matte"): Lambert with Cs.
struct SkinParams {
  float Ka = 1.0f;
  float Kd = 1.0f;
};

/// Cs (Ka ambient + Kd sum Cl max(0, Nf.L)), Nf = N faced toward V.
glm::vec3 shade_skin(const SkinParams& p, glm::vec3 Cs, glm::vec3 N, glm::vec3 V,
                     const Light* lights, std::size_t nlights, glm::vec3 ambient);

}  // namespace shading
FEATHERS_NAMESPACE_END
}  // namespace feathers
