#include "feathers/pattern/mclone.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <thread>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

double PatternRandom::normal() {
  // Irwin-Hall: the sum of twelve uniforms less six has mean 0 and variance
  // 1; no transcendental function, so every platform draws the same.
  double sum = 0.0;
  for (int i = 0; i < 12; ++i) sum += uniform();
  return sum - 6.0;
}

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::string field(int segment, int stage, const char* name) {
  return "segments[" + std::to_string(segment) + "].stages[" + std::to_string(stage) + "]." + name;
}

bool bad(float v) { return !std::isfinite(v); }

/// The closest point of triangle abc to p (Ericson, Real-Time Collision
/// Detection, 5.1.5).
glm::vec3 closest_on_triangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                              const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) {
    const float v = d1 / (d1 - d3);
    return a + v * ab;
  }
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) {
    const float w = d2 / (d2 - d6);
    return a + w * ac;
  }
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f) {
    const float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return b + w * (c - b);
  }
  const float denom = 1.0f / (va + vb + vc);
  const float v = vb * denom, w = vc * denom;
  return a + ab * v + ac * w;
}

/// Moving points over a closed mesh, and closest points on it.
class Surface {
 public:
  explicit Surface(const PatternMesh& mesh) : mesh_(mesh) {
    normals_.resize(mesh.triangles.size());
    for (std::size_t i = 0; i < normals_.size(); ++i) normals_[i] = mesh.normal(i);
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> edge;
    for (std::uint32_t i = 0; i < mesh.triangles.size(); ++i)
      for (int e = 0; e < 3; ++e)
        edge[{mesh.triangles[i][std::size_t(e)], mesh.triangles[i][std::size_t((e + 1) % 3)]}] = i;
    adjacent_.assign(mesh.triangles.size(), {kNone, kNone, kNone});
    for (std::uint32_t i = 0; i < mesh.triangles.size(); ++i)
      for (int e = 0; e < 3; ++e) {
        const auto it = edge.find(
            {mesh.triangles[i][std::size_t((e + 1) % 3)], mesh.triangles[i][std::size_t(e)]});
        if (it != edge.end()) adjacent_[i][std::size_t(e)] = it->second;
      }
  }

  const glm::vec3& normal(std::uint32_t tri) const { return normals_[tri]; }

  /// The closest point by scanning every triangle.
  glm::vec3 closest_any(const glm::vec3& q, std::uint32_t& tri) const {
    float best = kInf;
    glm::vec3 best_p = q;
    for (std::uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
      const auto& v = mesh_.triangles[t];
      const glm::vec3 p = closest_on_triangle(q, mesh_.vertices[v[0]], mesh_.vertices[v[1]],
                                              mesh_.vertices[v[2]]);
      const float d2 = glm::dot(p - q, p - q);
      if (d2 < best) {
        best = d2;
        best_p = p;
        tri = t;
      }
    }
    return best_p;
  }

