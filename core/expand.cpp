#include "feathers/expand.h"

#include <algorithm>
#include <cmath>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// The control barbs of one side at one pose, in the rachis frame at their
/// own parameter: CVs 1..3 relative to CV 0, with their lengths.
struct SideSetup {
  int count = 0;
  const float* t = nullptr;
  glm::vec3 local[Limits::kMaxControlBarbs][3];
  float length[Limits::kMaxControlBarbs][3];
};

void setup_side(const Feather& f, const FeatherPose& pose, const RachisFrames& frames, int side,
                SideSetup& out) {
  const ControlParams& p = f.params[side];
  out.count = p.count;
  out.t = p.t.data();
  for (int k = 0; k < p.count; ++k) {
    const Frame fr = frames.at(p.t[k]);
    const Cubic3& cb = pose.barbs[side][k];
    for (int j = 0; j < 3; ++j) {
      out.local[k][j] = fr.to_local(cb[j + 1] - cb[0]);
      out.length[k][j] = glm::length(out.local[k][j]);
    }
  }
}

/// Unit vector perpendicular to the rachis tangent and the barb direction d,
/// on the side of up: the normal of the vane there. Falls back to up.
inline glm::vec3 vane_normal(const glm::vec3& tangent, const glm::vec3& d, const glm::vec3& up) {
  glm::vec3 n = glm::cross(d, tangent);
  const float l2 = glm::dot(n, n);
  if (!(l2 > 1e-24f)) return up;
  n *= 1.0f / std::sqrt(l2);
  return glm::dot(n, up) < 0.0f ? -n : n;
}

/// The width factor of barb i under a LOD choice.
inline float barb_fade(int i, const LodChoice& lod) {
  return (i % lod.keep_step == 0) ? 1.0f : lod.fade;
}

/// Grows barb i of `full` on one side: calls visit(cv, n_root, n_tip) for
/// each barb the LOD choice keeps, in order of index. The CVs of barb i
/// depend on i and full alone, never on which other barbs are grown.
template <class Visit>
inline void grow_side(const SideSetup& side, const Cubic3& rachis, const RachisFrames& frames,
                      int full, const LodChoice& lod, bool normals, Visit&& visit) {
  if (full <= 0) return;
  const float t0 = side.t[0];
  const float t1 = side.t[side.count - 1];
  const float inv = full > 1 ? 1.0f / float(full - 1) : 0.0f;
  int k = 0;
  for (int i = 0; i < full; i += lod.step) {
    const float t = i == full - 1 ? t1 : t0 + (t1 - t0) * (float(i) * inv);
    while (k < side.count - 2 && t > side.t[k + 1]) ++k;
    float u = (t - side.t[k]) / (side.t[k + 1] - side.t[k]);
    u = u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
    const float w = 1.0f - u;
    const glm::vec3 root = bezier_eval(rachis, t);
    const glm::vec3 tangent = bezier_unit_tangent(rachis, t);
    const Frame fr = frames.at(t, tangent);
    glm::vec3 cv[4];
    cv[0] = root;
    for (int j = 0; j < 3; ++j) {
      glm::vec3 l = w * side.local[k][j] + u * side.local[k + 1][j];
      const float want = w * side.length[k][j] + u * side.length[k + 1][j];
      const float have2 = glm::dot(l, l);
      if (have2 > 1e-30f) l *= want / std::sqrt(have2);
      cv[j + 1] = root + fr.to_world(l);
    }
    glm::vec3 n_root{0.0f}, n_tip{0.0f};
    if (normals) {
      n_root = vane_normal(tangent, cv[1] - cv[0], fr.up);
      n_tip = vane_normal(tangent, cv[3] - cv[2], fr.up);
    }
    visit(cv, n_root, n_tip);
  }
}

inline float* put3(float* p, const glm::vec3& v) {
  p[0] = v.x;
  p[1] = v.y;
  p[2] = v.z;
  return p + 3;
}

