#include "feathers/pattern/pattern.h"

#include "feathers/core/hash.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

constexpr std::uint32_t kLeafSize = 8;

inline float distance2(const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 d = a - b;
  return d.x * d.x + d.y * d.y + d.z * d.z;
}

}  // namespace

// ---------------------------------------------------------------- PointTree

void PointTree::build(const std::vector<glm::vec3>& points, std::vector<std::uint32_t> ids) {
  nodes_.clear();
  ids_ = std::move(ids);
  points_.clear();
  if (ids_.empty()) return;
  // Sort by index first so that the tree does not depend on the caller's order.
  std::sort(ids_.begin(), ids_.end());
  points_.resize(ids_.size());
  for (std::size_t k = 0; k < ids_.size(); ++k) points_[k] = points[ids_[k]];
  nodes_.reserve(2 * ids_.size() / kLeafSize + 2);
  build_node(0, std::uint32_t(ids_.size()), 0);
}

std::int32_t PointTree::build_node(std::uint32_t begin, std::uint32_t end, int depth) {
  const std::int32_t me = std::int32_t(nodes_.size());
  nodes_.push_back(Node{});
  nodes_[std::size_t(me)].begin = begin;
  nodes_[std::size_t(me)].end = end;
  if (end - begin <= kLeafSize || depth > 48) return me;
  Bounds box;
  for (std::uint32_t k = begin; k < end; ++k) box.add(points_[k]);
  const glm::vec3 e = box.extent();
  const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
  if (!(e[axis] > 0.0f)) return me;  // all points coincide: one leaf
  // Sort the range's (point, id) pairs by coordinate, then id.
  std::vector<std::uint32_t> perm(end - begin);
  for (std::uint32_t k = 0; k < perm.size(); ++k) perm[k] = begin + k;
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(perm.begin(), perm.begin() + (mid - begin), perm.end(),
                   [&](std::uint32_t a, std::uint32_t b) {
                     const float pa = points_[a][axis], pb = points_[b][axis];
                     return pa < pb || (pa == pb && ids_[a] < ids_[b]);
                   });
  std::vector<glm::vec3> p(perm.size());
  std::vector<std::uint32_t> id(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) {
    p[k] = points_[perm[k]];
    id[k] = ids_[perm[k]];
  }
  std::copy(p.begin(), p.end(), points_.begin() + begin);
  std::copy(id.begin(), id.end(), ids_.begin() + begin);
  const float split = points_[mid][axis];
  const std::int32_t l = build_node(begin, mid, depth + 1);
  const std::int32_t r = build_node(mid, end, depth + 1);
  Node& n = nodes_[std::size_t(me)];
  n.axis = std::int8_t(axis);
  n.split = split;
  n.left = l;
  n.right = r;
  return me;
}

std::int64_t PointTree::nearest(const glm::vec3& q) const {
  if (nodes_.empty()) return -1;
  float best = std::numeric_limits<float>::infinity();
  std::uint32_t best_id = 0;
  bool found = false;
  // Depth-first, nearer child first; a far child is skipped only when its
  // half-space is strictly farther than the best, so ties are all seen.
  struct Item {
    std::int32_t node;
    float d2;
  };
  Item stack[128];
  int top = 0;
  stack[top++] = {0, 0.0f};
  while (top > 0) {
    const Item it = stack[--top];
    if (found && it.d2 > best) continue;
    const Node& n = nodes_[std::size_t(it.node)];
    if (n.axis < 0) {
      for (std::uint32_t k = n.begin; k < n.end; ++k) {
        const float d = distance2(points_[k], q);
        if (!found || d < best || (d == best && ids_[k] < best_id)) {
          best = d;
          best_id = ids_[k];
          found = true;
        }
      }
      continue;
    }
    const float diff = q[n.axis] - n.split;
    const float plane = diff * diff;
    const std::int32_t near = diff < 0.0f ? n.left : n.right;
    const std::int32_t far = diff < 0.0f ? n.right : n.left;
    if (top + 2 > 128) {
      // Never for a tree of depth <= 48; kept so that no input can overflow.
      stack[top++] = {near, it.d2};
      continue;
    }
    stack[top++] = {far, std::max(it.d2, plane)};
    stack[top++] = {near, it.d2};
  }
  return found ? std::int64_t(best_id) : -1;
}