  /// Moves p (on tri) by d along the surface: straight across tri, and
  /// across each edge it reaches into the neighbouring triangle with the
  /// rest of d turned into that triangle's plane (its component along the
  /// edge kept, the rest pointing away from the edge), so cells flow over
  /// the feather's borders instead of piling up on its edges. tri is updated.
  glm::vec3 walk(glm::vec3 p, glm::vec3 d, std::uint32_t& tri) const {
    int entered = -1;
    for (int hop = 0; hop < 32; ++hop) {
      const auto& v = mesh_.triangles[tri];
      const glm::vec3& n = normals_[tri];
      d -= glm::dot(d, n) * n;
      float exit = 1.0f;
      int edge = -1;
      glm::vec3 inward[3];
      for (int e = 0; e < 3; ++e) {
        const glm::vec3 a = mesh_.vertices[v[std::size_t(e)]];
        const glm::vec3 b = mesh_.vertices[v[std::size_t((e + 1) % 3)]];
        glm::vec3 m = glm::cross(n, b - a);
        const float ml = glm::length(m);
        inward[e] = ml > 0.0f ? m / ml : glm::vec3(0.0f);
        if (e == entered) continue;
        const float rate = glm::dot(d, inward[e]);
        if (!(rate < 0.0f)) continue;
        const float dist = std::max(0.0f, glm::dot(p - a, inward[e]));
        const float lambda = dist / -rate;
        if (lambda < exit) {
          exit = lambda;
          edge = e;
        }
      }
      if (edge < 0) return clamp_to(p + d, tri);
      p += exit * d;
      d *= 1.0f - exit;
      const std::uint32_t next = adjacent_[tri][std::size_t(edge)];
      if (next == kNone) return clamp_to(p, tri);
      // The shared edge a -> b of tri is b -> a in next.
      const std::uint32_t a = v[std::size_t(edge)], b = v[std::size_t((edge + 1) % 3)];
      const auto& w = mesh_.triangles[next];
      int back = 0;
      for (int e = 0; e < 3; ++e)
        if (w[std::size_t(e)] == b && w[std::size_t((e + 1) % 3)] == a) back = e;
      glm::vec3 along = mesh_.vertices[b] - mesh_.vertices[a];
      const float al = glm::length(along);
      along = al > 0.0f ? along / al : glm::vec3(0.0f);
      glm::vec3 into = glm::cross(normals_[next], mesh_.vertices[a] - mesh_.vertices[b]);
      const float il = glm::length(into);
      into = il > 0.0f ? into / il : glm::vec3(0.0f);
      d = glm::dot(d, along) * along + glm::dot(d, -inward[edge]) * into;
      tri = next;
      entered = back;
    }
    return clamp_to(p, tri);
  }

  /// The closest point of triangle tri to p.
  glm::vec3 clamp_to(const glm::vec3& p, std::uint32_t tri) const {
    const auto& v = mesh_.triangles[tri];
    return closest_on_triangle(p, mesh_.vertices[v[0]], mesh_.vertices[v[1]], mesh_.vertices[v[2]]);
  }

 private:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  const PatternMesh& mesh_;
  std::vector<glm::vec3> normals_;
  std::vector<std::array<std::uint32_t, 3>> adjacent_;
};

/// The cells of one segment during its simulation.
struct Cells {
  std::vector<glm::vec3> pos;
  std::vector<std::uint32_t> tri;
  std::vector<std::uint8_t> type;
  std::vector<double> next;  ///< time of the next division
  std::size_t size() const { return pos.size(); }
  void add(const glm::vec3& p, std::uint32_t t, int k, double when) {
    pos.push_back(p);
    tri.push_back(t);
    type.push_back(std::uint8_t(k));
    next.push_back(when);
  }
};

/// Face class of a triangle normal: 0 upper, 1 lower, 2 border.
int face_class(const glm::vec3& n) {
  const float up = n.z * kPatternUpZ;
  return up > 0.5f ? 0 : (up < -0.5f ? 1 : 2);
}

glm::vec3 tangent_of(const glm::vec3& n) {
  const glm::vec3 a = std::fabs(n.x) < 0.6f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(a - glm::dot(a, n) * n);
}