/// How many barbs a LOD choice emits on a side of `full`.
int emitted(int full, const LodChoice& lod) {
  return full <= 0 ? 0 : 1 + (full - 1) / lod.step;
}

float pixels_per_unit(const Bounds& b, float detail) {
  if (!(detail < Lod::kInfinity)) return std::numeric_limits<float>::infinity();  // also NaN
  if (!(detail > 0.0f)) return 0.0f;
  const glm::vec3 e = b.extent();
  float area = std::max({e.x * e.y, e.y * e.z, e.x * e.z});
  if (!(area > 0.0f)) {
    const float m = std::max({e.x, e.y, e.z});
    area = m * m;
  }
  if (!(area > 0.0f)) return std::numeric_limits<float>::infinity();
  return std::sqrt(detail / area);
}

float vane_length(const Feather& f, int side) {
  const ControlParams& p = f.params[side];
  return bezier_arc_length(f.poses[0].rachis, p.t[0], p.t[p.count - 1]);
}

float max_width_scale(int full) {
  if (full <= 0) return 1.0f;
  const int least = std::min(full, Lod::kMinBarbs);
  return std::min(float(full) / float(least), Lod::kMaxWidthScale);
}

}  // namespace

int full_barb_count(const Feather& f, int side) {
  if (!(f.barb_density > 0.0f) || f.poses.empty()) return 0;
  const double n = double(f.barb_density) * double(vane_length(f, side));
  if (!(n <= double(Limits::kMaxBarbsPerSide))) return -1;
  return std::max(2, int(std::lround(n)));
}

LodChoice choose_lod(int full, float wanted) {
  LodChoice c;
  c.full = full;
  if (full <= 1) return c;
  const float least = float(std::min(full, Lod::kMinBarbs));
  float n = std::isnan(wanted) ? float(full) : wanted;
  n = std::min(std::max(n, least), float(full));
  if (n >= float(full)) return c;
  // Smallest level m whose whole population fits in n.
  int m = 1;
  while (m < 30 && 1 + (full - 1) / (1 << m) > int(n)) ++m;
  const float have = float(1 + (full - 1) / (1 << m));
  const float prev = float(1 + (full - 1) / (1 << (m - 1)));
  c.keep_step = 1 << m;
  c.fade = (n - have) / (prev - have);
  c.step = c.fade > 0.0f ? 1 << (m - 1) : c.keep_step;
  if (c.step == c.keep_step) c.fade = 1.0f;
  c.width_scale = std::min(float(full) / n, Lod::kMaxWidthScale);
  return c;
}

void CurveBatch::clear(int samples, bool normals) {
  curves = 0;
  P.resize(std::size_t(samples));
  for (auto& p : P) p.clear();
  N.resize(normals ? std::size_t(samples) : 0);
  for (auto& n : N) n.clear();
  width.clear();
  Cs.clear();
}

