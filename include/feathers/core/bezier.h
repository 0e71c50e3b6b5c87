// Cubic Bezier curves: evaluation, derivative, split and bounds.
//
// No Ri, no I/O. Every function is templated on the point type so that the
// same code serves scalars (float) and points (glm::vec3).
#pragma once

#include "feathers/core/version.h"

#include <glm/vec3.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Four control points of a cubic Bezier segment, P(t) = sum B_i,3(t) cv[i].
template <class T>
using Cubic = std::array<T, 4>;

using Cubic3 = Cubic<glm::vec3>;

/// The points of De Casteljau's construction at t: the three of its first
/// round of linear interpolation, the two of its second, and the point of
/// the curve.
template <class T>
struct DeCasteljau {
  T ab, bc, cd, abc, bcd, p;
};

/// De Casteljau's construction of c at t.
template <class T>
inline DeCasteljau<T> de_casteljau_steps(const Cubic<T>& c, float t) {
  const float s = 1.0f - t;
  DeCasteljau<T> d;
  d.ab = s * c[0] + t * c[1];
  d.bc = s * c[1] + t * c[2];
  d.cd = s * c[2] + t * c[3];
  d.abc = s * d.ab + t * d.bc;
  d.bcd = s * d.bc + t * d.cd;
  d.p = s * d.abc + t * d.bcd;
  return d;
}

/// Evaluate by De Casteljau's algorithm: three rounds of linear interpolation.
/// Numerically the most robust form; exact at t = 0 and t = 1.
template <class T>
inline T bezier_de_casteljau(const Cubic<T>& c, float t) {
  return de_casteljau_steps(c, t).p;
}

/// Evaluate by the Bernstein form, sum B_i,3(t) cv[i]: fewer operations than
/// De Casteljau and the form the DSO's kernel uses. Exact at t = 0 and t = 1.
template <class T>
inline T bezier_eval(const Cubic<T>& c, float t) {
  const float s = 1.0f - t;
  const float s2 = s * s, t2 = t * t;
  return (s2 * s) * c[0] + (3.0f * s2 * t) * c[1] + (3.0f * s * t2) * c[2] + (t2 * t) * c[3];
}

/// First derivative dP/dt = 3 sum B_i,2(t) (cv[i+1] - cv[i]).
template <class T>
inline T bezier_derivative(const Cubic<T>& c, float t) {
  const float s = 1.0f - t;
  const T d0 = c[1] - c[0], d1 = c[2] - c[1], d2 = c[3] - c[2];
  return (3.0f * s * s) * d0 + (6.0f * s * t) * d1 + (3.0f * t * t) * d2;
}

/// Split at t into [0,t] and [t,1]; both halves trace the original curve.
template <class T>
inline void bezier_split(const Cubic<T>& c, float t, Cubic<T>& left, Cubic<T>& right) {
  const DeCasteljau<T> d = de_casteljau_steps(c, t);
  left = {c[0], d.ab, d.abc, d.p};
  right = {d.p, d.bcd, d.cd, c[3]};
}

/// An axis-aligned box. Empty until a point is added.
struct Bounds {
  glm::vec3 lo{std::numeric_limits<float>::infinity()};
  glm::vec3 hi{-std::numeric_limits<float>::infinity()};

  bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  void add(const glm::vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void add(const Bounds& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  /// Grow by r on every side (r >= 0).
  void pad(float r) {
    lo -= glm::vec3(r);
    hi += glm::vec3(r);
  }
  bool contains(const glm::vec3& p) const {
    return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y &&
           p.z <= hi.z;
  }
  glm::vec3 extent() const { return empty() ? glm::vec3(0.0f) : hi - lo; }
};

/// Conservative bound: the box of the control points (the convex-hull
/// property guarantees the curve lies inside it).
inline Bounds bezier_bounds_hull(const Cubic3& c) {
  Bounds b;
  for (const auto& p : c) b.add(p);
  return b;
}

/// Tight bound: the box of the end points and of the interior extrema, found
/// per axis from the roots of the (quadratic) derivative.
inline Bounds bezier_bounds_tight(const Cubic3& c) {
  Bounds b;
  b.add(c[0]);
  b.add(c[3]);
  for (int axis = 0; axis < 3; ++axis) {
    // dP/dt / 3 = a t^2 + b t + k with the Bernstein coefficients below,
    // scaled to the largest of them so that the thresholds are relative and
    // the roots do not depend on the curve's size.
    float d0 = c[1][axis] - c[0][axis];
    float d1 = c[2][axis] - c[1][axis];
    float d2 = c[3][axis] - c[2][axis];
    const float m = std::max({std::fabs(d0), std::fabs(d1), std::fabs(d2)});
    if (!(m > 0.0f)) continue;
    d0 /= m;
    d1 /= m;
    d2 /= m;
    const float a = d0 - 2.0f * d1 + d2;
    const float bq = 2.0f * (d1 - d0);
    const float k = d0;
    float roots[2];
    int n = 0;
    if (std::fabs(a) < 1e-7f) {
      if (bq != 0.0f) roots[n++] = -k / bq;
    } else {
      const float disc = bq * bq - 4.0f * a * k;
      if (disc >= 0.0f) {
        const float sq = std::sqrt(disc);
        // Numerically stable quadratic roots.
        const float q = -0.5f * (bq + std::copysign(sq, bq));
        roots[n++] = q / a;
        if (q != 0.0f) roots[n++] = k / q;
      }
    }
    for (int i = 0; i < n; ++i) {
      if (roots[i] > 0.0f && roots[i] < 1.0f) {
        const float v = bezier_eval(Cubic<float>{c[0][axis], c[1][axis], c[2][axis], c[3][axis]},
                                    roots[i]);
        b.lo[axis] = std::min(b.lo[axis], v);
        b.hi[axis] = std::max(b.hi[axis], v);
      }
    }
  }
  return b;
}

/// Arc length over [t0, t1] by 8-point Gauss-Legendre quadrature: exact for
/// polynomial speed up to degree 15, and deterministic.
inline float bezier_arc_length(const Cubic3& c, float t0 = 0.0f, float t1 = 1.0f) {
  static constexpr double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                  0.9602898564975363};
  static constexpr double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                  0.1012285362903763};
  const double half = 0.5 * (double(t1) - double(t0));
  const double mid = 0.5 * (double(t1) + double(t0));
  double sum = 0.0;
  for (int i = 0; i < 4; ++i) {
    sum += w[i] * double(glm::length(bezier_derivative(c, float(mid - half * x[i]))));
    sum += w[i] * double(glm::length(bezier_derivative(c, float(mid + half * x[i]))));
  }
  return float(sum * half);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
