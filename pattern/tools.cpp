#include "feathers/pattern/tools.h"

#include "feathers/io/exr.h"
#include "feathers/io/output_file.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

using nlohmann::json;

/// Walks a parameter file, remembering the first error with its key.
class Reader {
 public:
  explicit Reader(int types) : types_(types) {}
  std::string error;

  bool fail(const std::string& key, const std::string& what) {
    if (error.empty()) error = key + ": " + what;
    return false;
  }

  bool keys(const json& j, const std::string& key, std::initializer_list<const char*> allowed) {
    if (!j.is_object()) return fail(key.empty() ? "(top level)" : key, "expected an object");
    for (auto it = j.begin(); it != j.end(); ++it) {
      bool known = false;
      for (const char* a : allowed) known = known || it.key() == a;
      if (!known) return fail(join(key, it.key()), "unknown key");
    }
    return true;
  }

  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

  bool number(const json& j, const std::string& key, float& out) {
    if (!j.is_number()) return fail(key, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v) || std::fabs(v) > 1e30) return fail(key, "not a finite number");
    out = float(v);
    return true;
  }

  bool integer(const json& j, const std::string& key, int& out, long long lo, long long hi) {
    if (!j.is_number_integer()) return fail(key, "expected an integer");
    const long long v = j.get<long long>();
    if (v < lo || v > hi)
      return fail(key, "expected " + std::to_string(lo) + " to " + std::to_string(hi));
    out = int(v);
    return true;
  }

  template <std::size_t N>
  bool numbers(const json& j, const std::string& key, float* out, std::size_t lo = N) {
    if (!j.is_array() || j.size() < lo || j.size() > N)
      return fail(key, lo == N ? "expected an array of " + std::to_string(N) + " numbers"
                               : "expected an array of " + std::to_string(lo) + " to " +
                                     std::to_string(N) + " numbers");
    for (std::size_t k = 0; k < j.size(); ++k)
      if (!number(j[k], key + "[" + std::to_string(k) + "]", out[k])) return false;
    return true;
  }

  bool per_type(const json& j, const std::string& key, std::array<float, kMaxPatternTypes>& out) {
    if (!j.is_array() || int(j.size()) != types_)
      return fail(key, "expected one number per colour (" + std::to_string(types_) + ")");
    for (std::size_t k = 0; k < j.size(); ++k)
      if (!number(j[k], key + "[" + std::to_string(k) + "]", out[k])) return false;
    return true;
  }

  bool type_index(const json& j, const std::string& key, int& out) {
    return integer(j, key, out, 0, types_ - 1);
  }

  bool stage(const json& j, const std::string& key, PatternStage& st) {
    if (!keys(j, key, {"time", "rho", "w_r", "w_d", "w_a", "anisotropy_dir", "growth", "law",
                       "spread", "mitosis_time", "adhesion", "switching", "initial", "seeds"}))
      return false;
    auto k = [&](const char* name) { return join(key, name); };
    if (j.contains("time") && !number(j["time"], k("time"), st.time)) return false;
    if (j.contains("rho") && !number(j["rho"], k("rho"), st.rho)) return false;
    if (j.contains("w_r") && !number(j["w_r"], k("w_r"), st.w_r)) return false;
    if (j.contains("w_d") && !number(j["w_d"], k("w_d"), st.w_d)) return false;
    if (j.contains("w_a") && !number(j["w_a"], k("w_a"), st.w_a)) return false;
    if (j.contains("anisotropy_dir") &&
        !numbers<3>(j["anisotropy_dir"], k("anisotropy_dir"), &st.anisotropy_dir[0]))
      return false;
    if (j.contains("growth") && !numbers<2>(j["growth"], k("growth"), &st.growth[0])) return false;
    if (j.contains("law")) {
      const json& l = j["law"];
      if (l == "gaussian") st.law = DivisionLaw::kGaussian;
      else if (l == "exponential") st.law = DivisionLaw::kExponential;
      else return fail(k("law"), "expected \"gaussian\" or \"exponential\"");
    }
    if (j.contains("spread") && !number(j["spread"], k("spread"), st.spread)) return false;
    if (j.contains("mitosis_time") && !per_type(j["mitosis_time"], k("mitosis_time"), st.mitosis_time))
      return false;
    if (j.contains("adhesion")) {
      const json& a = j["adhesion"];
      const std::string ka = k("adhesion");
      if (a.is_array() && !a.empty() && a[0].is_array()) {
        if (int(a.size()) != types_) return fail(ka, "expected a square matrix, one row per colour");
        for (int r = 0; r < types_; ++r)
          if (!per_type(a[std::size_t(r)], ka + "[" + std::to_string(r) + "]", st.adhesion[std::size_t(r)]))
            return false;
      } else {
        std::array<float, kMaxPatternTypes> d{};
        if (!per_type(a, ka, d)) return false;
        for (int r = 0; r < types_; ++r) st.adhesion[std::size_t(r)][std::size_t(r)] = d[std::size_t(r)];
      }
    }
    if (j.contains("switching")) {
      const json& s = j["switching"];
      const std::string ks = k("switching");
      if (!s.is_array()) return fail(ks, "expected an array of [from, to, probability]");
      for (std::size_t e = 0; e < s.size(); ++e) {
        const std::string ke = ks + "[" + std::to_string(e) + "]";
        if (!s[e].is_array() || s[e].size() != 3) return fail(ke, "expected [from, to, probability]");
        int from = 0, to = 0;
        float p = 0.0f;
        if (!type_index(s[e][0], ke + "[0]", from) || !type_index(s[e][1], ke + "[1]", to) ||
            !number(s[e][2], ke + "[2]", p))
          return false;
        if (from == to) return fail(ke, "a type does not switch to itself");
        st.switching[std::size_t(from)][std::size_t(to)] = p;
      }
    }
    if (j.contains("initial")) {
      const json& in = j["initial"];
      if (!in.is_array() || int(in.size()) != types_)
        return fail(k("initial"), "expected one cell count per colour (" + std::to_string(types_) + ")");
      for (std::size_t t = 0; t < in.size(); ++t)
        if (!integer(in[t], k("initial") + "[" + std::to_string(t) + "]", st.initial[t], 0,
                     kMaxPatternCells))
          return false;
    }
    if (j.contains("seeds")) {
      const json& s = j["seeds"];
      if (!s.is_array()) return fail(k("seeds"), "expected an array of seeds");
      for (std::size_t e = 0; e < s.size(); ++e) {
        const std::string ke = k("seeds") + "[" + std::to_string(e) + "]";
        if (!keys(s[e], ke, {"type", "side", "t", "s"})) return false;
        PatternSeed sd;
        if (!s[e].contains("type") || !type_index(s[e]["type"], ke + ".type", sd.type)) {
          return fail(ke + ".type", "expected a type index");
        }
        if (s[e].contains("side")) {
          const json& side = s[e]["side"];
          if (side == "left") sd.side = kLeft;
          else if (side == "right") sd.side = kRight;
          else return fail(ke + ".side", "expected \"left\" or \"right\"");
        }
        if (s[e].contains("t") && !number(s[e]["t"], ke + ".t", sd.t)) return false;
        if (s[e].contains("s") && !number(s[e]["s"], ke + ".s", sd.s)) return false;
        st.seeds.push_back(sd);
      }
    }
    return true;
  }

  bool stages(const json& j, const std::string& key, PatternSegment& seg) {
    if (!j.is_array() || j.empty()) return fail(key, "expected a non-empty array of stages");
    for (std::size_t s = 0; s < j.size(); ++s) {
      seg.stages.emplace_back();
      if (!stage(j[s], key + "[" + std::to_string(s) + "]", seg.stages.back())) return false;
    }
    return true;
  }

  bool vane(const json& j, VaneShape& v) {
    if (!keys(j, "vane", {"t", "length", "angle", "curl", "lift", "side_scale"})) return false;
    if (!j.contains("t")) return fail("vane.t", "required: the control barbs' rachis parameters");
    const std::size_t n = j["t"].is_array() ? j["t"].size() : 0;
    if (n < 2 || n > std::size_t(Limits::kMaxControlBarbs))
      return fail("vane.t", "expected 2 to 8 rachis parameters");
    v.count = int(n);
    const std::pair<const char*, float*> arrays[] = {{"t", v.t.data()}, {"length", v.length.data()},
                                                     {"angle", v.angle.data()}, {"curl", v.curl.data()},
                                                     {"lift", v.lift.data()}};
    for (const auto& [name, out] : arrays) {
      if (!j.contains(name)) continue;
      if (!j[name].is_array() || j[name].size() != n)
        return fail(std::string("vane.") + name, "expected " + std::to_string(n) + " numbers, one per control barb");
      for (std::size_t k = 0; k < n; ++k)
        if (!number(j[name][k], std::string("vane.") + name + "[" + std::to_string(k) + "]", out[k]))
          return false;
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (v.t[k] < 0.0f || v.t[k] > 1.0f || (k > 0 && !(v.t[k] > v.t[k - 1])))
        return fail("vane.t", "expected strictly increasing parameters in [0, 1]");
      if (!(v.length[k] >= 0.0f) || v.length[k] > 100.0f) return fail("vane.length", "expected 0 to 100");
    }
    if (j.contains("side_scale") && !numbers<2>(j["side_scale"], "vane.side_scale", v.side_scale.data()))
      return false;
    return true;
  }

  int types_;
};

}  // namespace

