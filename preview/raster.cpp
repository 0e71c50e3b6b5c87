#include "feathers/preview/raster.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <type_traits>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace preview {

void DrawList::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, bool skin) {
  indices_.push_back(a);
  indices_.push_back(b);
  indices_.push_back(c);
  skin_.push_back(skin ? 1 : 0);
}

void DrawList::end_group() {
  const std::uint32_t n = std::uint32_t(triangles());
  if (n == open_) return;
  Group g;
  g.first = open_;
  g.count = n - open_;
  g.x0 = g.y0 = 1e30f;
  g.x1 = g.y1 = -1e30f;
  for (std::size_t i = std::size_t(g.first) * 3; i < std::size_t(n) * 3; ++i) {
    const RasterVertex& v = vertices_[indices_[i]];
    g.x0 = std::min(g.x0, v.x);
    g.y0 = std::min(g.y0, v.y);
    g.x1 = std::max(g.x1, v.x);
    g.y1 = std::max(g.y1, v.y);
  }
  groups_.push_back(g);
  open_ = n;
}

namespace {

constexpr int kPatterns = 64;

/// Sample offsets within a pixel: kPatterns rotations of the R2 sequence.
struct Patterns {
  int n = 0;
  std::vector<float> x, y;  ///< [pattern * n + sample]
  explicit Patterns(int samples) : n(samples) {
    x.resize(std::size_t(kPatterns * n));
    y.resize(x.size());
    for (int p = 0; p < kPatterns; ++p) {
      // The first pattern is unrotated; the others by the R2 sequence again.
      const double rx = p == 0 ? 0.0 : std::fmod(p * 0.7548776662466927, 1.0);
      const double ry = p == 0 ? 0.0 : std::fmod(p * 0.5698402909980532, 1.0);
      for (int s = 0; s < n; ++s) {
        const double sx = 0.5 + s * 0.7548776662466927 + rx;
        const double sy = 0.5 + s * 0.5698402909980532 + ry;
        x[std::size_t(p * n + s)] = float(sx - std::floor(sx));
        y[std::size_t(p * n + s)] = float(sy - std::floor(sy));
      }
    }
  }
};

int pattern_of(int px, int py) {
  std::uint32_t h = std::uint32_t(px) * 0x8da6b343u ^ std::uint32_t(py) * 0xd8163841u;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  return int(h & (kPatterns - 1));
}

struct Tile {
  int x0, y0, x1, y1;  ///< pixels [x0, x1) x [y0, y1)
  int w() const { return x1 - x0; }
  int h() const { return y1 - y0; }
};

class TileRaster {
 public:
  /// count: keep, per sample, whether its nearest triangle is skin.
  TileRaster(const Patterns& patterns, const Tile& t, bool count)
      : pat_(patterns), t_(t), n_(std::size_t(patterns.n)) {
    const std::size_t samples = std::size_t(t.w()) * std::size_t(t.h()) * n_;
    depth_.assign(samples, 0.0f);
    colour_.assign(samples * 3, 0.0f);
    if (count) skin_.assign(samples, 0);
  }

  /// kCount: the skin flag is kept (the tile was made with count); without,
  /// the loop is the same as before there was a flag.
  template <bool kCount>
  void triangle(const RasterVertex& a, RasterVertex b, RasterVertex c, std::uint8_t skin) {
    float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    if (!(std::fabs(area) > 1e-12f)) return;
    if (area < 0) {
      std::swap(b, c);
      area = -area;
    }
    const float inv = 1.0f / area;
    // w_k(p) = A_k x + B_k y + C_k, positive inside, w_k = 2 * area opposite vertex k.
    const RasterVertex* v[3] = {&a, &b, &c};
    float A[3], B[3], C[3];
    for (int k = 0; k < 3; ++k) {
      const RasterVertex& p = *v[(k + 1) % 3];
      const RasterVertex& q = *v[(k + 2) % 3];
      A[k] = -(q.y - p.y);
      B[k] = q.x - p.x;
      C[k] = -(A[k] * p.x + B[k] * p.y);
    }
    const float ymin = std::min({a.y, b.y, c.y}), ymax = std::max({a.y, b.y, c.y});
    const int row0 = std::max(t_.y0, int(std::floor(ymin)));
    const int row1 = std::min(t_.y1, int(std::floor(ymax)) + 1);
    for (int py = row0; py < row1; ++py) {
      // The triangle's x-extent within the row's band [py, py + 1].
      const float lo = float(py), hi = float(py + 1);
      float xmin = 1e30f, xmax = -1e30f;
      for (int k = 0; k < 3; ++k) {
        const RasterVertex& p = *v[k];
        const RasterVertex& q = *v[(k + 1) % 3];
        const float ya = std::max(lo, std::min(p.y, q.y));
        const float yb = std::min(hi, std::max(p.y, q.y));
        if (ya > yb) continue;
        if (q.y == p.y) {
          xmin = std::min({xmin, p.x, q.x});
          xmax = std::max({xmax, p.x, q.x});
          continue;
        }
        const float s = (q.x - p.x) / (q.y - p.y);
        const float xa = p.x + s * (ya - p.y), xb = p.x + s * (yb - p.y);
        xmin = std::min({xmin, xa, xb});
        xmax = std::max({xmax, xa, xb});
      }
      if (xmin > xmax) continue;
      const int col0 = std::max(t_.x0, int(std::floor(xmin)));
      const int col1 = std::min(t_.x1, int(std::floor(xmax)) + 1);
      for (int px = col0; px < col1; ++px) {
        const std::size_t base =
            (std::size_t(py - t_.y0) * std::size_t(t_.w()) + std::size_t(px - t_.x0)) * n_;
        const std::size_t pattern = std::size_t(pattern_of(px, py)) * n_;
        const float* ox = &pat_.x[pattern];
        const float* oy = &pat_.y[pattern];
        for (std::size_t s = 0; s < n_; ++s) {
          const float X = float(px) + ox[s], Y = float(py) + oy[s];
          const float w0 = A[0] * X + B[0] * Y + C[0];
          const float w1 = A[1] * X + B[1] * Y + C[1];
          const float w2 = A[2] * X + B[2] * Y + C[2];
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float l0 = w0 * inv, l1 = w1 * inv, l2 = w2 * inv;
          const float z = l0 * a.invz + l1 * b.invz + l2 * c.invz;
          float& d = depth_[base + s];
          if (!(z > d)) continue;
          d = z;
          if constexpr (kCount) skin_[base + s] = skin;
          float* col = &colour_[(base + s) * 3];
          col[0] = l0 * a.r + l1 * b.r + l2 * c.r;
          col[1] = l0 * a.g + l1 * b.g + l2 * c.g;
          col[2] = l0 * a.b + l1 * b.b + l2 * c.b;
        }
      }
    }
  }

