#include "feathers/core/expand.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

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

void setup_side(const Feather& f, const FeatherPose& pose, const Frame* at, int side,
                SideSetup& out) {
  const ControlParams& p = f.params[side];
  out.count = p.count;
  out.t = p.t.data();
  for (int k = 0; k < p.count; ++k) {
    const Cubic3& cb = pose.barbs[side][k];
    for (int j = 0; j < 3; ++j) {
      out.local[k][j] = at[k].to_local(cb[j + 1] - cb[0]);
      out.length[k][j] = glm::length(out.local[k][j]);
    }
  }
}

/// The setup of both sides of a pose; the frames at the control barbs are
/// found once when both sides have theirs at the same parameters.
void setup_sides(const Feather& f, const FeatherPose& pose, const RachisFrames& frames,
                 SideSetup out[2]) {
  const ControlParams& left = f.params[kLeft];
  const ControlParams& right = f.params[kRight];
  Frame at[2][Limits::kMaxControlBarbs];
  for (int k = 0; k < left.count; ++k) at[kLeft][k] = frames.at(left.t[k]);
  const bool same = right.count == left.count &&
                    std::equal(left.t.begin(), left.t.begin() + left.count, right.t.begin());
  if (!same)
    for (int k = 0; k < right.count; ++k) at[kRight][k] = frames.at(right.t[k]);
  setup_side(f, pose, at[kLeft], kLeft, out[kLeft]);
  setup_side(f, pose, same ? at[kLeft] : at[kRight], kRight, out[kRight]);
}

// Barbs are grown four at a time, one per lane of a float vector (GCC and
// Clang vector extensions: SSE on x86-64, NEON on AArch64, scalar code
// elsewhere). Each lane rounds exactly as the scalar operation would, and the
// lane-wise code follows bezier_eval, bezier_unit_tangent, RachisFrames::at
// and the interpolation rule operation for operation: every CV and normal is
// bit for bit what the scalar functions give for that barb alone, whichever
// lane, block or level of detail it is grown in. Lanes that need the scalar
// functions' fallbacks are handed to those functions.

/// The tests that bezier_unit_tangent and RachisFrames::at (frame.h) apply
/// before their main path; the lane-wise forms must take the same decisions.
constexpr float kMinDerivativeLength2 = 1e-20f;
constexpr float kMinUpLength2 = 1e-12f;
typedef float F4 __attribute__((vector_size(16)));
typedef std::int32_t I4 __attribute__((vector_size(16)));

inline F4 splat(float x) {
  return F4{x, x, x, x};
}
inline F4 load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store4(float* p, F4 v) {
  std::memcpy(p, &v, sizeof v);
}
inline bool any(I4 m) {
  return (m[0] | m[1] | m[2] | m[3]) != 0;
}
inline F4 sqrt4(F4 x) {
#if defined(__SSE__)
  return _mm_sqrt_ps(x);
#else
  return F4{std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3])};
#endif
}