// ---------------------------------------------------------------- Pattern

void Pattern::build_index() {
  const std::size_t segments = std::max<std::size_t>(1, segment_begin.size());
  positions_.resize(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) positions_[i] = cells[i].position;
  trees_.assign(segments, PointTree{});
  lookup_ids_.assign(segments, {});
  std::vector<std::uint32_t> all;
  for (std::uint32_t i = 0; i < cells.size(); ++i) all.push_back(i);
  for (std::size_t g = 0; g < segments; ++g) {
    std::vector<std::uint32_t> upper, any;
    for (std::uint32_t i = 0; i < cells.size(); ++i) {
      if (cells[i].segment != g) continue;
      any.push_back(i);
      if (-kPatternUpZ * cells[i].position.z < 0.5f * thickness) upper.push_back(i);
    }
    std::vector<std::uint32_t>& ids = lookup_ids_[g];
    ids = !upper.empty() ? upper : (!any.empty() ? any : all);
    trees_[g].build(positions_, ids);
  }
  raster_.assign(cells.empty() ? 0 : std::size_t(2) * kRasterRows * kRasterCols, 0);
  const float span = shape.t_last - shape.t_first;
  raster_scale_ = span > 0.0f ? float(kRasterRows) / span : 0.0f;
  if (cells.empty()) return;
  for (int side = 0; side < 2; ++side)
    for (int r = 0; r < kRasterRows; ++r) {
      const float t = shape.t_first + span * (float(r) + 0.5f) / float(kRasterRows);
      for (int c = 0; c < kRasterCols; ++c) {
        const float s = (float(c) + 0.5f) / float(kRasterCols);
        raster_[(std::size_t(side) * kRasterRows + std::size_t(r)) * kRasterCols + std::size_t(c)] =
            cells[std::size_t(cell_at(side, t, s))].type;
      }
    }
}

int Pattern::segment_of(float t) const {
  int g = 0;
  for (std::size_t k = 1; k < segment_begin.size(); ++k)
    if (t >= segment_begin[k]) g = int(k);
  return g;
}

std::int64_t Pattern::cell_at(int side, float t, float s) const {
  if (trees_.empty()) return -1;
  const float tc = std::clamp(t, shape.t_first, shape.t_last);
  const int g = std::min(segment_of(tc), int(trees_.size()) - 1);
  return trees_[std::size_t(g)].nearest(rest_point(shape, side, tc, s));
}

std::int64_t Pattern::nearest_upper(const glm::vec3& q, float t) const {
  if (trees_.empty()) return -1;
  const int g = std::min(segment_of(std::clamp(t, shape.t_first, shape.t_last)), int(trees_.size()) - 1);
  return trees_[std::size_t(g)].nearest(q);
}

glm::vec3 Pattern::color(int side, float t, float s) const {
  const std::int64_t i = cell_at(side, t, s);
  return i < 0 ? glm::vec3(0.0f) : colors[cells[std::size_t(i)].type];
}

std::int64_t Pattern::nearest_brute(const glm::vec3& q, int segment) const {
  std::int64_t best_i = -1;
  float best = std::numeric_limits<float>::infinity();
  for (const std::uint32_t i : lookup_ids_[std::size_t(segment)]) {
    const float d = distance2(positions_[i], q);
    if (best_i < 0 || d < best) {
      best = d;
      best_i = i;
    }
  }
  return best_i;
}

std::int64_t Pattern::cell_at_brute_force(int side, float t, float s) const {
  if (lookup_ids_.empty()) return -1;
  const float tc = std::clamp(t, shape.t_first, shape.t_last);
  const int g = std::min(segment_of(tc), int(lookup_ids_.size()) - 1);
  return nearest_brute(rest_point(shape, side, tc, s), g);
}

Pattern make_pattern(const SimulationResult& sim, const PatternShape& shape,
                     const std::vector<glm::vec3>& colors, float thickness) {
  Pattern p;
  p.shape = shape;
  p.thickness = thickness;
  p.colors = colors;
  p.segment_begin = sim.segment_begin.empty() ? std::vector<float>{0.0f} : sim.segment_begin;
  p.cells = sim.cells;
  p.build_index();
  return p;
}