bool parse_pattern_spec(std::string_view text, const std::string& source, PatternSpec& spec,
                        std::string* error) {
  auto fail = [&](const std::string& what) {
    if (error) *error = source + ": " + what;
    return false;
  };
  try {
    json j;
    try {
      j = json::parse(text);
    } catch (const json::parse_error& e) {
      return fail(std::string("not valid JSON: ") + e.what());
    }
    PatternSpec out;
    Reader pre(1);
    if (!pre.keys(j, "", {"version", "description", "colors", "mesh", "relax_steps", "vane",
                          "segments", "stages"}))
      return fail(pre.error);
    if (!j.contains("version") || j["version"] != 1) return fail("version: expected 1");
    if (j.contains("description") && !j["description"].is_string())
      return fail("description: expected a string");
    if (!j.contains("colors") || !j["colors"].is_array() || j["colors"].empty() ||
        j["colors"].size() > std::size_t(kMaxPatternTypes))
      return fail("colors: expected 1 to 4 colours, [r, g, b] each");
    Reader r(int(j["colors"].size()));
    for (std::size_t k = 0; k < j["colors"].size(); ++k) {
      glm::vec3 c;
      if (!r.numbers<3>(j["colors"][k], "colors[" + std::to_string(k) + "]", &c[0])) return fail(r.error);
      out.params.colors.push_back(c);
    }
    if (j.contains("mesh")) {
      const json& m = j["mesh"];
      if (!r.keys(m, "mesh", {"sections", "across", "thickness"})) return fail(r.error);
      if (m.contains("sections") && !r.integer(m["sections"], "mesh.sections", out.params.mesh.sections, 1, 4096))
        return fail(r.error);
      if (m.contains("across") && !r.integer(m["across"], "mesh.across", out.params.mesh.across, 1, 1024))
        return fail(r.error);
      if (m.contains("thickness") && !r.number(m["thickness"], "mesh.thickness", out.params.mesh.thickness))
        return fail(r.error);
    }
    if (j.contains("relax_steps") &&
        !r.integer(j["relax_steps"], "relax_steps", out.params.relax_steps, 0, 100000))
      return fail(r.error);
    if (j.contains("vane") && !r.vane(j["vane"], out.vane)) return fail(r.error);
    if (j.contains("segments") == j.contains("stages"))
      return fail("expected either \"stages\" (one segment) or \"segments\"");
    if (j.contains("stages")) {
      out.params.segments.emplace_back();
      if (!r.stages(j["stages"], "stages", out.params.segments.back())) return fail(r.error);
    } else {
      const json& s = j["segments"];
      if (!s.is_array() || s.empty() || s.size() > std::size_t(kMaxPatternSegments))
        return fail("segments: expected 1 to 8 segments");
      for (std::size_t g = 0; g < s.size(); ++g) {
        const std::string key = "segments[" + std::to_string(g) + "]";
        if (!r.keys(s[g], key, {"begin", "stages"})) return fail(r.error);
        out.params.segments.emplace_back();
        PatternSegment& seg = out.params.segments.back();
        if (s[g].contains("begin") && !r.number(s[g]["begin"], key + ".begin", seg.begin))
          return fail(r.error);
        if (!s[g].contains("stages")) return fail(key + ".stages: required");
        if (!r.stages(s[g]["stages"], key + ".stages", seg)) return fail(r.error);
      }
    }
    const std::string why = validate_params(out.params);
    if (!why.empty()) return fail(why);
    spec = std::move(out);
    return true;
  } catch (const std::exception& e) {
    return fail(std::string("cannot read the parameters: ") + e.what());
  }
}

