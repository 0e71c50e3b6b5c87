#include "feathers/core/shading.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace shading {

namespace {

glm::vec3 unit(glm::vec3 a) {
  const float l = glm::length(a);
  return l > 0.0f ? a / l : a;
}

float sin_between(glm::vec3 a, glm::vec3 b) {
  const float c = glm::dot(a, b);
  return std::sqrt(std::max(0.0f, 1.0f - c * c));
}

/// The bare name of a possibly declared token: "uniform float Ks" -> "Ks".
std::string_view bare(std::string_view token) {
  const std::size_t space = token.find_last_of(' ');
  return space == std::string_view::npos ? token : token.substr(space + 1);
}

}  // namespace

bool set_param(Params& p, std::string_view token, const float* x, std::size_t n) {
  const std::string_view name = bare(token);
  struct Scalar {
    const char* name;
    float Params::*field;
  };
  static const Scalar scalars[] = {
      {"Ka", &Params::Ka},
      {"Kd", &Params::Kd},
      {"Ks", &Params::Ks},
      {"roughness", &Params::roughness},
      {"fibrediffuse", &Params::fibrediffuse},
      {"tipfadestart", &Params::tipfadestart},
      {"tipfadeend", &Params::tipfadeend},
      {"specbandstart", &Params::specbandstart},
      {"specbandend", &Params::specbandend},
      {"specbandfade", &Params::specbandfade},
  };
  struct Colour {
    const char* name;
    glm::vec3 Params::*field;
  };
  static const Colour colours[] = {
      {"specularcolor", &Params::specularcolor},
      {"rootcolor", &Params::rootcolor},
      {"tipcolor", &Params::tipcolor},
  };
  for (const Scalar& s : scalars)
    if (name == s.name) {
      if (n != 1) return false;
      p.*s.field = x[0];
      return true;
    }
  for (const Colour& c : colours)
    if (name == c.name) {
      if (n != 3) return false;
      p.*c.field = glm::vec3(x[0], x[1], x[2]);
      return true;
    }
  return false;
}

float smoothstep(float e0, float e1, float x) {
  if (x < e0) return 0.0f;
  if (x >= e1) return 1.0f;
  const float u = (x - e0) / (e1 - e0);
  return u * u * (3.0f - 2.0f * u);
}

glm::vec3 shading_normal(glm::vec3 T, glm::vec3 N, glm::vec3 Nskin, glm::vec3 V) {
  glm::vec3 Nf = unit(N);
  if (glm::dot(Nf, V) < 0.0f) Nf = -Nf;  // faceforward(N, I), I = -V
  const float ls = glm::length(Nskin);
  if (!(ls > 0.0f)) return Nf;
  const glm::vec3 Ns = Nskin / ls;
  const float w = std::clamp(glm::dot(unit(T), Ns), 0.0f, 1.0f);
  const glm::vec3 b = (1.0f - w) * Nf + w * Ns;
  const float lb = glm::length(b);
  return lb > 1e-6f ? b / lb : Ns;
}

float specular_band(const Params& p, float v) {
  const float a = p.specbandstart, b = p.specbandend, f = p.specbandfade;
  return smoothstep(a, a + f, v) * (1.0f - smoothstep(b - f, b, v));
}

glm::vec3 base_color(const Params& p, glm::vec3 Cs, float v) {
  const float f = smoothstep(p.tipfadestart, p.tipfadeend, v);
  return Cs * (p.rootcolor + (p.tipcolor - p.rootcolor) * f);
}

float attenuation(glm::vec3 Nshade, glm::vec3 L) {
  return 0.5f + 0.5f * glm::dot(Nshade, L);
}

float diffuse(const Params& p, glm::vec3 T, glm::vec3 Nshade, glm::vec3 L) {
  const float lambert = std::max(0.0f, glm::dot(Nshade, L));
  const float fibre = sin_between(T, L) * attenuation(Nshade, L);
  return (1.0f - p.fibrediffuse) * lambert + p.fibrediffuse * fibre;
}

float specular(const Params& p, glm::vec3 T, glm::vec3 Nshade, glm::vec3 L, glm::vec3 V) {
  const float tl = glm::dot(T, L), tv = glm::dot(T, V);
  const float kk = std::max(0.0f, sin_between(T, L) * sin_between(T, V) - tl * tv);
  return std::pow(kk, 1.0f / p.roughness) * attenuation(Nshade, L);
}

glm::vec3 shade(const Params& p, const CurvePoint& x, const Light* lights, std::size_t nlights,
                glm::vec3 ambient) {
  const glm::vec3 T = unit(x.T);
  const glm::vec3 V = unit(x.V);
  const glm::vec3 Ns = shading_normal(T, x.N, x.Nskin, V);
  glm::vec3 diff(0.0f), spec(0.0f);
  const float band = specular_band(p, x.v);
  for (std::size_t i = 0; i < nlights; ++i) {
    const glm::vec3 L = unit(lights[i].L);
    diff += lights[i].Cl * diffuse(p, T, Ns, L);
    if (band > 0.0f && p.Ks > 0.0f) spec += lights[i].Cl * specular(p, T, Ns, L, V);
  }
  return base_color(p, x.Cs, x.v) * (p.Ka * ambient + p.Kd * diff) +
         p.specularcolor * (p.Ks * band) * spec;
}

glm::vec3 shade_skin(const SkinParams& p, glm::vec3 Cs, glm::vec3 N, glm::vec3 V,
                     const Light* lights, std::size_t nlights, glm::vec3 ambient) {
  glm::vec3 Nf = unit(N);
  if (glm::dot(Nf, V) < 0.0f) Nf = -Nf;
  glm::vec3 diff(0.0f);
  for (std::size_t i = 0; i < nlights; ++i)
    diff += lights[i].Cl * std::max(0.0f, glm::dot(Nf, unit(lights[i].L)));
  return Cs * (p.Ka * ambient + p.Kd * diff);
}

}  // namespace shading
FEATHERS_NAMESPACE_END
}  // namespace feathers