class Simulation {
 public:
  Simulation(const PatternMesh& mesh, const PatternShape& shape, const PatternParams& params,
             std::uint64_t seed, int threads)
      : shape_(shape), mesh_(mesh), surface_(mesh), params_(params), rng_(seed),
        threads_(std::max(1, threads)) {
    area_ = double(mesh.area());
    cumulative_.reserve(mesh.triangles.size());
    double a = 0.0;
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      const auto& t = mesh.triangles[i];
      a += 0.5 * double(glm::length(glm::cross(mesh.vertices[t[1]] - mesh.vertices[t[0]],
                                               mesh.vertices[t[2]] - mesh.vertices[t[0]])));
      cumulative_.push_back(a);
    }
  }

  void run(const PatternSegment& segment, float t_begin, float t_end) {
    for (std::size_t s = 0; s < segment.stages.size(); ++s) {
      const PatternStage& st = segment.stages[s];
      if (s == 0) {
        place_initial(st, t_begin, t_end);
        if (cells_.size() == 0) return;
        PatternStage plain = st;
        for (auto& row : plain.adhesion) row.fill(0.0f);
        plain.w_a = 0.0f;
        for (int k = 0; k < params_.relax_steps; ++k) relax(plain, glm::vec2(1.0f));
      } else {
        convert_seeds(st, t_begin, t_end);
      }
      run_stage(st);
    }
  }

  const Cells& cells() const { return cells_; }

 private:
  double draw(const PatternStage& st, int type) {
    const float mean = st.mitosis_time[std::size_t(type)];
    if (!(mean > 0.0f)) return double(kInf);
    if (st.law == DivisionLaw::kExponential) return -double(mean) * std::log(1.0 - rng_.uniform());
    const double d = double(mean) * (1.0 + double(st.spread) * rng_.normal());
    return std::max(d, 0.05 * double(mean));
  }

  void place_initial(const PatternStage& st, float t_begin, float t_end) {
    for (int k = 0; k < kMaxPatternTypes; ++k) {
      for (int i = 0; i < st.initial[std::size_t(k)]; ++i) {
        const double x = rng_.uniform() * cumulative_.back();
        const std::uint32_t t = std::uint32_t(
            std::min<std::size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(), x) -
                                      cumulative_.begin(),
                                  cumulative_.size() - 1));
        double u = rng_.uniform(), v = rng_.uniform();
        if (u + v > 1.0) {
          u = 1.0 - u;
          v = 1.0 - v;
        }
        const auto& tv = mesh_.triangles[t];
        const glm::vec3 a = mesh_.vertices[tv[0]];
        const glm::vec3 p = a + float(u) * (mesh_.vertices[tv[1]] - a) +
                            float(v) * (mesh_.vertices[tv[2]] - a);
        cells_.add(p, t, k, 0.0);
      }
    }
    for (const PatternSeed& seed : st.seeds) {
      if (!in_segment(seed.t, t_begin, t_end)) continue;
      std::uint32_t t = 0;
      const glm::vec3 p = surface_.closest_any(rest_point_of(seed), t);
      cells_.add(p, t, seed.type, 0.0);
    }
  }

  /// Segments are [begin, end), the last one [begin, 1].
  static bool in_segment(float t, float t_begin, float t_end) {
    return t >= t_begin && (t < t_end || t_end >= 1.0f);
  }

  glm::vec3 rest_point_of(const PatternSeed& seed) const {
    return rest_point(shape_, seed.side, seed.t, seed.s);
  }

  void convert_seeds(const PatternStage& st, float t_begin, float t_end) {
    for (const PatternSeed& seed : st.seeds) {
      if (!in_segment(seed.t, t_begin, t_end) || cells_.size() == 0) continue;
      const glm::vec3 q = rest_point_of(seed);
      std::size_t best = 0;
      float best_d = kInf;
      for (std::size_t i = 0; i < cells_.size(); ++i) {
        const float d = glm::dot(cells_.pos[i] - q, cells_.pos[i] - q);
        if (d < best_d) {
          best_d = d;
          best = i;
        }
      }
      cells_.type[best] = std::uint8_t(seed.type);
    }
  }

  void run_stage(const PatternStage& st) {
    for (std::size_t i = 0; i < cells_.size(); ++i) cells_.next[i] = draw(st, cells_.type[i]);
    const int steps = int(std::lround(double(st.time) * double(st.rho)));
    const double dt = steps > 0 ? double(st.time) / steps : 0.0;
    for (int k = 1; k <= steps; ++k) {
      const double now = k * dt;
      const float f = float(now / double(st.time));
      const glm::vec2 g = glm::vec2(1.0f) + f * (st.growth - glm::vec2(1.0f));
      divide(st, now, g);
      relax(st, g);
    }
  }

  float radius(const PatternStage& st, const glm::vec2& g) const {
    return st.w_r * float(std::sqrt(area_ * double(g.x) * double(g.y) /
                                    (double(1.0f + st.w_a) * double(cells_.size()))));
  }

  /// Anisotropy as a metric: lengths along the unit direction count
  /// 1 / (1 + w_a), so the cells settle (1 + w_a) times farther apart along it.
  static glm::vec3 unit_dir(const PatternStage& st) {
    const float l = glm::length(st.anisotropy_dir);
    return l > 0.0f ? st.anisotropy_dir / l : glm::vec3(0.0f);
  }
  static glm::vec3 warp(const PatternStage& st, const glm::vec3& w) {
    if (st.w_a == 0.0f) return w;
    const glm::vec3 a = unit_dir(st);
    return w - (1.0f - 1.0f / (1.0f + st.w_a)) * glm::dot(w, a) * a;
  }
  static glm::vec3 unwarp(const PatternStage& st, const glm::vec3& d) {
    if (st.w_a == 0.0f) return d;
    const glm::vec3 a = unit_dir(st);
    return d + st.w_a * glm::dot(d, a) * a;
  }

  void divide(const PatternStage& st, double now, const glm::vec2& g) {
    const std::size_t n = cells_.size();
    if (n >= kMaxPatternCells) return;
    const float r = radius(st, g);
    for (std::size_t i = 0; i < n && cells_.size() < kMaxPatternCells; ++i) {
      if (cells_.next[i] > now) continue;
      const double when = cells_.next[i];
      const int mother = cells_.type[i];
      int daughter = mother;
      double u = rng_.uniform();
      for (int j = 0; j < kMaxPatternTypes; ++j) {
        if (j == mother) continue;
        const double p = double(st.switching[std::size_t(mother)][std::size_t(j)]);
        if (u < p) {
          daughter = j;
          break;
        }
        u -= p;
      }
      const glm::vec3 nrm = surface_.normal(cells_.tri[i]);
      const glm::vec3 t1 = tangent_of(nrm), t2 = glm::cross(nrm, t1);
      const float angle = float(rng_.uniform() * 6.283185307179586);
      const glm::vec3 d = 0.1f * r * (std::cos(angle) * t1 / g.x + std::sin(angle) * t2 / g.y);
      std::uint32_t tri = cells_.tri[i];
      const glm::vec3 p = surface_.walk(cells_.pos[i], d, tri);
      cells_.next[i] = when + draw(st, mother);
      const double next = when + draw(st, daughter);
      cells_.add(p, tri, daughter, next);
    }
  }

  void relax(const PatternStage& st, const glm::vec2& g) {
    const std::size_t n = cells_.size();
    if (n < 2) return;
    const float r = radius(st, g);
    const float h = 0.5f * r;
    // World positions (grown), and the grid of their xy by face class.
    world_.resize(n);
    cls_.resize(n);
    Bounds box;
    for (std::size_t i = 0; i < n; ++i) {
      world_[i] = warp(st, glm::vec3(cells_.pos[i].x * g.x, cells_.pos[i].y * g.y, cells_.pos[i].z));
      cls_[i] = std::uint8_t(face_class(surface_.normal(cells_.tri[i])));
      box.add(world_[i]);
    }
    lo_ = box.lo;
    h_ = h;
    const glm::vec3 ext = box.extent();
    nx_ = std::max(1, std::min(4096, int(ext.x / h) + 1));
    ny_ = std::max(1, std::min(4096, int(ext.y / h) + 1));
    const std::size_t buckets = std::size_t(3) * nx_ * ny_;
    start_.assign(buckets + 1, 0);
    key_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      key_[i] = bucket(cls_[i], world_[i]);
      ++start_[key_[i] + 1];
    }
    for (std::size_t b = 0; b < buckets; ++b) start_[b + 1] += start_[b];
    order_.resize(n);
    {
      std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
      for (std::size_t i = 0; i < n; ++i) order_[fill[key_[i]]++] = std::uint32_t(i);
    }
    // The cells in bucket order, so that the neighbour loop reads memory in sequence.
    sorted_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t j = order_[k];
      sorted_[k] = Neighbour{world_[j], surface_.normal(cells_.tri[j]), j, cells_.type[j]};
    }
    new_pos_.resize(n);
    new_tri_.resize(n);
    const int workers = int(std::min<std::size_t>(std::size_t(threads_), n / 256 + 1));
    if (workers <= 1) {
      relax_range(st, g, r, 0, n);
    } else {
      std::vector<std::thread> pool;
      for (int w = 0; w < workers; ++w) {
        const std::size_t b = n * std::size_t(w) / std::size_t(workers);
        const std::size_t e = n * std::size_t(w + 1) / std::size_t(workers);
        pool.emplace_back([this, &st, g, r, b, e] { relax_range(st, g, r, b, e); });
      }
      for (auto& t : pool) t.join();
    }
    cells_.pos.swap(new_pos_);
    cells_.tri.swap(new_tri_);
  }

  std::size_t bucket(int cls, const glm::vec3& w) const {
    int x = int((w.x - lo_.x) / h_), y = int((w.y - lo_.y) / h_);
    x = std::clamp(x, 0, nx_ - 1);
    y = std::clamp(y, 0, ny_ - 1);
    return (std::size_t(cls) * ny_ + std::size_t(y)) * nx_ + std::size_t(x);
  }

  void relax_range(const PatternStage& st, const glm::vec2& g, float r, std::size_t b,
                   std::size_t e) {
    const float r2 = r * r;
    for (std::size_t i = b; i < e; ++i) {
      const glm::vec3 wi = world_[i];
      const glm::vec3 ni = surface_.normal(cells_.tri[i]);
      const int ci = cls_[i];
      const int cx = std::clamp(int((wi.x - lo_.x) / h_), 0, nx_ - 1);
      const int cy = std::clamp(int((wi.y - lo_.y) / h_), 0, ny_ - 1);
      glm::vec3 push(0.0f);
      const auto& adh = st.adhesion[cells_.type[i]];
      for (int c = 0; c < 3; ++c) {
        if ((ci == 0 && c == 1) || (ci == 1 && c == 0)) continue;
        for (int y = std::max(0, cy - 2); y <= std::min(ny_ - 1, cy + 2); ++y) {
          const std::size_t row = (std::size_t(c) * ny_ + std::size_t(y)) * nx_;
          const std::size_t k0 = start_[row + std::size_t(std::max(0, cx - 2))];
          const std::size_t k1 = start_[row + std::size_t(std::min(nx_ - 1, cx + 2)) + 1];
          for (std::size_t k = k0; k < k1; ++k) {
            const Neighbour& nb = sorted_[k];
            const std::uint32_t j = nb.index;
            if (j == i) continue;
            const glm::vec3 v = wi - nb.world;
            const float d2 = glm::dot(v, v);
            if (d2 >= r2) continue;
            if ((ci == 2 || c == 2) && glm::dot(ni, nb.normal) < -0.5f) continue;
            // |1 - d/r| r (1 - adhesion) along the unit v / d.
            glm::vec3 fv;
            if (d2 > 1e-24f) {
              fv = ((r / std::sqrt(d2)) - 1.0f) * (1.0f - adh[nb.type]) * v;
            } else {
              // Coincident cells: a direction from their indices.
              const glm::vec3 t1 = tangent_of(ni);
              const float ang = float((i * 2654435761u + j * 40503u) % 6283u) * 1e-3f;
              fv = (std::cos(ang) * t1 + std::sin(ang) * glm::cross(ni, t1)) *
                   ((i < j ? -r : r) * (1.0f - adh[nb.type]));
            }
            push += fv;
          }
        }
      }
      push *= st.w_d;
      const float pl = glm::length(push);
      if (pl > r) push *= r / pl;
      // Back to rest space, into the plane of the cell's triangle.
      push = unwarp(st, push);
      glm::vec3 d(push.x / g.x, push.y / g.y, push.z);
      d -= glm::dot(d, ni) * ni;
      std::uint32_t tri = cells_.tri[i];
      new_pos_[i] = surface_.walk(cells_.pos[i], d, tri);
      new_tri_[i] = tri;
    }
  }

  const PatternShape& shape_;
  const PatternMesh& mesh_;
  Surface surface_;
  const PatternParams& params_;
  PatternRandom rng_;
  int threads_;
  double area_ = 0.0;
  std::vector<double> cumulative_;
  Cells cells_;
  // Relaxation scratch.
  struct Neighbour {
    glm::vec3 world;
    glm::vec3 normal;
    std::uint32_t index;
    std::uint32_t type;
  };
  std::vector<Neighbour> sorted_;
  std::vector<glm::vec3> world_, new_pos_;
  std::vector<std::uint32_t> new_tri_, order_, start_;
  std::vector<std::size_t> key_;
  std::vector<std::uint8_t> cls_;
  glm::vec3 lo_{0.0f};
  float h_ = 1.0f;
  int nx_ = 1, ny_ = 1;
};

}  // namespace