// The presets, after the three results of Franco and Walter's "Direct
// texture synthesis of feather pigmentation patterns" (Tables 1 and 2);
// docs/patterns.md explains every value that is not in the tables.
namespace {

constexpr std::string_view kEyespot = R"json({
  "version": 1,
  "description": "central eyespot, a cascade of two simulations (peacock, Table 1); types F, B, M, I",
  "colors": [[0.50, 0.28, 0.05], [0.22, 0.30, 0.04], [0.04, 0.42, 0.36], [0.02, 0.03, 0.20]],
  "stages": [
    {"time": 40, "rho": 18, "w_r": 3.0, "w_d": 0.15,
     "mitosis_time": [5, 150, 7, 0],
     "adhesion": [[0.6, 0.0, 0.75, 0.0],
                  [0.0, 0.4, 0.0, 0.0],
                  [0.75, 0.0, 0.95, 0.0],
                  [0.0, 0.0, 0.0, 0.0]],
     "switching": [[0, 2, 0.3]], "initial": [0, 5000, 0, 0],
     "seeds": [{"type": 0, "side": "left", "t": 0.72, "s": 0.0}]},
    {"time": 40, "rho": 18, "w_r": 3.0, "w_d": 0.1,
     "mitosis_time": [160, 160, 160, 5],
     "adhesion": [[0.2, 0.0, 0.25, 0.0],
                  [0.0, 0.2, 0.0, 0.0],
                  [0.25, 0.0, 0.3, 0.6],
                  [0.0, 0.0, 0.6, 0.95]],
     "seeds": [{"type": 3, "side": "left", "t": 0.72, "s": 0.0}]}
  ]
})json";

