#include "published_procedural.h"

#include "feathers/core/bezier.h"
#include "feathers/ri/ri.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

namespace feathers::bench {

namespace {

constexpr int kMaxControl = 8;

struct PublishedFeather {
  float barb_root = 0, barb_tip = 0, rachis_root = 0, rachis_tip = 0;
  float color[3] = {0, 0, 0};
  int count[2] = {0, 0};           ///< control barbs per side
  float t[2][kMaxControl] = {};    ///< their rachis parameters
  int barbs[2] = {0, 0};           ///< barbs per side
  float rachis[4][3] = {};
  float control[2][kMaxControl][4][3] = {};  ///< [side][barb][cv][xyz]
};

/// A cursor over the payload: white-space separated tokens.
struct Cursor {
  const char* p;
  const char* end;

  void skip() {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) ++p;
  }
  template <class T>
  bool number(T& v) {
    skip();
    const auto r = std::from_chars(p, end, v);
    if (r.ec != std::errc()) return false;
    p = r.ptr;
    return true;
  }
  bool word() {  // a marker ("FD1", "F", "P")
    skip();
    const char* b = p;
    while (p < end && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') ++p;
    return p > b;
  }
  bool floats(float* v, int n) {
    for (int i = 0; i < n; ++i)
      if (!number(v[i])) return false;
    return true;
  }
};

/// The thread's arrays, reused from call to call.
struct Scratch {
  std::vector<RtInt> nvertices;
  std::vector<RtFloat> P, width, Cs;
};

RtToken token(const char* s) { return const_cast<RtToken>(s); }

RtBasis kBezierBasis = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};

}  // namespace

struct PublishedData {
  std::vector<PublishedFeather> feathers;
};

PublishedData* published_convert(const char* payload) {
  Cursor in{payload, payload + std::strlen(payload)};
  in.skip();
  const bool v2 = in.end - in.p >= 3 && std::memcmp(in.p, "FD2", 3) == 0;
  int feathers = 0, samples = 0, ribbons = 0;
  float time = 0, lod = 0;
  if (!in.word() || !in.number(feathers) || !in.number(samples) || feathers < 1 || samples < 1)
    return nullptr;
  for (int i = 0; i < samples; ++i)
    if (!in.number(time)) return nullptr;
  if (!in.number(ribbons) || !in.number(lod)) return nullptr;
  if (v2) {
    int patterns = 0;
    if (!in.number(patterns)) return nullptr;
    for (int i = 0; i < patterns; ++i) {
      long length = 0;
      if (!in.number(length) || length < 0 || in.end - in.p < length + 1) return nullptr;
      in.p += length + 1;
    }
  }
  auto* data = new PublishedData;
  data->feathers.resize(std::size_t(feathers));
  for (PublishedFeather& f : data->feathers) {
    unsigned long long id = 0;
    float density = 0;
    int pattern = -1;
    bool ok = in.word() && in.number(id) && in.number(density) && in.number(f.barb_root) &&
              in.number(f.barb_tip) && in.number(f.rachis_root) && in.number(f.rachis_tip) &&
              in.floats(f.color, 3) && (!v2 || in.number(pattern));
    for (int s = 0; ok && s < 2; ++s)
      ok = in.number(f.count[s]) && f.count[s] >= 2 && f.count[s] <= kMaxControl &&
           in.floats(f.t[s], f.count[s]);
    for (int sample = 0; ok && sample < samples; ++sample) {
      float normal[3];
      float rachis[12];
      ok = in.word() && in.floats(rachis, 12) && in.floats(normal, 3);
      for (int s = 0; ok && s < 2; ++s)
        for (int k = 0; ok && k < f.count[s]; ++k) {
          float cv[12];
          ok = in.floats(cv, 12);
          if (sample == 0) std::memcpy(f.control[s][k], cv, sizeof cv);
        }
      if (sample == 0) std::memcpy(f.rachis, rachis, sizeof rachis);
    }
    if (!ok) {
      delete data;
      return nullptr;
    }
    Cubic3 r;
    for (int j = 0; j < 4; ++j) r[j] = glm::vec3(f.rachis[j][0], f.rachis[j][1], f.rachis[j][2]);
    for (int s = 0; s < 2; ++s) {
      const double n = double(density) * bezier_arc_length(r, f.t[s][0], f.t[s][f.count[s] - 1]);
      f.barbs[s] = density > 0 ? std::max(2, int(std::lround(n))) : 0;
    }
  }
  return data;
}