Pattern simulate_pattern(const PatternParams& p, const PatternShape& shape, std::uint64_t seed,
                         int threads) {
  return make_pattern(simulate_mclone(p, shape, seed, threads), shape, p.colors, p.mesh.thickness);
}

// ---------------------------------------------------------------- file

namespace {

constexpr char kMagic[8] = {'F', 'P', 'A', 'T', 'T', 'E', 'R', 'N'};
constexpr std::size_t kHeader = 24;
constexpr std::size_t kFixedBody = 176;
constexpr float kMaxValue = 1e6f;

std::uint64_t fnv1a(std::string_view b) { return feathers::fnv1a(b.data(), b.size()); }

void put_u32(std::string& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(char((v >> (8 * k)) & 0xffu));
}
void put_u64(std::string& out, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) out.push_back(char((v >> (8 * k)) & 0xffu));
}
void put_f32(std::string& out, float f) {
  std::uint32_t v;
  std::memcpy(&v, &f, 4);
  put_u32(out, v);
}
void put_vec(std::string& out, const glm::vec3& v) {
  for (int c = 0; c < 3; ++c) put_f32(out, v[c]);
}

std::uint32_t get_u32(std::string_view b, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 0; k < 4; ++k) v |= std::uint32_t(std::uint8_t(b[at + std::size_t(k)])) << (8 * k);
  return v;
}
std::uint64_t get_u64(std::string_view b, std::size_t at) {
  std::uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= std::uint64_t(std::uint8_t(b[at + std::size_t(k)])) << (8 * k);
  return v;
}

/// Reads the body with bounds already checked; fails on a non-finite value.
struct BodyReader {
  std::string_view body;
  std::size_t at = 0;
  std::string what;

  bool f32(float& f, const char* name) {
    const std::uint32_t v = get_u32(body, at);
    std::memcpy(&f, &v, 4);
    if (!std::isfinite(f) || std::fabs(f) > kMaxValue) {
      what = "byte " + std::to_string(kHeader + at) + ", " + name + ": " +
             (std::isfinite(f) ? "magnitude above 1e6" : "not a finite number");
      return false;
    }
    at += 4;
    return true;
  }
  bool vec(glm::vec3& v, const char* name) {
    return f32(v.x, name) && f32(v.y, name) && f32(v.z, name);
  }
};

}  // namespace

std::string encode_pattern(const Pattern& p) {
  std::string body;
  const std::uint32_t types = std::uint32_t(p.colors.size());
  const std::uint32_t segments = std::uint32_t(std::max<std::size_t>(1, p.segment_begin.size()));
  const std::uint32_t cells = std::uint32_t(p.cells.size());
  body.reserve(kFixedBody + 12 * types + 4 * segments + 16 * std::size_t(cells));
  put_u32(body, types);
  put_u32(body, segments);
  put_u32(body, cells);
  put_u32(body, 0);
  for (const auto& c : p.shape.rachis) put_vec(body, c);
  for (const auto& b : p.shape.boundary)
    for (const auto& c : b) put_vec(body, c);
  put_f32(body, p.shape.t_first);
  put_f32(body, p.shape.t_last);
  put_f32(body, p.thickness);
  put_u32(body, 0);
  for (const auto& c : p.colors) put_vec(body, c);
  if (p.segment_begin.empty()) put_f32(body, 0.0f);
  for (const float b : p.segment_begin) put_f32(body, b);
  for (const PatternCell& c : p.cells) {
    put_vec(body, c.position);
    body.push_back(char(c.type));
    body.push_back(char(c.segment));
    body.push_back(0);
    body.push_back(0);
  }
  std::string out(kMagic, sizeof kMagic);
  put_u32(out, kPatternFileVersion);
  put_u32(out, std::uint32_t(body.size()));
  put_u64(out, fnv1a(body));
  out += body;
  return out;
}