constexpr std::string_view kStripes = R"json({
  "version": 1,
  "description": "bars across the vane (Figure 7, Table 2), then a widening of the bars; types F, B",
  "colors": [[0.03, 0.025, 0.02], [0.80, 0.72, 0.55]],
  "stages": [
    {"time": 30, "rho": 18, "w_r": 2.4, "w_d": 0.1,
     "mitosis_time": [10, 150], "adhesion": [0.9, 0.6],
     "w_a": 4, "anisotropy_dir": [1, 0, 0], "initial": [254, 4664]},
    {"time": 20, "rho": 18, "w_r": 2.4, "w_d": 0.1,
     "mitosis_time": [10, 0], "adhesion": [0.3, 0.6],
     "w_a": 4, "anisotropy_dir": [1, 0, 0]}
  ]
})json";

constexpr std::string_view kSpots = R"json({
  "version": 1,
  "description": "a central spot and small circular spots, two segments (Figure 8, Table 2); types F, B",
  "colors": [[0.85, 0.80, 0.62], [0.04, 0.035, 0.03]],
  "segments": [
    {"begin": 0.0, "stages": [
      {"time": 30, "rho": 18, "w_r": 3.0, "w_d": 0.1,
       "mitosis_time": [6, 150], "adhesion": [0.9, 0.6], "initial": [0, 1400],
       "seeds": [{"type": 0, "side": "left", "t": 0.26, "s": 0.45},
                 {"type": 0, "side": "left", "t": 0.31, "s": 0.8},
                 {"type": 0, "side": "right", "t": 0.26, "s": 0.45},
                 {"type": 0, "side": "right", "t": 0.31, "s": 0.8}]}]},
    {"begin": 0.36, "stages": [
      {"time": 55, "rho": 18, "w_r": 3.0, "w_d": 0.1,
       "mitosis_time": [6, 150], "adhesion": [0.9, 0.6], "initial": [0, 3600],
       "seeds": [{"type": 0, "side": "left", "t": 0.66, "s": 0.0}]}]}
  ]
})json";

}  // namespace

std::vector<std::string> pattern_preset_names() { return {"eyespot", "stripes", "spots"}; }

std::string_view pattern_preset_json(const std::string& name) {
  if (name == "eyespot") return kEyespot;
  if (name == "stripes") return kStripes;
  if (name == "spots") return kSpots;
  return {};
}

bool load_pattern_spec(const std::string& name, PatternSpec& spec, std::string* error) {
  const std::string_view preset = pattern_preset_json(name);
  if (!preset.empty()) return parse_pattern_spec(preset, "preset " + name, spec, error);
  std::string text;
  if (!read_file(name, text)) {
    if (error)
      *error = name + ": cannot read (not a preset either: eyespot, stripes, spots)";
    return false;
  }
  return parse_pattern_spec(text, name, spec, error);
}

std::vector<float> render_pattern_image(const Pattern& p, int width, int height) {
  std::vector<float> rgba(std::size_t(width) * std::size_t(height) * 4, 0.0f);
  for (int row = 0; row < height; ++row) {
    const float t = 1.0f - (float(row) + 0.5f) / float(height);
    if (t < p.shape.t_first || t > p.shape.t_last) continue;
    for (int col = 0; col < width; ++col) {
      const float x = (float(col) + 0.5f) / float(width);
      const int side = x < 0.5f ? kLeft : kRight;
      const float s = x < 0.5f ? 1.0f - 2.0f * x : 2.0f * x - 1.0f;
      const glm::vec3 c = p.color(side, t, s);
      float* px = &rgba[(std::size_t(row) * std::size_t(width) + std::size_t(col)) * 4];
      px[0] = c.x;
      px[1] = c.y;
      px[2] = c.z;
      px[3] = 1.0f;
    }
  }
  return rgba;
}