  void resolve(Image& image, Coverage* coverage) const {
    const float w = 1.0f / float(n_);
    for (int py = t_.y0; py < t_.y1; ++py)
      for (int px = t_.x0; px < t_.x1; ++px) {
        const std::size_t base =
            (std::size_t(py - t_.y0) * std::size_t(t_.w()) + std::size_t(px - t_.x0)) * n_;
        float sum[4] = {0, 0, 0, 0};
        for (std::size_t s = 0; s < n_; ++s) {
          if (!(depth_[base + s] > 0.0f)) continue;
          const float* col = &colour_[(base + s) * 3];
          sum[0] += col[0];
          sum[1] += col[1];
          sum[2] += col[2];
          sum[3] += 1.0f;
        }
        float* out = image.at(px, py);
        for (int k = 0; k < 4; ++k) out[k] = sum[k] * w;
        if (coverage) {
          unsigned skin = 0;
          for (std::size_t s = 0; s < n_; ++s) skin += skin_[base + s];
          const std::size_t i = coverage->index(px, py);
          coverage->covered[i] = std::uint16_t(sum[3]);
          coverage->skin[i] = std::uint16_t(skin);
        }
      }
  }

 private:
  const Patterns& pat_;
  Tile t_;
  std::size_t n_;
  std::vector<float> depth_;
  std::vector<float> colour_;
  std::vector<std::uint8_t> skin_;  ///< per sample, with count: 1 when its nearest is skin
};

}  // namespace

void rasterize(const DrawList& list, const RasterOptions& o, Image& image, Coverage* coverage) {
  image.width = std::max(0, o.width);
  image.height = std::max(0, o.height);
  const std::size_t pixels = std::size_t(image.width) * std::size_t(image.height);
  image.rgba.assign(pixels * 4, 0.0f);
  if (coverage) {
    coverage->width = image.width;
    coverage->height = image.height;
    coverage->covered.assign(pixels, 0);
    coverage->skin.assign(pixels, 0);
  }
  if (image.width == 0 || image.height == 0) return;
  const int ts = std::max(4, o.tile);
  const int tx = (image.width + ts - 1) / ts, ty = (image.height + ts - 1) / ts;
  // Bin the groups, in draw order, into the tiles their boxes touch.
  std::vector<std::vector<std::uint32_t>> bins(std::size_t(tx) * std::size_t(ty));
  const auto& groups = list.groups();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const DrawList::Group& gr = groups[g];
    if (gr.x1 < 0 || gr.y1 < 0 || gr.x0 >= float(image.width) || gr.y0 >= float(image.height))
      continue;
    const int i0 = std::max(0, int(gr.x0) / ts), i1 = std::min(tx - 1, int(gr.x1) / ts);
    const int j0 = std::max(0, int(gr.y0) / ts), j1 = std::min(ty - 1, int(gr.y1) / ts);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) bins[std::size_t(j * tx + i)].push_back(std::uint32_t(g));
  }
  const Patterns patterns(std::clamp(o.samples, 1, 256));
  const auto& verts = list.vertices();
  const auto& idx = list.indices();
  const auto& skin = list.skin();
  std::atomic<int> next{0};
  auto draw = [&](TileRaster& r, int t, auto count) {
    for (const std::uint32_t g : bins[std::size_t(t)]) {
      const DrawList::Group& gr = groups[g];
      for (std::uint32_t k = gr.first; k < gr.first + gr.count; ++k)
        r.triangle<decltype(count)::value>(verts[idx[3 * k]], verts[idx[3 * k + 1]],
                                           verts[idx[3 * k + 2]], count ? skin[k] : 0);
    }
  };
  auto work = [&] {
    for (int t; (t = next.fetch_add(1)) < tx * ty;) {
      const Tile tile{(t % tx) * ts, (t / tx) * ts, std::min(image.width, (t % tx + 1) * ts),
                      std::min(image.height, (t / tx + 1) * ts)};
      TileRaster r(patterns, tile, coverage != nullptr);
      if (coverage)
        draw(r, t, std::true_type{});
      else
        draw(r, t, std::false_type{});
      r.resolve(image, coverage);
    }
  };
  int threads = o.threads > 0 ? o.threads : int(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, tx * ty);
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
}

}  // namespace preview
FEATHERS_NAMESPACE_END
}  // namespace feathers