void expand(const FeatherSet& set, const Bounds& bound, float detail, Expansion& out) {
  const int samples = set.samples();
  const bool normals = set.ribbons;
  out.rachis.clear(samples, false);
  out.barbs.clear(samples, normals);
  const float ppu = pixels_per_unit(bound, detail);

  // Plan: counts per feather and side, so that every array is sized once.
  struct Plan {
    int full[2];
    LodChoice lod[2];
  };
  std::vector<Plan> plans(set.feathers.size());
  std::size_t barbs = 0;
  for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
    const Feather& f = set.feathers[fi];
    for (int s = 0; s < 2; ++s) {
      const int full = std::max(0, full_barb_count(f, s));
      plans[fi].full[s] = full;
      const float wanted = set.lod * ppu * vane_length(f, s);
      plans[fi].lod[s] = choose_lod(full, std::isinf(ppu) ? float(full) : wanted);
      barbs += std::size_t(emitted(full, plans[fi].lod[s]));
    }
  }
  const std::size_t feathers = set.feathers.size();
  out.rachis.curves = int(feathers);
  out.barbs.curves = int(barbs);
  for (auto& p : out.rachis.P) p.resize(feathers * 12);
  for (auto& p : out.barbs.P) p.resize(barbs * 12);
  for (auto& n : out.barbs.N) n.resize(barbs * 6);
  out.rachis.width.resize(feathers * 2);
  out.rachis.Cs.resize(feathers * 3);
  out.barbs.width.resize(barbs * 2);
  out.barbs.Cs.resize(barbs * 3);

  float* rw = out.rachis.width.data();
  float* rc = out.rachis.Cs.data();
  float* bw = out.barbs.width.data();
  float* bc = out.barbs.Cs.data();
  std::size_t first = 0;  // first barb of the current feather
  SideSetup setup;
  for (std::size_t fi = 0; fi < feathers; ++fi) {
    const Feather& f = set.feathers[fi];
    const Plan& plan = plans[fi];
    *rw++ = f.rachis_width_root;
    *rw++ = f.rachis_width_tip;
    rc = put3(rc, f.color);
    std::size_t count = 0;
    for (int s = 0; s < 2; ++s) {
      const LodChoice& lod = plan.lod[s];
      const float ws = lod.width_scale;
      for (int i = 0; i < plan.full[s]; i += lod.step) {
        const float fade = barb_fade(i, lod);
        *bw++ = f.barb_width_root * ws * fade;
        *bw++ = f.barb_width_tip * ws * fade;
        bc = put3(bc, f.color);
        ++count;
      }
    }
    for (int si = 0; si < samples; ++si) {
      const FeatherPose& pose = f.poses[std::size_t(si)];
      float* rp = out.rachis.P[std::size_t(si)].data() + fi * 12;
      for (const auto& cv : pose.rachis) rp = put3(rp, cv);
      const RachisFrames frames(pose.rachis, pose.skin_normal);
      float* bp = out.barbs.P[std::size_t(si)].data() + first * 12;
      float* bn = normals ? out.barbs.N[std::size_t(si)].data() + first * 6 : nullptr;
      for (int s = 0; s < 2; ++s) {
        setup_side(f, pose, frames, s, setup);
        grow_side(setup, pose.rachis, frames, plan.full[s], plan.lod[s], normals,
                  [&](const glm::vec3* cv, const glm::vec3& n0, const glm::vec3& n1) {
                    bp = put3(put3(put3(put3(bp, cv[0]), cv[1]), cv[2]), cv[3]);
                    if (bn) bn = put3(put3(bn, n0), n1);
                  });
      }
    }
    first += count;
  }
}

Bounds feather_bound(const Feather& f) {
  Bounds box;
  int full[2];
  float half = 0.5f * std::max(f.rachis_width_root, f.rachis_width_tip);
  for (int s = 0; s < 2; ++s) {
    full[s] = std::max(0, full_barb_count(f, s));
    if (full[s] > 0)
      half = std::max(half, 0.5f * std::max(f.barb_width_root, f.barb_width_tip) *
                                max_width_scale(full[s]));
  }
  SideSetup setup;
  for (const FeatherPose& pose : f.poses) {
    for (const auto& cv : pose.rachis) box.add(cv);
    const RachisFrames frames(pose.rachis, pose.skin_normal);
    for (int s = 0; s < 2; ++s) {
      setup_side(f, pose, frames, s, setup);
      LodChoice all;
      all.full = full[s];
      grow_side(setup, pose.rachis, frames, full[s], all, false,
                [&](const glm::vec3* cv, const glm::vec3&, const glm::vec3&) {
                  for (int j = 0; j < 4; ++j) box.add(cv[j]);
                });
    }
  }
  if (box.empty()) return box;
  // Room for the widths, and for rounding in a renderer's own arithmetic.
  const glm::vec3 m = glm::max(glm::abs(box.lo), glm::abs(box.hi));
  const float scale = std::max({m.x, m.y, m.z, 1e-30f});
  box.pad(half + scale * 4e-7f);
  return box;
}

Bounds set_bound(const FeatherSet& set) {
  Bounds box;
  for (const Feather& f : set.feathers) box.add(feather_bound(f));
  return box;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