namespace {

bool decode(std::string_view bytes, Pattern& out, std::string& error) {
  if (bytes.size() < kHeader) {
    error = "truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the 24-byte header";
    return false;
  }
  if (std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    error = "byte 0: not a pattern file (no FPATTERN magic)";
    return false;
  }
  const std::uint32_t version = get_u32(bytes, 8);
  if (version != kPatternFileVersion) {
    error = "byte 8: version " + std::to_string(version) + ", this build reads version 1";
    return false;
  }
  const std::uint64_t body_size = get_u32(bytes, 12);
  if (body_size != bytes.size() - kHeader) {
    error = "byte 12: the header promises a body of " + std::to_string(body_size) +
            " bytes, the file has " + std::to_string(bytes.size() - kHeader) +
            (body_size > bytes.size() - kHeader ? " (truncated)" : " (trailing bytes)");
    return false;
  }
  const std::string_view body = bytes.substr(kHeader);
  if (get_u64(bytes, 16) != fnv1a(body)) {
    error = "byte 16: checksum mismatch, the file is corrupt";
    return false;
  }
  if (body.size() < kFixedBody) {
    error = "byte 24: body of " + std::to_string(body.size()) + " bytes, at least 176 expected";
    return false;
  }
  const std::uint32_t types = get_u32(body, 0), segments = get_u32(body, 4),
                      cells = get_u32(body, 8);
  if (types < 1 || types > std::uint32_t(kMaxPatternTypes)) {
    error = "byte 24, type count: " + std::to_string(types) + ", expected 1 to 4";
    return false;
  }
  if (segments < 1 || segments > std::uint32_t(kMaxPatternSegments)) {
    error = "byte 28, segment count: " + std::to_string(segments) + ", expected 1 to 8";
    return false;
  }
  if (cells < 1 || cells > kMaxPatternCells) {
    error = "byte 32, cell count: " + std::to_string(cells) + ", expected 1 to 1000000";
    return false;
  }
  if (get_u32(body, 12) != 0 || get_u32(body, 172) != 0) {
    error = "byte " + std::string(get_u32(body, 12) != 0 ? "36" : "196") + ": reserved field not 0";
    return false;
  }
  const std::uint64_t expect =
      kFixedBody + 12ull * types + 4ull * segments + 16ull * std::uint64_t(cells);
  if (expect != body.size()) {
    error = "byte 24: the counts need a body of " + std::to_string(expect) + " bytes, it has " +
            std::to_string(body.size());
    return false;
  }
  Pattern p;
  BodyReader r{body, 16, {}};
  auto fail = [&] {
    error = r.what;
    return false;
  };
  for (auto& c : p.shape.rachis)
    if (!r.vec(c, "rachis")) return fail();
  for (auto& b : p.shape.boundary)
    for (auto& c : b)
      if (!r.vec(c, "boundary")) return fail();
  if (!r.f32(p.shape.t_first, "t_first") || !r.f32(p.shape.t_last, "t_last") ||
      !r.f32(p.thickness, "thickness"))
    return fail();
  if (!(p.shape.t_first >= 0.0f && p.shape.t_first < p.shape.t_last && p.shape.t_last <= 1.0f)) {
    error = "byte 184: t_first and t_last must satisfy 0 <= t_first < t_last <= 1";
    return false;
  }
  if (!(p.thickness > 0.0f)) {
    error = "byte 192, thickness: must be positive";
    return false;
  }
  r.at = kFixedBody;
  p.colors.resize(types);
  for (auto& c : p.colors) {
    if (!r.vec(c, "colour")) return fail();
    if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) {
      error = "byte " + std::to_string(kHeader + r.at - 12) + ", colour: negative component";
      return false;
    }
  }
  p.segment_begin.resize(segments);
  for (std::uint32_t g = 0; g < segments; ++g) {
    const std::size_t at = kHeader + r.at;
    if (!r.f32(p.segment_begin[g], "segment begin")) return fail();
    const bool ok = g == 0 ? p.segment_begin[g] == 0.0f
                           : (p.segment_begin[g] > p.segment_begin[g - 1] && p.segment_begin[g] < 1.0f);
    if (!ok) {
      error = "byte " + std::to_string(at) +
              ", segment begin: the first is 0, the others strictly increasing below 1";
      return false;
    }
  }
  p.cells.resize(cells);
  for (std::uint32_t i = 0; i < cells; ++i) {
    PatternCell& c = p.cells[i];
    if (!r.vec(c.position, "cell position")) return fail();
    const std::uint8_t type = std::uint8_t(body[r.at]), seg = std::uint8_t(body[r.at + 1]);
    const std::size_t at = kHeader + r.at;
    if (type >= types || seg >= segments || body[r.at + 2] != 0 || body[r.at + 3] != 0) {
      error = "byte " + std::to_string(at) + ", cell " + std::to_string(i) + ": " +
              (type >= types ? "type " + std::to_string(type) + " without a colour"
                             : seg >= segments ? "segment " + std::to_string(seg) + " out of range"
                                               : std::string("reserved bytes not 0"));
      return false;
    }
    c.type = type;
    c.segment = seg;
    r.at += 4;
  }
  p.build_index();
  out = std::move(p);
  return true;
}

}  // namespace