std::string validate_params(const PatternParams& p) {
  const int types = int(p.colors.size());
  if (types < 1 || types > kMaxPatternTypes)
    return "colors: " + std::to_string(types) + " types, expected 1 to 4";
  for (int k = 0; k < types; ++k)
    for (int c = 0; c < 3; ++c)
      if (bad(p.colors[std::size_t(k)][c]) || p.colors[std::size_t(k)][c] < 0.0f)
        return "colors[" + std::to_string(k) + "]: not a finite non-negative colour";
  if (p.segments.empty() || int(p.segments.size()) > kMaxPatternSegments)
    return "segments: " + std::to_string(p.segments.size()) + " segments, expected 1 to 8";
  if (p.mesh.sections < 1 || p.mesh.sections > 4096) return "mesh.sections: expected 1 to 4096";
  if (p.mesh.across < 1 || p.mesh.across > 1024) return "mesh.across: expected 1 to 1024";
  if (!(p.mesh.thickness > 0.0f) || bad(p.mesh.thickness) || p.mesh.thickness > 1.0f)
    return "mesh.thickness: expected a number in (0, 1]";
  if (p.relax_steps < 0 || p.relax_steps > 100000) return "relax_steps: expected 0 to 100000";
  long long total = 0;
  for (std::size_t g = 0; g < p.segments.size(); ++g) {
    const PatternSegment& seg = p.segments[g];
    const std::string sg = "segments[" + std::to_string(g) + "]";
    if (g == 0 && seg.begin != 0.0f) return sg + ".begin: the first segment begins at 0";
    if (g > 0 && !(seg.begin > p.segments[g - 1].begin && seg.begin < 1.0f))
      return sg + ".begin: expected strictly increasing rachis parameters below 1";
    if (seg.stages.empty() || int(seg.stages.size()) > kMaxPatternStages)
      return sg + ".stages: expected 1 to 8 stages";
    for (std::size_t s = 0; s < seg.stages.size(); ++s) {
      const PatternStage& st = seg.stages[s];
      const int gi = int(g), si = int(s);
      if (bad(st.time) || st.time < 0.0f || st.time > 1e4f) return field(gi, si, "time: expected 0 to 1e4");
      if (bad(st.rho) || !(st.rho > 0.0f) || st.rho > 1e3f) return field(gi, si, "rho: expected (0, 1e3]");
      if (double(st.time) * double(st.rho) > 1e6) return field(gi, si, "time x rho: more than 1e6 steps");
      if (bad(st.w_r) || !(st.w_r > 0.0f) || st.w_r > 100.0f) return field(gi, si, "w_r: expected (0, 100]");
      if (bad(st.w_d) || st.w_d < 0.0f || st.w_d > 10.0f) return field(gi, si, "w_d: expected [0, 10]");
      if (bad(st.w_a) || st.w_a < -0.9f || st.w_a > 100.0f) return field(gi, si, "w_a: expected [-0.9, 100]");
      for (int c = 0; c < 3; ++c)
        if (bad(st.anisotropy_dir[c])) return field(gi, si, "anisotropy_dir: not finite");
      for (int c = 0; c < 2; ++c)
        if (bad(st.growth[c]) || !(st.growth[c] >= 0.01f) || st.growth[c] > 100.0f)
          return field(gi, si, "growth: expected factors in [0.01, 100]");
      if (bad(st.spread) || st.spread < 0.0f || st.spread > 10.0f) return field(gi, si, "spread: expected [0, 10]");
      for (int a = 0; a < kMaxPatternTypes; ++a) {
        const float m = st.mitosis_time[std::size_t(a)];
        if (bad(m) || m > 1e6f) return field(gi, si, "mitosis_time: not finite or above 1e6");
        if (m > 0.0f && double(st.time) / double(m) > 40.0)
          return field(gi, si, "mitosis_time: more than 40 generations in the stage");
        double row = 0.0;
        for (int b = 0; b < kMaxPatternTypes; ++b) {
          const float ad = st.adhesion[std::size_t(a)][std::size_t(b)];
          if (bad(ad) || ad < 0.0f || ad > 1.0f) return field(gi, si, "adhesion: expected [0, 1]");
          if (ad != st.adhesion[std::size_t(b)][std::size_t(a)]) return field(gi, si, "adhesion: not symmetric");
          const float sw = st.switching[std::size_t(a)][std::size_t(b)];
          if (bad(sw) || sw < 0.0f || sw > 1.0f) return field(gi, si, "switching: expected [0, 1]");
          if (a != b) row += double(sw);
          if (b >= types && (sw > 0.0f)) return field(gi, si, "switching: to a type without a colour");
        }
        if (row > 1.0 + 1e-6) return field(gi, si, "switching: a row sums to more than 1");
        if (st.initial[std::size_t(a)] < 0) return field(gi, si, "initial: negative count");
        if (a >= types && st.initial[std::size_t(a)] > 0) return field(gi, si, "initial: cells of a type without a colour");
        total += st.initial[std::size_t(a)];
      }
      for (const PatternSeed& sd : st.seeds) {
        if (sd.type < 0 || sd.type >= types) return field(gi, si, "seeds: type without a colour");
        if (sd.side != kLeft && sd.side != kRight) return field(gi, si, "seeds: side is 0 (left) or 1 (right)");
        if (bad(sd.t) || bad(sd.s) || sd.t < 0.0f || sd.t > 1.0f || sd.s < 0.0f || sd.s > 1.0f)
          return field(gi, si, "seeds: t and s in [0, 1]");
      }
      if (s == 0 && st.initial == std::array<int, kMaxPatternTypes>{} && st.seeds.empty())
        return field(gi, si, "initial: the first stage has no cells");
    }
  }
  if (total > kMaxPatternCells) return "initial: more than 1,000,000 cells";
  return {};
}

SimulationResult simulate_mclone(const PatternParams& p, const PatternShape& shape,
                                 std::uint64_t seed, int threads) {
  SimulationResult out;
  for (std::size_t g = 0; g < p.segments.size(); ++g) {
    const float t0 = p.segments[g].begin;
    const float t1 = g + 1 < p.segments.size() ? p.segments[g + 1].begin : 1.0f;
    out.segment_begin.push_back(t0);
    const float a = std::clamp(t0, shape.t_first, shape.t_last);
    const float b = std::clamp(t1, shape.t_first, shape.t_last);
    if (!(b > a)) continue;
    const PatternMesh mesh = build_pattern_mesh(shape, p.mesh, t0, t1);
    out.area += mesh.area();
    PatternRandom mix(seed ^ (0x5851f42d4c957f2dULL * (g + 1)));
    Simulation sim(mesh, shape, p, mix.next(), threads);
    sim.run(p.segments[g], t0, t1);
    const Cells& c = sim.cells();
    for (std::size_t i = 0; i < c.size() && out.cells.size() < kMaxPatternCells; ++i)
      out.cells.push_back(PatternCell{c.pos[i], c.type[i], std::uint8_t(g)});
  }
  return out;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