std::vector<float> render_pattern_rest_image(const Pattern& p, int width, int height) {
  std::vector<float> rgba(std::size_t(width) * std::size_t(height) * 4, 0.0f);
  MeshSettings fine;
  fine.sections = 256;
  fine.across = 64;
  const PatternMesh mesh = build_pattern_mesh(p.shape, fine);
  const std::size_t upper = std::size_t(fine.sections) * std::size_t(2 * fine.across) * 2;
  Bounds box;
  for (std::size_t i = 0; i < upper; ++i)
    for (const auto v : mesh.triangles[i]) box.add(mesh.vertices[v]);
  const glm::vec3 e = box.extent();
  const float scale = std::max(e.x / float(width), e.y / float(height)) * 1.02f;
  const glm::vec2 mid(0.5f * (box.lo.x + box.hi.x), 0.5f * (box.lo.y + box.hi.y));
  auto to_rest = [&](int col, int row) {
    return glm::vec2(mid.x + (float(col) + 0.5f - 0.5f * float(width)) * scale,
                     mid.y - (float(row) + 0.5f - 0.5f * float(height)) * scale);
  };
  auto cross2 = [](glm::vec2 a, glm::vec2 b) { return a.x * b.y - a.y * b.x; };
  for (std::size_t i = 0; i < upper; ++i) {
    const auto& t = mesh.triangles[i];
    // Upper triangles come row by row along the rachis: the row's parameter
    // picks the segment.
    const float row_t = p.shape.t_first + (p.shape.t_last - p.shape.t_first) *
                                              (float(i / std::size_t(4 * fine.across)) + 0.5f) /
                                              float(fine.sections);
    const glm::vec2 a(mesh.vertices[t[0]]), b(mesh.vertices[t[1]]), c(mesh.vertices[t[2]]);
    const float lo_x = std::min({a.x, b.x, c.x}), hi_x = std::max({a.x, b.x, c.x});
    const float lo_y = std::min({a.y, b.y, c.y}), hi_y = std::max({a.y, b.y, c.y});
    const int c0 = std::max(0, int((lo_x - mid.x) / scale + 0.5f * float(width)) - 1);
    const int c1 = std::min(width - 1, int((hi_x - mid.x) / scale + 0.5f * float(width)) + 1);
    const int r0 = std::max(0, int((mid.y - hi_y) / scale + 0.5f * float(height)) - 1);
    const int r1 = std::min(height - 1, int((mid.y - lo_y) / scale + 0.5f * float(height)) + 1);
    for (int row = r0; row <= r1; ++row)
      for (int col = c0; col <= c1; ++col) {
        const glm::vec2 q = to_rest(col, row);
        const float w0 = cross2(b - a, q - a), w1 = cross2(c - b, q - b), w2 = cross2(a - c, q - c);
        if (!((w0 <= 0 && w1 <= 0 && w2 <= 0) || (w0 >= 0 && w1 >= 0 && w2 >= 0))) continue;
        float* px = &rgba[(std::size_t(row) * std::size_t(width) + std::size_t(col)) * 4];
        if (px[3] > 0.0f) continue;
        const std::int64_t k = p.nearest_upper(glm::vec3(q, 0.0f), row_t);
        const glm::vec3 colr = k < 0 ? glm::vec3(0.0f) : p.colors[p.cells[std::size_t(k)].type];
        px[0] = colr.x;
        px[1] = colr.y;
        px[2] = colr.z;
        px[3] = 1.0f;
      }
  }
  return rgba;
}

bool write_pattern_exr(const std::string& path, const std::vector<float>& rgba, int width,
                       int height, std::string* error) {
  std::string e;
  bool ok = false;
  if (width > 0 && height > 0 && rgba.size() < 4 * std::size_t(width) * std::size_t(height))
    e = path + ": " + std::to_string(rgba.size()) + " floats for a " + std::to_string(width) +
        " x " + std::to_string(height) + " RGBA image";
  else
    ok = write_rgba_exr(path, rgba.data(), width, height, e);
  if (!ok && error) *error = e;
  return ok;
}

bool write_pattern_file(const std::string& path, const Pattern& p, std::string* error) {
  try {
    std::string e;
    if (!write_file_atomically(path, encode_pattern(p), e)) {
      if (error) *error = e;
      return false;
    }
    return true;
  } catch (const std::exception& x) {
    if (error) *error = path + ": " + x.what();
    return false;
  }
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