/// A point or direction per lane.
struct V4 {
  F4 x, y, z;
};
inline V4 splat(const glm::vec3& v) {
  return {splat(v.x), splat(v.y), splat(v.z)};
}
inline V4 operator+(const V4& a, const V4& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline V4 operator-(const V4& a, const V4& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline V4 operator*(F4 s, const V4& a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline F4 dot(const V4& a, const V4& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline V4 cross(const V4& a, const V4& b) {
  return {a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y};
}
inline V4 gather(const glm::vec3* const p[4]) {
  return {F4{p[0]->x, p[1]->x, p[2]->x, p[3]->x}, F4{p[0]->y, p[1]->y, p[2]->y, p[3]->y},
          F4{p[0]->z, p[1]->z, p[2]->z, p[3]->z}};
}
inline V4 select(I4 m, const V4& a, const V4& b) {
  return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z};
}

/// Barbs are grown in blocks of at most kBlock. The arrays of a block have
/// room for one more group of lanes: a group may start at its last barb.
constexpr int kBlock = 64;
constexpr int kLanes = kBlock + 4;

/// One point per barb of a block, as a structure of arrays.
struct Column3 {
  float x[kLanes], y[kLanes], z[kLanes];

  V4 load(int a) const { return {load4(x + a), load4(y + a), load4(z + a)}; }
  void store(int a, const V4& v) {
    store4(x + a, v.x);
    store4(y + a, v.y);
    store4(z + a, v.z);
  }
  void set(int b, const glm::vec3& v) {
    x[b] = v.x;
    y[b] = v.y;
    z[b] = v.z;
  }
  glm::vec3 get(int b) const { return {x[b], y[b], z[b]}; }
};

/// The rachis at the barbs of a block: parameter, point and frame.
struct Stations {
  float t[kLanes];
  Column3 root, tangent, up, side;
};

/// The barbs of a block: CVs root first, and the vane normals at root and tip.
struct BarbBlock {
  Column3 cv[4];
  Column3 n[2];
};

/// Fills the stations of lanes [0, lanes), a multiple of 4, from their t: the
/// rachis point by the Bernstein form, the unit tangent and the frame. Lanes
/// where the derivative or the frame's up vector degenerates are redone by
/// bezier_unit_tangent and RachisFrames::at, which have the fallbacks.
void compute_stations(const RachisFrames& frames, int lanes, Stations& st) {
  constexpr int kLast = RachisFrames::kSamples - 1;
  const Cubic3& c = frames.rachis();
  const V4 c0 = splat(c[0]), c1 = splat(c[1]), c2 = splat(c[2]), c3 = splat(c[3]);
  const V4 d0 = splat(c[1] - c[0]), d1 = splat(c[2] - c[1]), d2 = splat(c[3] - c[2]);
  // Two passes, each a short chain per group of lanes, so that several groups
  // are in flight at once. First the point and the unit tangent...
  for (int a = 0; a < lanes; a += 4) {
    const F4 t = load4(st.t + a);
    const F4 s = 1.0f - t;
    const F4 s2 = s * s, t2 = t * t;
    st.root.store(a, (s2 * s) * c0 + (3.0f * s2 * t) * c1 + (3.0f * s * t2) * c2 + (t2 * t) * c3);
    const V4 d = (3.0f * s * s) * d0 + (6.0f * s * t) * d1 + (3.0f * t * t) * d2;
    const F4 len2 = dot(d, d);
    st.tangent.store(a, (1.0f / sqrt4(len2)) * d);
    const I4 fallback = ~(len2 > kMinDerivativeLength2);
    if (any(fallback))
      for (int l = 0; l < 4; ++l)
        if (fallback[l]) st.tangent.set(a + l, bezier_unit_tangent(c, t[l]));
  }
  // ... then the frame there.
  for (int a = 0; a < lanes; a += 4) {
    const F4 t = load4(st.t + a);
    const V4 tangent = st.tangent.load(a);
    const F4 x = t * float(RachisFrames::kSamples);
    I4 k = __builtin_convertvector(x, I4);
    k = k < 0 ? I4{} : (k > kLast ? I4{} + kLast : k);
    const F4 f = x - __builtin_convertvector(k, F4);
    const glm::vec3* lo[4];
    const glm::vec3* hi[4];
    for (int l = 0; l < 4; ++l) {
      lo[l] = &frames.sample_up(k[l]);
      hi[l] = &frames.sample_up(k[l] + 1);
    }
    V4 up = (1.0f - f) * gather(lo) + f * gather(hi);
    up = up - dot(up, tangent) * tangent;
    const F4 l2 = dot(up, up);
    up = (1.0f / sqrt4(l2)) * up;
    st.up.store(a, up);
    st.side.store(a, cross(up, tangent));
    const I4 fallback = ~(l2 > kMinUpLength2);
    if (any(fallback))
      for (int l = 0; l < 4; ++l)
        if (fallback[l]) {
          const Frame fr = frames.at(t[l], st.tangent.get(a + l));
          st.up.set(a + l, fr.up);
          st.side.set(a + l, fr.side);
        }
  }
}

/// Unit vector perpendicular to the rachis tangent and the barb direction d,
/// on the side of up: the normal of the vane there. Falls back to up.
inline V4 vane_normal(const V4& tangent, const V4& d, const V4& up) {
  const V4 n = cross(d, tangent);
  const F4 l2 = dot(n, n);
  V4 unit = (1.0f / sqrt4(l2)) * n;
  unit = (dot(unit, up) < 0.0f ? splat(-1.0f) : splat(1.0f)) * unit;  // x -1 negates exactly
  return select(l2 > 1e-24f, unit, up);
}

/// Grows the barbs in lanes [begin, end) of a block, in whole groups of four
/// lanes, between control barbs k and k + 1 of a side: their CVs, and their
/// normals when asked.
void grow_run(const SideSetup& side, int k, const Stations& st, int begin, int end, bool normals,
              BarbBlock& out) {
  const float tk = side.t[k], dt = side.t[k + 1] - side.t[k];
  V4 lo[3], hi[3];  // CVs 1..3 of the two control barbs, in their frames
  F4 lo_length[3], hi_length[3];
  for (int j = 0; j < 3; ++j) {
    lo[j] = splat(side.local[k][j]);
    hi[j] = splat(side.local[k + 1][j]);
    lo_length[j] = splat(side.length[k][j]);
    hi_length[j] = splat(side.length[k + 1][j]);
  }
  for (int a = begin; a < end; a += 4) {
    F4 u = (load4(st.t + a) - tk) / dt;
    u = u < 0.0f ? F4{} : (u > 1.0f ? splat(1.0f) : u);
    const F4 w = 1.0f - u;
    const V4 root = st.root.load(a);
    const V4 tangent = st.tangent.load(a);
    const V4 up = st.up.load(a);
    const V4 sd = st.side.load(a);
    out.cv[0].store(a, root);
    for (int j = 0; j < 3; ++j) {
      V4 l = w * lo[j] + u * hi[j];
      const F4 want = w * lo_length[j] + u * hi_length[j];
      const F4 have2 = dot(l, l);
      l = (have2 > 1e-30f ? want / sqrt4(have2) : splat(1.0f)) * l;  // x 1 is exact
      out.cv[j + 1].store(a, root + (l.x * sd + l.y * up + l.z * tangent));
    }
  }
  if (!normals) return;
  for (int a = begin; a < end; a += 4) {
    const V4 tangent = st.tangent.load(a);
    const V4 up = st.up.load(a);
    out.n[0].store(a, vane_normal(tangent, out.cv[1].load(a) - out.cv[0].load(a), up));
    out.n[1].store(a, vane_normal(tangent, out.cv[3].load(a) - out.cv[2].load(a), up));
  }
}

/// How many barbs a LOD step emits of `full`: the multiples of step, and the
/// tip barb full - 1 whatever the step.
inline int barbs_at_step(int full, int step) {
  return full <= 0 ? 0 : 1 + (full - 1 + step - 1) / step;
}

/// The index of the m-th barb emitted at a LOD step.
inline int barb_index(int m, int step, int full) { return std::min(m * step, full - 1); }

/// The rachis parameter of barb i of `full` on a side spanning [t0, t1]:
/// t_i of expand.h, the tip barb exactly at t1.
inline float barb_param(int i, int full, float t0, float t1, float inv) {
  return i == full - 1 ? t1 : t0 + (t1 - t0) * (float(i) * inv);
}

/// Grows the barbs that a LOD step keeps of `full` on one side, or on two
/// sides that share their first and last control-barb parameters (and so the
/// barbs' rachis parameters and frames): barb m (index i = barb_index(m)) sits at
/// t_i. Calls sink(s, m0, n, block) with the barbs m0 .. m0 + n - 1 of
/// sides[s], in order. The CVs of barb i depend on i and full alone.
template <class Sink>
void grow_sides(const RachisFrames& frames, const SideSetup* const* sides, int nsides, int full,
                int step, bool normals, Sink&& sink) {
  if (full <= 0) return;
  const float t0 = sides[0]->t[0];
  const float t1 = sides[0]->t[sides[0]->count - 1];
  const float inv = full > 1 ? 1.0f / float(full - 1) : 0.0f;
  const int emitted = barbs_at_step(full, step);
  int segment[2] = {0, 0};  // control-barb segment k of each side
  Stations st;
  BarbBlock block;
  for (int m0 = 0; m0 < emitted; m0 += kBlock) {
    const int n = std::min(kBlock, emitted - m0);
    for (int b = 0; b < n; ++b) {
      const int i = barb_index(m0 + b, step, full);
      st.t[b] = barb_param(i, full, t0, t1, inv);
    }
    // Stations for whole groups up to lane n + 2 (a group may start at the
    // last barb); lanes past the last barb repeat it.
    const int lanes = (n + 3 + 3) / 4 * 4;
    for (int b = n; b < lanes; ++b) st.t[b] = st.t[n - 1];
    compute_stations(frames, lanes, st);
    for (int s = 0; s < nsides; ++s) {
      const SideSetup& side = *sides[s];
      int& k = segment[s];
      const auto advances = [&](int b) { return k < side.count - 2 && st.t[b] > side.t[k + 1]; };
      // Runs of barbs between the same two control barbs, four lanes at a
      // time; a run's last group may spill into the next run's lanes, which
      // that run then overwrites.
      for (int b = 0; b < n;) {
        while (advances(b)) ++k;
        int end = b + 1;
        while (end < n && !advances(end)) ++end;
        grow_run(side, k, st, b, end, normals, block);
        b = end;
      }
      sink(s, m0, n, block);
    }
  }
}

/// Whether the two sides' barbs sit at the same rachis parameters.
bool same_stations(const SideSetup& a, const SideSetup& b, int full_a, int full_b, int step_a,
                   int step_b) {
  return full_a == full_b && step_a == step_b && a.t[0] == b.t[0] &&
         a.t[a.count - 1] == b.t[b.count - 1];
}

/// The width factor of barb i under a LOD choice (keep_step is a power of
/// 2): whole at the multiples of keep_step and at the tip barb.
inline float barb_fade(int i, const LodChoice& lod) {
  return (i & (lod.keep_step - 1)) == 0 || i == lod.full - 1 ? 1.0f : lod.fade;
}

inline float* put3(float* p, const glm::vec3& v) {
  p[0] = v.x;
  p[1] = v.y;
  p[2] = v.z;
  return p + 3;
}

/// How many barbs a LOD choice emits on a side of `full`.
int emitted(int full, const LodChoice& lod) { return barbs_at_step(full, lod.step); }

/// Grows both sides of a pose, the barbs that steps[s] keeps of full[s] on
/// side s, sharing the rachis stations between the sides when they have the
/// same ones (the common case). Calls sink(s, m0, n, block) as grow_sides.
template <class Sink>
void grow_pose(const Feather& f, const FeatherPose& pose, const int full[2], const int step[2],
               bool normals, Sink&& sink) {
  const RachisFrames frames(pose.rachis, pose.skin_normal);
  SideSetup setup[2];
  setup_sides(f, pose, frames, setup);
  const SideSetup* sides[2] = {&setup[kLeft], &setup[kRight]};
  if (same_stations(setup[kLeft], setup[kRight], full[kLeft], full[kRight], step[kLeft],
                    step[kRight])) {
    grow_sides(frames, sides, 2, full[kLeft], step[kLeft], normals, sink);
    return;
  }
  for (int s = 0; s < 2; ++s)
    grow_sides(frames, sides + s, 1, full[s], step[s], normals,
               [&](int, int m0, int n, const BarbBlock& block) { sink(s, m0, n, block); });
}

#if defined(__SSE__)
/// Writes rows r[0..3] transposed: the four values of lane l to out + l * stride.
inline void store_transposed(const F4* r, float* out, int stride) {
  __m128 a = r[0], b = r[1], c = r[2], d = r[3];
  _MM_TRANSPOSE4_PS(a, b, c, d);
  _mm_storeu_ps(out, a);
  _mm_storeu_ps(out + stride, b);
  _mm_storeu_ps(out + 2 * stride, c);
  _mm_storeu_ps(out + 3 * stride, d);
}
#endif

/// Writes barbs [0, n) of a block in RiCurves' layout: 12 floats of P per
/// barb, and 6 of N when N is not null.
void put_block(const BarbBlock& block, int n, float* P, float* N) {
  int b = 0;
#if defined(__SSE__)
  // Four barbs at a time: P is 3 rows of 4 floats per barb, N 1.5 rows.
  for (; b + 4 <= n; b += 4) {
    const Column3* cv = block.cv;
    const F4 p[12] = {load4(cv[0].x + b), load4(cv[0].y + b), load4(cv[0].z + b),
                      load4(cv[1].x + b), load4(cv[1].y + b), load4(cv[1].z + b),
                      load4(cv[2].x + b), load4(cv[2].y + b), load4(cv[2].z + b),
                      load4(cv[3].x + b), load4(cv[3].y + b), load4(cv[3].z + b)};
    for (int g = 0; g < 3; ++g) store_transposed(p + 4 * g, P + 12 * b + 4 * g, 12);
    if (N) {
      const Column3* nv = block.n;
      const F4 r[4] = {load4(nv[0].x + b), load4(nv[0].y + b), load4(nv[0].z + b),
                       load4(nv[1].x + b)};
      store_transposed(r, N + 6 * b, 6);
      const __m128 y = load4(nv[1].y + b), z = load4(nv[1].z + b);
      const __m128 lo = _mm_unpacklo_ps(y, z), hi = _mm_unpackhi_ps(y, z);
      _mm_storel_pi(reinterpret_cast<__m64*>(N + 6 * b + 4), lo);
      _mm_storeh_pi(reinterpret_cast<__m64*>(N + 6 * b + 10), lo);
      _mm_storel_pi(reinterpret_cast<__m64*>(N + 6 * b + 16), hi);
      _mm_storeh_pi(reinterpret_cast<__m64*>(N + 6 * b + 22), hi);
    }
  }
#endif
  for (float* p = P + 12 * b; b < n; ++b) {
    for (int j = 0; j < 4; ++j) p = put3(p, block.cv[j].get(b));
    if (N) put3(put3(N + 6 * b, block.n[0].get(b)), block.n[1].get(b));
  }
}

inline V4 mid(const V4& a, const V4& b) { return splat(0.5f) * (a + b); }

/// Writes barbs [0, n) of a block as 4-segment cubics: each barb split by De
/// Casteljau at u = 1/2 and each half again at its middle (u = 1/4, 3/4), 39
/// floats of P per barb; every CV is a chain of midpoints of the barb's CVs,
/// so it stays inside their box. N, when not null, gets 5 normals per barb,
/// the root and tip normals at the ends and their linear blend between (what
/// a renderer interpolates across the one-segment barb).
void put_block_split(const BarbBlock& block, int n, float* P, float* N) {
  for (int a = 0; a < n; a += 4) {
    V4 q[13];
    const V4 p0 = block.cv[0].load(a), p1 = block.cv[1].load(a), p2 = block.cv[2].load(a),
             p3 = block.cv[3].load(a);
    const auto split = [](const V4& c0, const V4& c1, const V4& c2, const V4& c3, V4* out) {
      const V4 m01 = mid(c0, c1), m12 = mid(c1, c2), m23 = mid(c2, c3);
      const V4 l = mid(m01, m12), r = mid(m12, m23);
      out[0] = c0;
      out[1] = m01;
      out[2] = l;
      out[3] = mid(l, r);
      out[4] = r;
      out[5] = m23;
      out[6] = c3;
    };
    V4 half[7];
    split(p0, p1, p2, p3, half);
    split(half[0], half[1], half[2], half[3], q);
    split(half[3], half[4], half[5], half[6], q + 6);
    const int lanes = std::min(4, n - a);
    float* const out = P + std::size_t(a) * 39;
#if defined(__SSE__)
    if (lanes == 4) {
      // 39 rows of 4 lanes (x, y, z of each CV in turn), written transposed
      // four rows at a time; the last three rows one float at a time.
      F4 rows[40];
      for (int j = 0; j < 13; ++j) {
        rows[3 * j] = q[j].x;
        rows[3 * j + 1] = q[j].y;
        rows[3 * j + 2] = q[j].z;
      }
      for (int g = 0; g < 9; ++g) store_transposed(rows + 4 * g, out + 4 * g, 39);
      for (int l = 0; l < 4; ++l)
        for (int r = 36; r < 39; ++r) out[l * 39 + r] = rows[r][l];
      continue;
    }
#endif
    for (int l = 0; l < lanes; ++l) {
      float* p = out + std::size_t(l) * 39;
      for (int j = 0; j < 13; ++j) {
        p[3 * j] = q[j].x[l];
        p[3 * j + 1] = q[j].y[l];
        p[3 * j + 2] = q[j].z[l];
      }
    }
  }
  if (!N) return;
  for (int b = 0; b < n; ++b) {
    const glm::vec3 n0 = block.n[0].get(b), n1 = block.n[1].get(b);
    float* o = N + std::size_t(b) * 15;
    o = put3(o, n0);
    for (int k = 1; k < 4; ++k) o = put3(o, n0 + (n1 - n0) * (float(k) * 0.25f));
    put3(o, n1);
  }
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

/// full_barb_count of a side whose vane is `length` long.
int full_count(float density, float length) {
  if (!(density > 0.0f)) return 0;
  const double n = double(density) * double(length);
  if (!(n <= double(Limits::kMaxBarbsPerSide))) return -1;
  return std::max(2, int(std::lround(n)));
}

float max_width_scale(int full) {
  if (full <= 0) return 1.0f;
  const int least = std::min(full, Lod::kMinBarbs);
  return std::min(float(full) / float(least), Lod::kMaxWidthScale);
}

}  // namespace

int full_barb_count(const Feather& f, int side) {
  if (!(f.barb_density > 0.0f) || f.poses.empty()) return 0;
  return full_count(f.barb_density, vane_length(f, side));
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
  while (m < 30 && barbs_at_step(full, 1 << m) > int(n)) ++m;
  const float have = float(barbs_at_step(full, 1 << m));
  const float prev = float(barbs_at_step(full, 1 << (m - 1)));
  c.keep_step = 1 << m;
  c.fade = (n - have) / (prev - have);
  c.step = c.fade > 0.0f ? 1 << (m - 1) : c.keep_step;
  if (c.step == c.keep_step) c.fade = 1.0f;
  c.width_scale = std::min(float(full) / n, Lod::kMaxWidthScale);
  return c;
}

void CurveBatch::clear(int samples, bool normals) {
  curves = 0;
  segments = 1;
  varying_color = false;
  P.resize(std::size_t(samples));
  for (auto& p : P) p.clear();
  N.resize(normals ? std::size_t(samples) : 0);
  for (auto& n : N) n.clear();
  Nskin.resize(std::size_t(samples));
  for (auto& n : Nskin) n.clear();
  width.clear();
  s.clear();
  t.clear();
  Cs.clear();
}

namespace {

/// Counts per feather and side, so that every array is sized once: the
/// full barb count and the level of detail chosen.
struct Plan {
  int full[2];
  LodChoice lod[2];
};

/// Each feather's plan at ppu pixels per unit; the barbs emitted in all.
std::size_t plan_set(const FeatherSet& set, float ppu, Plan* plans) {
  std::size_t barbs = 0;
  for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
    const Feather& f = set.feathers[fi];
    const ControlParams& left = f.params[kLeft];
    const ControlParams& right = f.params[kRight];
    float length[2];
    length[kLeft] = vane_length(f, kLeft);
    length[kRight] = left.t[0] == right.t[0] && left.t[left.count - 1] == right.t[right.count - 1]
                         ? length[kLeft]
                         : vane_length(f, kRight);
    for (int s = 0; s < 2; ++s) {
      const int full = std::max(0, full_count(f.barb_density, length[s]));
      plans[fi].full[s] = full;
      const float wanted = set.lod * ppu * length[s];
      plans[fi].lod[s] = choose_lod(full, std::isinf(ppu) ? float(full) : wanted);
      barbs += std::size_t(emitted(full, plans[fi].lod[s]));
    }
  }
  return barbs;
}

/// Every array of the expansion sized for the feathers and barbs, once.
void size_arrays(Expansion& out, std::size_t feathers, std::size_t barbs, std::size_t nv,
                 std::size_t nvar, std::size_t ncs) {
  out.rachis.curves = int(feathers);
  out.barbs.curves = int(barbs);
  out.ranges.resize(feathers);
  for (auto& p : out.rachis.P) p.resize(feathers * 12);
  for (auto& n : out.rachis.Nskin) n.resize(feathers * 3);
  for (auto& p : out.barbs.P) p.resize(barbs * nv * 3);
  for (auto& n : out.barbs.N) n.resize(barbs * nvar * 3);
  for (auto& n : out.barbs.Nskin) n.resize(barbs * 3);
  out.rachis.width.resize(feathers * 2);
  out.rachis.s.resize(feathers * 2);
  out.rachis.t.resize(feathers * 2);
  out.rachis.Cs.resize(feathers * 3);
  out.barbs.width.resize(barbs * nvar);
  out.barbs.s.resize(barbs * nvar);
  out.barbs.t.resize(barbs * nvar);
  out.barbs.Cs.resize(barbs * ncs * 3);
}

/// Where the next feather's varying values go: the rachis's and the
/// barbs' width, s, t and Cs.
struct VaryingCursor {
  float *rw, *rs, *rt, *rc, *bw, *bs, *bt, *bc;
};

/// One feather's varying values (the same at every motion sample): its
/// rachis's, then each emitted barb's on each side.
void put_varying(const Feather& f, const Plan& plan, int segments, std::size_t nvar,
                 std::size_t ncs, VaryingCursor& v) {
  float *rw = v.rw, *rs = v.rs, *rt = v.rt, *rc = v.rc;
  float *bw = v.bw, *bs = v.bs, *bt = v.bt, *bc = v.bc;
  const float inv_segments = 1.0f / float(segments);
  *rw++ = f.rachis_width_root;
  *rw++ = f.rachis_width_tip;
  *rs++ = 0.0f;
  *rs++ = 0.0f;
  *rt++ = 0.0f;
  *rt++ = 1.0f;
  rc = put3(rc, f.color);
  const glm::vec3 color = f.color;
  for (int s = 0; s < 2; ++s) {
    const LodChoice& lod = plan.lod[s];
    const float root = f.barb_width_root * lod.width_scale;
    const float tip = f.barb_width_tip * lod.width_scale;
    const int count = emitted(plan.full[s], lod);
    const ControlParams& p = f.params[s];
    const float t0 = p.t[0], t1 = p.t[p.count - 1];
    const float inv = plan.full[s] > 1 ? 1.0f / float(plan.full[s] - 1) : 0.0f;
    for (int m = 0; m < count; ++m) {
      const int i = barb_index(m, lod.step, plan.full[s]);
      const float fade = barb_fade(i, lod);
      const float ti = barb_param(i, plan.full[s], t0, t1, inv);
      const float wr = root * fade, wt = tip * fade;
      if (segments == 1) {
        bw[0] = wr;
        bw[1] = wt;
        bs[0] = 0.0f;
        bs[1] = 1.0f;
        bt[0] = ti;
        bt[1] = ti;
        bw += 2;
        bs += 2;
        bt += 2;
      } else {
        *bw++ = wr;
        *bs++ = 0.0f;
        for (int k = 1; k < segments; ++k) {
          const float u = float(k) * inv_segments;
          *bw++ = wr + (wt - wr) * u;
          *bs++ = u;
        }
        *bw++ = wt;
        *bs++ = 1.0f;
        for (std::size_t k = 0; k < nvar; ++k) *bt++ = ti;
      }
      for (std::size_t k = 0; k < ncs; ++k) bc = put3(bc, color);
    }
  }
  v = VaryingCursor{rw, rs, rt, rc, bw, bs, bt, bc};
}

}  // namespace

void expand(const FeatherSet& set, const Bounds& bound, float detail, Expansion& out,
            const ExpandOptions& options) {
  const int samples = set.samples();
  const bool normals = set.ribbons;
  out.rachis.clear(samples, false);
  out.barbs.clear(samples, normals);
  const int segments = options.barb_segments == 4 ? 4 : 1;
  const std::size_t nv = std::size_t(3 * segments + 1);  // vertices per barb
  const std::size_t nvar = std::size_t(segments + 1);    // varying values per barb
  out.barbs.segments = segments;
  out.barbs.varying_color = options.varying_color;
  const std::size_t ncs = options.varying_color ? nvar : 1;  // colours per barb
  const float ppu = pixels_per_unit(bound, detail);

  // Most payloads hold a feather or a few: their plans stay on the stack.
  constexpr std::size_t kStackPlans = 16;
  Plan stack_plans[kStackPlans];
  std::vector<Plan> heap_plans(set.feathers.size() > kStackPlans ? set.feathers.size() : 0);
  Plan* const plans = heap_plans.empty() ? stack_plans : heap_plans.data();
  const std::size_t barbs = plan_set(set, ppu, plans);
  const std::size_t feathers = set.feathers.size();
  size_arrays(out, feathers, barbs, nv, nvar, ncs);

  VaryingCursor cursor{out.rachis.width.data(), out.rachis.s.data(), out.rachis.t.data(),
                       out.rachis.Cs.data(),    out.barbs.width.data(), out.barbs.s.data(),
                       out.barbs.t.data(),      out.barbs.Cs.data()};
  std::size_t first = 0;  // first barb of the current feather
  for (std::size_t fi = 0; fi < feathers; ++fi) {
    const Feather& f = set.feathers[fi];
    const Plan& plan = plans[fi];
    put_varying(f, plan, segments, nvar, ncs, cursor);
    const int step[2] = {plan.lod[kLeft].step, plan.lod[kRight].step};
    const std::size_t count[2] = {std::size_t(emitted(plan.full[kLeft], plan.lod[kLeft])),
                                  std::size_t(emitted(plan.full[kRight], plan.lod[kRight]))};
    const std::size_t start[2] = {first, first + count[kLeft]};
    out.ranges[fi] = BarbRange{first, int(count[kLeft]), int(count[kRight])};
    for (int si = 0; si < samples; ++si) {
      const FeatherPose& pose = f.poses[std::size_t(si)];
      float* rp = out.rachis.P[std::size_t(si)].data() + fi * 12;
      for (const auto& cv : pose.rachis) rp = put3(rp, cv);
      put3(out.rachis.Nskin[std::size_t(si)].data() + fi * 3, pose.skin_normal);
      float* bk = out.barbs.Nskin[std::size_t(si)].data() + first * 3;
      for (std::size_t b = 0; b < count[kLeft] + count[kRight]; ++b) bk = put3(bk, pose.skin_normal);
      float* bp = out.barbs.P[std::size_t(si)].data();
      float* bn = normals ? out.barbs.N[std::size_t(si)].data() : nullptr;
      if (segments == 1)
        grow_pose(f, pose, plan.full, step, normals,
                  [&](int s, int m0, int n, const BarbBlock& block) {
                    const std::size_t b = start[s] + std::size_t(m0);
                    put_block(block, n, bp + b * 12, bn ? bn + b * 6 : nullptr);
                  });
      else
        grow_pose(f, pose, plan.full, step, normals,
                  [&](int s, int m0, int n, const BarbBlock& block) {
                    const std::size_t b = start[s] + std::size_t(m0);
                    put_block_split(block, n, bp + b * 39, bn ? bn + b * 15 : nullptr);
                  });
    }
    first += count[kLeft] + count[kRight];
  }
}

Bounds control_bound(const FeatherSet& set) {
  Bounds box;
  for (const Feather& f : set.feathers)
    for (const FeatherPose& pose : f.poses) {
      for (const auto& cv : pose.rachis) box.add(cv);
      for (int s = 0; s < 2; ++s)
        for (int k = 0; k < f.params[s].count; ++k)
          for (const auto& cv : pose.barbs[s][k]) box.add(cv);
    }
  return box;
}

Bounds feather_bound(const Feather& f) {
  Bounds box;
  int full[2];
  float half = 0.5f * std::max(f.rachis_width_root, f.rachis_width_tip);
  for (int s = 0; s < 2; ++s) {
    full[s] = std::max(0, full_barb_count(f, s));
    if (full[s] > 0)
      half = std::max(
          half, 0.5f * std::max(f.barb_width_root, f.barb_width_tip) * max_width_scale(full[s]));
  }
  const int step[2] = {1, 1};
  for (const FeatherPose& pose : f.poses) {
    for (const auto& cv : pose.rachis) box.add(cv);
    grow_pose(f, pose, full, step, false, [&](int, int, int n, const BarbBlock& block) {
      for (int b = 0; b < n; ++b)
        for (int j = 0; j < 4; ++j) box.add(block.cv[j].get(b));
    });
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