void published_subdivide(const PublishedData* data) {
  thread_local Scratch scratch;
  Scratch& sc = scratch;
  RiAttributeBegin();
  RiBasis(kBezierBasis, 3, kBezierBasis, 3);
  for (const PublishedFeather& f : data->feathers) {
    const int curves = 1 + f.barbs[0] + f.barbs[1];
    sc.nvertices.assign(std::size_t(curves), 4);
    sc.P.resize(std::size_t(curves) * 12);
    sc.width.resize(std::size_t(curves) * 2);
    sc.Cs.resize(std::size_t(curves) * 3);
    float* P = sc.P.data();
    float* width = sc.width.data();
    float* Cs = sc.Cs.data();
    std::memcpy(P, f.rachis, sizeof f.rachis);
    P += 12;
    *width++ = f.rachis_root;
    *width++ = f.rachis_tip;
    for (int c = 0; c < 3; ++c) *Cs++ = f.color[c];
    const float(*R)[3] = f.rachis;
    for (int s = 0; s < 2; ++s) {
      const int n = f.barbs[s];
      const float* t = f.t[s];
      const float t0 = t[0], t1 = t[f.count[s] - 1];
      const float inv = n > 1 ? 1.0f / float(n - 1) : 0.0f;
      int k = 0;
      for (int i = 0; i < n; ++i) {
        const float ti = i == n - 1 ? t1 : t0 + (t1 - t0) * (float(i) * inv);
        while (k < f.count[s] - 2 && ti > t[k + 1]) ++k;
        const float u = std::min(1.0f, std::max(0.0f, (ti - t[k]) / (t[k + 1] - t[k])));
        const float w = 1.0f - u;
        // The root: the rachis at ti (Bernstein weights of De Casteljau's point).
        const float a = 1.0f - ti;
        const float b0 = a * a * a, b1 = 3.0f * a * a * ti, b2 = 3.0f * a * ti * ti,
                    b3 = ti * ti * ti;
        float root[3];
        for (int c = 0; c < 3; ++c) root[c] = b0 * R[0][c] + b1 * R[1][c] + b2 * R[2][c] + b3 * R[3][c];
        const float(*lo)[3] = f.control[s][k];
        const float(*hi)[3] = f.control[s][k + 1];
        for (int c = 0; c < 3; ++c) P[c] = root[c];
        for (int j = 1; j < 4; ++j)
          for (int c = 0; c < 3; ++c)
            P[3 * j + c] = root[c] + w * (lo[j][c] - lo[0][c]) + u * (hi[j][c] - hi[0][c]);
        P += 12;
        *width++ = f.barb_root;
        *width++ = f.barb_tip;
        for (int c = 0; c < 3; ++c) *Cs++ = f.color[c];
      }
    }
    RtToken tokens[3] = {token("P"), token("varying float width"), token("uniform color Cs")};
    RtPointer params[3] = {sc.P.data(), sc.width.data(), sc.Cs.data()};
    RiCurvesV(token("cubic"), curves, sc.nvertices.data(), token("nonperiodic"), 3, tokens, params);
  }
  RiAttributeEnd();
}

void published_free(PublishedData* data) { delete data; }

long long published_barbs(const PublishedData* data) {
  long long n = 0;
  for (const PublishedFeather& f : data->feathers) n += f.barbs[0] + f.barbs[1];
  return n;
}

}  // namespace feathers::bench