bool decode_pattern(std::string_view bytes, Pattern& p, std::string* error) {
  std::string e;
  bool ok = false;
  try {
    ok = decode(bytes, p, e);
  } catch (const std::exception& x) {
    e = std::string("cannot decode: ") + x.what();
  } catch (...) {
    e = "cannot decode: unknown error";
  }
  if (!ok && error) *error = e;
  return ok;
}

bool read_pattern_file(const std::string& path, Pattern& p, std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error) *error = path + ": " + what;
    return false;
  };
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return fail(std::string("cannot open: ") + std::strerror(errno));
  std::string bytes;
  constexpr std::size_t kMaxFile = kHeader + kFixedBody + 12 * 4 + 4 * 8 + 16 * std::size_t(kMaxPatternCells);
  bool ok = true;
  try {
    char buf[65536];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) {
      if (bytes.size() + n > kMaxFile) {
        ok = false;
        break;
      }
      bytes.append(buf, n);
    }
  } catch (...) {
    std::fclose(f);
    return fail("out of memory");
  }
  const bool read_error = std::ferror(f) != 0;
  std::fclose(f);
  if (!ok) return fail("larger than any valid pattern file");
  if (read_error) return fail("read error");
  std::string e;
  if (!decode_pattern(bytes, p, &e)) return fail(e);
  return true;
}

// ---------------------------------------------------------------- cache

const Pattern* PatternCache::get(const std::string& path, Report report) {
  try {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = entries_.find(path);
    if (it != entries_.end()) return it->second.get();
    ++loads_;
    auto p = std::make_unique<Pattern>();
    std::string error;
    if (!read_pattern_file(path, *p, &error)) {
      p.reset();
      if (report) {
        const std::string line =
            "pattern file " + error + "; feathers using it keep their base colour";
        report(line.c_str());
      }
    }
    return entries_.emplace(path, std::move(p)).first->second.get();
  } catch (...) {
    if (report) report("pattern cache: out of memory");
    return nullptr;
  }
}

std::size_t PatternCache::loads() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return loads_;
}

void apply_patterns(const FeatherSet& set, const std::vector<const Pattern*>& patterns,
                    Expansion& ex) {
  CurveBatch& barbs = ex.barbs;
  const std::size_t nvar = std::size_t(barbs.varying_per_curve());
  const float inv = 1.0f / float(nvar - 1);
  for (std::size_t fi = 0; fi < set.feathers.size(); ++fi) {
    const Feather& f = set.feathers[fi];
    if (f.pattern < 0) continue;
    const Pattern* pattern = patterns[std::size_t(f.pattern)];
    if (!pattern) continue;
    const BarbRange& range = ex.ranges[fi];
    std::size_t b = range.first;
    for (int side = 0; side < 2; ++side) {
      const ControlParams& p = f.params[side];
      const float t0 = p.t[0], span = p.t[p.count - 1] - p.t[0];
      const float pt0 = pattern->shape.t_first, pspan = pattern->shape.t_last - pt0;
      const float scale = span > 0.0f ? pspan / span : 0.0f;
      const int count = side == kLeft ? range.left : range.right;
      for (int m = 0; m < count; ++m, ++b) {
        const float t = pt0 + (barbs.t[b * nvar] - t0) * scale;
        float* cs = barbs.Cs.data() + b * nvar * 3;
        for (std::size_t k = 0; k < nvar; ++k) {
          const glm::vec3 c = pattern->color_fast(side, t, float(k) * inv);
          cs[3 * k] = c.r;
          cs[3 * k + 1] = c.g;
          cs[3 * k + 2] = c.b;
        }
      }
    }
  }
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
