// The preview's reading of RIB: graphics state, camera, lights, archives and
// procedurals, and the geometry turned into shaded raster triangles.
#include "feathers/preview/preview.h"

#include "feathers/core/shading.h"
#include "feathers/io/output_file.h"
#include "feathers/io/procedural2_request.h"
#include "feathers/io/rib_reader.h"
#include "feathers/io/rib_walker.h"
#include "feathers/io/texture_map.h"
#include "feathers/ri/procedural_host.h"
#include "feathers/ri/ri_stub.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace preview {

// ---------------------------------------------------------------------------
// Camera

void Camera::finish() {
  if (screen_given) return;
  const float a = float(width) * pixel_aspect / float(height);
  screen = a >= 1.0f ? std::array<float, 4>{-a, a, -1.0f, 1.0f}
                     : std::array<float, 4>{-1.0f, 1.0f, -1.0f / a, 1.0f / a};
}

glm::vec3 Camera::to_raster(glm::vec3 p) const {
  float sx = p.x, sy = p.y;
  if (perspective) {
    const float k = 1.0f / (p.z * std::tan(glm::radians(fov) * 0.5f));
    sx *= k;
    sy *= k;
  }
  return {(sx - screen[0]) / (screen[1] - screen[0]) * float(width),
          (screen[3] - sy) / (screen[3] - screen[2]) * float(height), p.z};
}

namespace {

std::array<glm::vec3, 8> corners(const glm::mat4& m, const float b[6]) {
  std::array<glm::vec3, 8> c;
  for (int i = 0; i < 8; ++i)
    c[std::size_t(i)] =
        glm::vec3(m * glm::vec4(b[i & 1], b[2 + ((i >> 1) & 1)], b[4 + ((i >> 2) & 1)], 1.0f));
  return c;
}

}  // namespace

bool Camera::visible(const glm::mat4& m, const float b[6]) const {
  const auto c = corners(m, b);
  const float k = perspective ? std::tan(glm::radians(fov) * 0.5f) : 1.0f;
  // Planes as f(p) >= 0 inside.
  auto outside_all = [&](auto f) {
    for (const glm::vec3& p : c)
      if (f(p) >= 0.0f) return false;
    return true;
  };
  auto w = [&](const glm::vec3& p) { return perspective ? p.z * k : 1.0f; };
  if (outside_all([&](const glm::vec3& p) { return p.z - near; })) return false;
  if (outside_all([&](const glm::vec3& p) { return far - p.z; })) return false;
  if (outside_all([&](const glm::vec3& p) { return p.x - screen[0] * w(p); })) return false;
  if (outside_all([&](const glm::vec3& p) { return screen[1] * w(p) - p.x; })) return false;
  if (outside_all([&](const glm::vec3& p) { return p.y - screen[2] * w(p); })) return false;
  if (outside_all([&](const glm::vec3& p) { return screen[3] * w(p) - p.y; })) return false;
  return true;
}

float Camera::detail(const glm::mat4& m, const float b[6]) const {
  const auto c = corners(m, b);
  float x0 = 1e30f, y0 = 1e30f, x1 = -1e30f, y1 = -1e30f;
  for (const glm::vec3& p : c) {
    if (perspective && !(p.z > 1e-6f)) return 1.0e38f;
    const glm::vec3 r = to_raster(p);
    x0 = std::min(x0, r.x);
    x1 = std::max(x1, r.x);
    y0 = std::min(y0, r.y);
    y1 = std::max(y1, r.y);
  }
  return (x1 - x0) * (y1 - y0);
}

// ---------------------------------------------------------------------------
// The scene

namespace {

using ri::StorageClass;
using ri::ValueType;

/// A primitive variable: its declaration and values (floats only).
struct Var {
  ri::Declaration decl;
  const float* f = nullptr;
  std::size_t n = 0;
};

const Var* find_var(const std::vector<Var>& vars, std::string_view name) {
  for (const Var& v : vars)
    if (v.decl.name == name && v.f) return &v;
  return nullptr;
}

struct Attributes {
  glm::mat4 ctm{1.0f};  ///< object to camera (column vectors)
  glm::vec3 color{1.0f};
  std::string surface = "defaultsurface";
  shading::Params feather;
  shading::SkinParams skin;
  std::string texturename;      ///< Surface "feather" "texturename", as given
  std::vector<char> lights_on;  ///< per light defined so far; lights after its end are off
  // Basis of cubic curves (v direction) and its step.
  std::array<float, 16> basis{-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};
  int vstep = 3;
};

/// An RGB image looked up as RSL's texture() does: s across from the left,
/// t down from the top, bilinear between pixel centres, clamped at the edges.
struct Texture {
  int width = 0, height = 0;
  std::vector<float> rgb;
  glm::vec3 lookup(float s, float t) const {
    const float x = std::clamp(s * float(width) - 0.5f, 0.0f, float(width - 1));
    const float y = std::clamp(t * float(height) - 0.5f, 0.0f, float(height - 1));
    const int x0 = int(x), y0 = int(y);
    const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
    const float fx = x - float(x0), fy = y - float(y0);
    auto at = [&](int i, int j) {
      const float* p = &rgb[(std::size_t(j) * std::size_t(width) + std::size_t(i)) * 3];
      return glm::vec3(p[0], p[1], p[2]);
    };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) +
           fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
  }
};

/// Reads an OpenEXR image into t, as the painted maps are read (the same
/// checks of its headers before the library allocates anything, the same
/// limits). False when it is not one, or not a readable one.
bool load_exr(const std::string& path, Texture& t) {
  try {
    const TextureMap map = TextureMap::load(path);
    if (map.width() < 1 || map.height() < 1) return false;
    t.width = map.width();
    t.height = map.height();
    t.rgb.clear();
    t.rgb.reserve(std::size_t(t.width) * std::size_t(t.height) * 3);
    for (int y = 0; y < t.height; ++y)
      for (int x = 0; x < t.width; ++x) {
        const glm::vec4& c = map.texel(x, y);
        t.rgb.insert(t.rgb.end(), {c.r, c.g, c.b});
      }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

struct LightDef {
  enum Kind { kAmbient, kDistant, kPoint, kSpot } kind = kDistant;
  glm::vec3 from{0.0f}, axis{0.0f, 0.0f, 1.0f};  ///< camera space
  glm::vec3 color{1.0f};                         ///< intensity x lightcolor
  float cos_outer = 0, cos_inner = 0, beam = 2;
  std::string handle;
};

bool is_file(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

/// The numbers of a parameter value (a number or an array of them).
std::vector<float> numbers_of(const RibValue& v) {
  if (v.kind == RibValue::Kind::kNumber) return {float(v.number)};
  std::vector<float> out;
  for (double d : v.numbers) out.push_back(float(d));
  return out;
}

/// A request's arguments read leniently: what is missing or of another
/// kind reads as a default.
struct Args {
  const std::vector<RibValue>& a;
  std::size_t size() const { return a.size(); }
  /// Argument i if it is a number, else def.
  float num(std::size_t i, float def = 0.0f) const {
    return i < a.size() && a[i].kind == RibValue::Kind::kNumber ? float(a[i].number) : def;
  }
  /// Argument i if it is a string, else "".
  std::string str(std::size_t i) const {
    return i < a.size() && a[i].kind == RibValue::Kind::kString ? a[i].text : std::string();
  }
  /// The numbers of argument i (a number or an array of them).
  std::vector<float> arr(std::size_t i) const {
    return i < a.size() ? numbers_of(a[i]) : std::vector<float>();
  }
  /// count numbers given either as one array or as count arguments
  /// (ScreenWindow, Color, Sphere).
  std::vector<float> numbers(std::size_t count) const {
    if (a.size() == 1) return arr(0);
    std::vector<float> out;
    for (std::size_t i = 0; i < count; ++i) out.push_back(num(i));
    return out;
  }
};

/// Requests that do not change what the preview draws; taken without a word.
const std::set<std::string, std::less<>>& ignored_requests() {
  // clang-format off
  static const std::set<std::string, std::less<>> s = {
      "version", "FrameBegin", "FrameEnd", "WorldEnd", "Display", "DisplayChannel",
      "PixelFilter", "PixelVariance", "ShadingRate", "ShadingInterpolation", "Exposure",
      "Quantize", "Hider", "Attribute", "Orientation", "ReverseOrientation", "Sides",
      "CropWindow", "DepthOfField", "Shutter", "Displacement", "Atmosphere", "Interior",
      "Exterior", "Matte", "Opacity", "GeometricApproximation", "RelativeDetail", "Imager",
      "ColorSamples", "Camera", "DetailRange", "Detail", "Bound", "TextureCoordinates"};
  // clang-format on
  return s;
}

struct CurveSpan;
struct CurveShading;
struct RibbonEdge;

class Scene : public RibWalker::Client {
 public:
  Scene(const PreviewOptions& options, PreviewStats& stats)
      : options_(options), stats_(stats), walker_(*this, walker_options(options)) {}

  /// Reads the RIB file at path, and the archives it reads, into the scene.
  bool read(const std::string& path, std::string& error);
  const Camera& camera() const { return camera_; }
  DrawList& draw() { return draw_; }
  int pixel_samples() const { return pixel_samples_; }

  /// Curves in the current attribute state (from the RIB or a DSO).
  void curves(const std::string& type, const std::string& wrap, const std::vector<int>& nverts,
              const std::vector<Var>& vars, const std::array<float, 16>& basis, int vstep,
              const glm::mat4& ctm, const std::string& where);

 private:
  static RibWalker::Options walker_options(const PreviewOptions& options) {
    RibWalker::Options o;
    o.searchpaths = {{"procedural", options.procedural_path},
                     {"archive", options.archive_path},
                     {"texture", ""}};
    o.max_depth = 64;
    return o;
  }
  bool on_request(const RibRequest& r, const RibPlace& at, std::string& error) override;
  Archive on_archive(const RibArchive& a, const RibRequest& r, const RibPlace& at) override;
  void on_archive_missing(const RibArchive& a, const RibRequest& r, const RibPlace& at) override;
  void on_archive_begin(const RibArchive& a, const RibRequest& r, const RibPlace& at) override;
  void on_archive_end(const RibArchive& a, const RibRequest& r, const RibPlace& at) override;
  /// Inside a motion block only the first request counts: whether r is one
  /// after it, and so skipped.
  bool skipped_in_motion(const RibRequest& r) {
    return motion_ >= 0 && r.name != "MotionEnd" && motion_++ > 0;
  }
  void warn(const std::string& where, const std::string& what) {
    stats_.warnings.push_back(where + ": " + what);
  }
  void unknown(const std::string& where, const std::string& what) {
    if (reported_.insert(what).second) warn(where, what + " (reported once)");
  }
  Attributes& attr() { return attrs_.back(); }
  /// Whether light i is on in the current attribute state.
  bool on(std::size_t i) const {
    const auto& list = attrs_.back().lights_on;
    return i < list.size() && list[i];
  }
  void begin_world();
  // The requests by kind; each false for a request that is not its kind.
  bool camera_request(const RibRequest& r, const std::string& where);
  bool transform_request(const RibRequest& r, const std::string& where);
  bool attribute_request(const RibRequest& r, const std::string& where);
  bool geometry_request(const RibRequest& r, const std::string& where);
  void basis(const RibRequest& r);
  void procedural_request(const RibRequest& r, const std::string& where);
  void polygon(const RibRequest& r, const std::string& where);
  void points_polygons(const RibRequest& r, const std::string& where);
  void light(const RibRequest& r, std::size_t first, const std::string& where);
  void surface(const RibRequest& r);
  bool params(const RibRequest& r, std::size_t first, std::vector<Var>& vars,
              std::vector<std::vector<float>>& store, const std::string& where);
  /// Draws segment seg of curve c as a ribbon.
  void curve_segment(const CurveShading& sh, const CurveSpan& c, int seg);
  /// The ribbon's edges and colour at u on segment seg (cv: the segment's
  /// control points, camera space); false where an edge is not between the
  /// clipping planes.
  bool ribbon_edge(const CurveShading& sh, const CurveSpan& c, int seg, float u,
                   const glm::vec3 cv[4], RibbonEdge& e);
  void polygons(const std::vector<int>& nverts, const std::vector<int>& verts,
                const std::vector<Var>& vars, std::size_t npoints);
  void sphere(float radius, float zmin, float zmax, float thetamax);
  void shade_lights(glm::vec3 P, std::vector<shading::Light>& out) const;
  const Texture* texture(const std::string& name, const std::string& where);
  void procedural(const std::string& dso, const std::string& args, const float bound[6],
                  const std::string& where);
  void procedural2(const RibRequest& r, const std::string& where);
  /// The DSO named as in RIB, loaded once; null (reported) when it cannot be.
  const ri::ProceduralDso* load(const std::string& name, const std::string& where);

  const PreviewOptions& options_;
  PreviewStats& stats_;
  RibWalker walker_;
  std::vector<std::size_t> archive_levels_;  ///< attrs_ size at each DelayedReadArchive read
  Camera camera_;
  int pixel_samples_ = 0;
  bool world_ = false;
  glm::mat4 world_to_camera_{1.0f};
  std::vector<Attributes> attrs_{Attributes{}};
  std::vector<glm::mat4> transforms_;  ///< TransformBegin stack
  std::vector<int> transform_marks_;   ///< transforms_ size at each AttributeBegin
  std::map<std::string, glm::mat4> coordsys_;
  std::vector<LightDef> lights_;
  ri::Declarations declarations_;
  std::set<std::string> reported_;
  int motion_ = -1;  ///< inside MotionBegin: requests seen; only the first is taken
  std::map<std::string, std::unique_ptr<ri::ProceduralDso>> dsos_;
  std::map<std::string, std::unique_ptr<Texture>> textures_;  ///< null: could not be read
  DrawList draw_;
  std::vector<shading::Light> lights_scratch_;  ///< the lights at a point, reused
};

/// Receives what a DSO emits and hands its curves to the scene.
class Capture : public ri::Target {
 public:
  Capture(Scene& scene, const glm::mat4& ctm, std::string where)
      : scene_(scene), ctm_(ctm), where_(std::move(where)) {}

 protected:
  void on_attribute_begin() override { stack_.push_back(basis_); }
  void on_attribute_end() override {
    if (!stack_.empty()) {
      basis_ = stack_.back();
      stack_.pop_back();
    }
  }
  void on_basis(const RtBasis, int, const RtBasis v, int vstep) override {
    for (int i = 0; i < 16; ++i) basis_.m[std::size_t(i)] = v[i / 4][i % 4];
    basis_.step = vstep;
  }
  void on_motion_begin(const RtFloat*, int) override { motion_ = 0; }
  void on_motion_end() override { motion_ = -1; }
  void on_curves(const ri::CurvesCall& c) override {
    if (motion_ >= 0 && motion_++ > 0) return;  // the first motion sample only
    std::vector<Var> vars;
    for (const ri::Param& p : c.params)
      if (p.floats) vars.push_back(Var{p.decl, p.floats, p.count});
    scene_.curves(c.type, c.wrap, std::vector<int>(c.nvertices, c.nvertices + c.ncurves), vars,
                  basis_.m, basis_.step, ctm_, where_);
  }

 private:
  struct Basis {
    std::array<float, 16> m{-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0};
    int step = 3;
  };
  Scene& scene_;
  glm::mat4 ctm_;
  std::string where_;
  Basis basis_;
  std::vector<Basis> stack_;
  int motion_ = -1;
};

bool Scene::read(const std::string& path, std::string& error) {
  const bool ok = walker_.walk(path, error);
  stats_.requests = walker_.requests();
  return ok;
}

void Scene::begin_world() {
  world_ = true;
  if (options_.width > 0 && options_.height > 0) {
    camera_.width = options_.width;
    camera_.height = options_.height;
  }
  world_to_camera_ = attr().ctm;
  coordsys_["world"] = world_to_camera_;
  camera_.finish();
}

bool Scene::params(const RibRequest& r, std::size_t first, std::vector<Var>& vars,
                   std::vector<std::vector<float>>& store, const std::string& where) {
  store.reserve(store.size() + r.args.size());
  for (std::size_t i = first; i + 1 < r.args.size(); i += 2) {
    if (r.args[i].kind != RibValue::Kind::kString) {
      warn(where, r.name + ": expected a parameter name, request skipped");
      return false;
    }
    Var v;
    std::string why;
    if (!declarations_.resolve(r.args[i].text, v.decl, why)) {
      warn(where, r.name + ": " + why + ", parameter skipped");
      continue;
    }
    const RibValue& val = r.args[i + 1];
    if (val.kind != RibValue::Kind::kNumber && val.kind != RibValue::Kind::kNumberArray) continue;
    store.push_back(numbers_of(val));
    v.f = store.back().data();
    v.n = store.back().size();
    vars.push_back(v);
  }
  return true;
}

void Scene::surface(const RibRequest& r) {
  if (r.args.empty() || r.args[0].kind != RibValue::Kind::kString) return;
  Attributes& a = attr();
  a.surface = r.args[0].text;
  a.feather = shading::Params{};
  a.skin = shading::SkinParams{};
  if (a.surface == "plastic") a.skin.Kd = 0.5f;
  for (std::size_t i = 1; i + 1 < r.args.size(); i += 2) {
    if (r.args[i].kind != RibValue::Kind::kString) continue;
    const RibValue& val = r.args[i + 1];
    if (a.surface == shading::kFeatherShader &&
        bare_token_name(r.args[i].text) == shading::kTextureParam) {
      a.texturename = val.kind == RibValue::Kind::kString ? val.text
                      : val.kind == RibValue::Kind::kStringArray && !val.strings.empty()
                          ? val.strings[0]
                          : std::string();
      continue;
    }
    const std::vector<float> x = numbers_of(r.args[i + 1]);
    if (x.empty()) continue;
    if (a.surface == shading::kFeatherShader)
      shading::set_param(a.feather, r.args[i].text, x.data(), x.size());
    const std::string_view name = bare_token_name(r.args[i].text);
    if (name == "Ka") a.skin.Ka = x[0];
    if (name == "Kd") a.skin.Kd = x[0];
  }
}

void Scene::light(const RibRequest& r, std::size_t first, const std::string& where) {
  const std::string& name = r.args[0].text;
  LightDef l;
  if (name == "ambientlight")
    l.kind = LightDef::kAmbient;
  else if (name == "distantlight" || name == "shadowdistant")
    l.kind = LightDef::kDistant;
  else if (name == "pointlight" || name == "shadowpoint")
    l.kind = LightDef::kPoint;
  else if (name == "spotlight" || name == "shadowspot")
    l.kind = LightDef::kSpot;
  else {
    unknown(where, "light shader \"" + name + "\" is not one the preview knows; it gives no light");
    return;
  }
  if (first == 2) l.handle = r.args[1].text;  // a number as written, or a string
  float intensity = 1.0f;
  glm::vec3 lightcolor(1.0f), from(0.0f), to(0.0f, 0.0f, 1.0f);
  float cone = glm::radians(30.0f), delta = glm::radians(5.0f);
  for (std::size_t i = first; i + 1 < r.args.size(); i += 2) {
    if (r.args[i].kind != RibValue::Kind::kString) continue;
    const std::string_view p = bare_token_name(r.args[i].text);
    const std::vector<float> x = numbers_of(r.args[i + 1]);
    if (x.empty()) continue;
    if (p == "intensity")
      intensity = x[0];
    else if (p == "lightcolor" && x.size() >= 3)
      lightcolor = {x[0], x[1], x[2]};
    else if (p == "from" && x.size() >= 3)
      from = {x[0], x[1], x[2]};
    else if (p == "to" && x.size() >= 3)
      to = {x[0], x[1], x[2]};
    else if (p == "coneangle")
      cone = x[0];
    else if (p == "conedeltaangle")
      delta = x[0];
    else if (p == "beamdistribution")
      l.beam = x[0];
  }
  const glm::mat4& m = attr().ctm;
  l.color = intensity * lightcolor;
  l.from = glm::vec3(m * glm::vec4(from, 1.0f));
  const glm::vec3 axis = glm::vec3(m * glm::vec4(to, 1.0f)) - l.from;
  l.axis = glm::length(axis) > 0.0f ? glm::normalize(axis) : glm::vec3(0, 0, 1);
  l.cos_outer = std::cos(cone);
  l.cos_inner = std::cos(std::max(0.0f, cone - delta));
  lights_.push_back(l);
  attr().lights_on.resize(lights_.size(), 0);
  attr().lights_on.back() = 1;
}

void Scene::shade_lights(glm::vec3 P, std::vector<shading::Light>& out) const {
  out.clear();
  for (std::size_t i = 0; i < lights_.size(); ++i) {
    const LightDef& l = lights_[i];
    if (!on(i) || l.kind == LightDef::kAmbient) continue;
    shading::Light s;
    if (l.kind == LightDef::kDistant) {
      s.L = -l.axis;
      s.Cl = l.color;
    } else {
      const glm::vec3 d = l.from - P;
      const float d2 = glm::dot(d, d);
      if (!(d2 > 0.0f)) continue;
      s.L = d / std::sqrt(d2);
      s.Cl = l.color / d2;
      if (l.kind == LightDef::kSpot) {
        const float c = glm::dot(-s.L, l.axis);
        if (c <= 0.0f) continue;
        s.Cl *= std::pow(c, l.beam) * shading::smoothstep(l.cos_outer, l.cos_inner, c);
      }
    }
    out.push_back(s);
  }
}

// Evaluation of curve values.

void basis_weights(const std::array<float, 16>& M, float t, float w[4], float dw[4]) {
  const float T[4] = {t * t * t, t * t, t, 1.0f};
  const float D[4] = {3 * t * t, 2 * t, 1.0f, 0.0f};
  for (int k = 0; k < 4; ++k) {
    w[k] = dw[k] = 0.0f;
    for (int i = 0; i < 4; ++i) {
      w[k] += T[i] * M[std::size_t(i * 4 + k)];
      dw[k] += D[i] * M[std::size_t(i * 4 + k)];
    }
  }
}

/// One curve of a Curves request: where its values start, and its counts.
struct CurveSpan {
  std::size_t index = 0;  ///< which curve (its uniform values)
  bool cubic = false;
  int vstep = 3;
  int nv = 0;                          ///< vertices
  int nseg = 0;                        ///< segments
  int nvary = 0;                       ///< varying values
  std::size_t vbase = 0, varbase = 0;  ///< its first vertex and varying value
};

/// A value of v (comps floats) on curve c at segment seg and local u, w the
/// cubic basis weights at u.
void curve_value(const Var& v, const CurveSpan& c, int seg, float u, const float* w, int comps,
                 float* out) {
  const float* f = v.f;
  const std::size_t n = std::size_t(comps);
  switch (v.decl.cls) {
    case StorageClass::kConstant:
      for (int k = 0; k < comps; ++k) out[k] = f[k];
      break;
    case StorageClass::kUniform:
      for (std::size_t k = 0; k < n; ++k) out[k] = f[c.index * n + k];
      break;
    case StorageClass::kVertex:
    case StorageClass::kFaceVertex:
      for (std::size_t k = 0; k < n; ++k) {
        out[k] = 0.0f;
        const int nk = c.cubic ? 4 : 2;
        for (int j = 0; j < nk; ++j) {
          const int idx = ((c.cubic ? seg * c.vstep : seg) + j) % c.nv;
          const float wj = c.cubic ? w[j] : (j == 0 ? 1.0f - u : u);
          out[k] += wj * f[(c.vbase + std::size_t(idx)) * n + k];
        }
      }
      break;
    default: {  // varying, facevarying: linear between segment ends
      const std::size_t i0 = c.varbase + std::size_t(seg % c.nvary);
      const std::size_t i1 = c.varbase + std::size_t((seg + 1) % c.nvary);
      for (std::size_t k = 0; k < n; ++k) out[k] = (1.0f - u) * f[i0 * n + k] + u * f[i1 * n + k];
    }
  }
}

/// What a Curves request draws with: its values that the preview uses, and
/// the attribute state they are drawn in.
struct CurveShading {
  const Var* P = nullptr;
  const Var *width = nullptr, *N = nullptr, *Cs = nullptr, *Nskin = nullptr;
  const Var *S = nullptr, *Tp = nullptr;  ///< texture coordinates across and along
  float constant_width = 1.0f;
  const Texture* texture = nullptr;
  const std::array<float, 16>* basis = nullptr;
  glm::mat4 ctm{1.0f};
  glm::mat3 normal_matrix{1.0f};
  float scale = 1.0f;  ///< of lengths, object to camera
  const Attributes* attributes = nullptr;
  glm::vec3 ambient{0.0f};
};

/// A ribbon's cross-section at one point of a curve: its two edges (camera
/// space) and its shaded colour.
struct RibbonEdge {
  glm::vec3 A, B, color;
};

void Scene::curves(const std::string& type, const std::string& wrap, const std::vector<int>& nverts,
                   const std::vector<Var>& vars, const std::array<float, 16>& basis, int vstep,
                   const glm::mat4& ctm, const std::string& where) {
  const ri::CurveSizes sizes =
      ri::curve_sizes(type, wrap, int(nverts.size()), nverts.data(), vstep);
  if (!sizes.valid) {
    warn(where, "Curves: " + sizes.why + ", skipped");
    return;
  }
  CurveShading sh;
  sh.P = find_var(vars, "P");
  if (!sh.P || sh.P->decl.type != ValueType::kPoint || sh.P->n < sizes.vertex * 3) {
    warn(where, "Curves without a vertex point P, skipped");
    return;
  }
  auto usable = [&](const char* name, int comps) -> const Var* {
    const Var* v = find_var(vars, name);
    if (!v || ri::components(v->decl.type) * v->decl.array != comps) return nullptr;
    return v->n >= sizes.of(v->decl.cls) * std::size_t(comps) ? v : nullptr;
  };
  sh.width = usable("width", 1);
  const Var* cwidth = usable("constantwidth", 1);
  sh.constant_width = cwidth ? cwidth->f[0] : 1.0f;
  sh.N = usable("N", 3);
  sh.Cs = usable("Cs", 3);
  sh.Nskin = usable(shading::kSkinNormal, 3);
  sh.S = usable(shading::kBarbParam, 1);
  sh.Tp = usable(shading::kRachisParam, 1);
  sh.attributes = &attr();
  const std::string& texturename = sh.attributes->texturename;
  sh.texture = texturename.empty() ? nullptr : texture(texturename, where);
  sh.basis = &basis;
  sh.ctm = ctm;
  const glm::mat3 m3(ctm);
  sh.normal_matrix = glm::transpose(glm::inverse(m3));
  sh.scale = std::cbrt(std::fabs(glm::determinant(m3)));
  for (std::size_t i = 0; i < lights_.size(); ++i)
    if (on(i) && lights_[i].kind == LightDef::kAmbient) sh.ambient += lights_[i].color;

  const bool periodic = wrap == "periodic";
  CurveSpan c;
  c.cubic = type == "cubic";
  c.vstep = vstep;
  for (std::size_t i = 0; i < nverts.size(); ++i) {
    c.index = i;
    c.nv = nverts[i];
    c.nseg =
        c.cubic ? (periodic ? c.nv / vstep : (c.nv - 4) / vstep + 1) : (periodic ? c.nv : c.nv - 1);
    c.nvary = c.cubic ? (periodic ? c.nseg : c.nseg + 1) : c.nv;
    for (int seg = 0; seg < c.nseg; ++seg) curve_segment(sh, c, seg);
    draw_.end_group();
    ++stats_.curves;
    c.vbase += std::size_t(c.nv);
    c.varbase += std::size_t(c.nvary);
  }
}

void Scene::curve_segment(const CurveShading& sh, const CurveSpan& c, int seg) {
  // Subdivisions from the projected length of the segment's control polygon.
  const int nk = c.cubic ? 4 : 2;
  glm::vec3 cv[4];
  float len = 0.0f;
  bool behind = false;
  for (int k = 0; k < nk; ++k) {
    const int idx = ((c.cubic ? seg * c.vstep : seg) + k) % c.nv;
    const float* p = &sh.P->f[(c.vbase + std::size_t(idx)) * 3];
    cv[k] = glm::vec3(sh.ctm * glm::vec4(p[0], p[1], p[2], 1.0f));
    if (cv[k].z <= camera_.near) behind = true;
  }
  if (!behind)
    for (int k = 1; k < nk; ++k)
      len += glm::length(glm::vec2(camera_.to_raster(cv[k])) -
                         glm::vec2(camera_.to_raster(cv[k - 1])));
  const int steps = behind ? 8 : std::clamp(int(std::ceil(len / 3.0f)), 1, c.cubic ? 32 : 1);
  std::uint32_t prev_a = 0, prev_b = 0;
  bool have_prev = false;
  for (int s = 0; s <= steps; ++s) {
    RibbonEdge e;
    if (!ribbon_edge(sh, c, seg, float(s) / float(steps), cv, e)) {
      have_prev = false;
      continue;
    }
    const glm::vec3 ra = camera_.to_raster(e.A), rb = camera_.to_raster(e.B);
    const glm::vec3& col = e.color;
    const std::uint32_t ia = draw_.add_vertex({ra.x, ra.y, 1.0f / e.A.z, col.r, col.g, col.b});
    const std::uint32_t ib = draw_.add_vertex({rb.x, rb.y, 1.0f / e.B.z, col.r, col.g, col.b});
    if (have_prev) {
      draw_.add_triangle(prev_a, prev_b, ib);
      draw_.add_triangle(prev_a, ib, ia);
    }
    prev_a = ia;
    prev_b = ib;
    have_prev = true;
  }
}

bool Scene::ribbon_edge(const CurveShading& sh, const CurveSpan& c, int seg, float u,
                        const glm::vec3 cv[4], RibbonEdge& e) {
  float w[4], dw[4];
  glm::vec3 Pc, Tc;
  if (c.cubic) {
    basis_weights(*sh.basis, u, w, dw);
    Pc = w[0] * cv[0] + w[1] * cv[1] + w[2] * cv[2] + w[3] * cv[3];
    Tc = dw[0] * cv[0] + dw[1] * cv[1] + dw[2] * cv[2] + dw[3] * cv[3];
  } else {
    Pc = (1.0f - u) * cv[0] + u * cv[1];
    Tc = cv[1] - cv[0];
  }
  auto vec3 = [&](const Var* v) {
    float x[3];
    curve_value(*v, c, seg, u, w, 3, x);
    return glm::vec3(x[0], x[1], x[2]);
  };
  float wid = sh.constant_width;
  if (sh.width) curve_value(*sh.width, c, seg, u, w, 1, &wid);
  wid *= sh.scale;
  const Attributes& a = *sh.attributes;
  glm::vec3 Nc(0.0f), Ns(0.0f), col = a.color;
  if (sh.N) Nc = sh.normal_matrix * vec3(sh.N);
  if (sh.Nskin) Ns = sh.normal_matrix * vec3(sh.Nskin);
  if (sh.Cs) col = vec3(sh.Cs);
  if (sh.texture) {
    float st[2] = {0.0f, 0.0f};
    if (sh.S) curve_value(*sh.S, c, seg, u, w, 1, &st[0]);
    if (sh.Tp) curve_value(*sh.Tp, c, seg, u, w, 1, &st[1]);
    col *= sh.texture->lookup(st[0], st[1]);
  }
  const float tl = glm::length(Tc);
  const glm::vec3 T = tl > 0.0f ? Tc / tl : glm::vec3(0, 1, 0);
  glm::vec3 side = sh.N ? glm::cross(T, Nc) : glm::vec3(0.0f);
  if (!(glm::length(side) > 1e-12f)) {
    side = glm::cross(T, Pc);  // camera-facing
    Nc = glm::cross(side, T);
  }
  const float sl = glm::length(side);
  side = sl > 0.0f ? side / sl : glm::vec3(1, 0, 0);
  e.A = Pc - side * (0.5f * wid);
  e.B = Pc + side * (0.5f * wid);
  if (!(e.A.z > camera_.near && e.B.z > camera_.near && e.A.z < camera_.far && e.B.z < camera_.far))
    return false;
  shading::CurvePoint x;
  x.T = T;
  x.N = Nc;
  x.Nskin = Ns;
  x.V = -glm::normalize(Pc);
  x.Cs = col;
  x.v = (float(seg) + u) / float(c.nseg);
  shade_lights(Pc, lights_scratch_);
  e.color =
      shading::shade(a.feather, x, lights_scratch_.data(), lights_scratch_.size(), sh.ambient);
  return true;
}

void Scene::polygons(const std::vector<int>& nverts, const std::vector<int>& verts,
                     const std::vector<Var>& vars, std::size_t npoints) {
  const Var* P = find_var(vars, "P");
  if (!P || P->n < npoints * 3) return;
  const Var* N = find_var(vars, "N");
  const Var* Cs = find_var(vars, "Cs");
  const Attributes& a = attr();
  const glm::mat4& m = a.ctm;
  const glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(m)));
  glm::vec3 ambient(0.0f);
  for (std::size_t i = 0; i < lights_.size(); ++i)
    if (on(i) && lights_[i].kind == LightDef::kAmbient) ambient += lights_[i].color;
  std::vector<shading::Light> lights;
  auto at3 = [](const Var* v, std::size_t k) {
    return glm::vec3(v->f[3 * k], v->f[3 * k + 1], v->f[3 * k + 2]);
  };
  std::size_t fv = 0;
  for (std::size_t f = 0; f < nverts.size(); ++f) {
    const std::size_t n = std::size_t(nverts[f]);
    if (fv + n > verts.size()) break;
    std::vector<glm::vec3> pc(n);
    bool ok = true;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t pi = std::size_t(verts[fv + k]);
      if (pi >= npoints)
        ok = false;
      else
        pc[k] = glm::vec3(m * glm::vec4(at3(P, pi), 1.0f));
      if (ok && !(pc[k].z > camera_.near)) ok = false;
    }
    if (ok && n >= 3) {
      glm::vec3 fn(0.0f);
      for (std::size_t k = 0; k < n; ++k) fn += glm::cross(pc[k], pc[(k + 1) % n]);
      std::vector<std::uint32_t> ids(n);
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t pi = std::size_t(verts[fv + k]);
        glm::vec3 nrm = fn;
        if (N) {
          const auto cls = N->decl.cls;
          const bool per_fv = cls == StorageClass::kFaceVarying || cls == StorageClass::kFaceVertex;
          const bool per_face = cls == StorageClass::kUniform;
          const std::size_t idx = per_fv                           ? fv + k
                                  : per_face                       ? f
                                  : cls == StorageClass::kConstant ? 0
                                                                   : pi;
          if (3 * idx + 2 < N->n) nrm = nm * at3(N, idx);
        }
        glm::vec3 col = a.color;
        if (Cs) {
          const auto cls = Cs->decl.cls;
          const std::size_t idx =
              cls == StorageClass::kFaceVarying || cls == StorageClass::kFaceVertex ? fv + k
              : cls == StorageClass::kUniform                                       ? f
              : cls == StorageClass::kConstant                                      ? 0
                                                                                    : pi;
          if (3 * idx + 2 < Cs->n) col = at3(Cs, idx);
        }
        glm::vec3 c = col;  // Surface "constant": Ci = Cs, unlit
        if (options_.skin_check) {
          c = glm::vec3(0.0f, 0.0f, 1.0f);
        } else if (a.surface != "constant") {
          shade_lights(pc[k], lights);
          c = shading::shade_skin(a.skin, col, nrm, -glm::normalize(pc[k]), lights.data(),
                                  lights.size(), ambient);
        }
        const glm::vec3 r = camera_.to_raster(pc[k]);
        ids[k] = draw_.add_vertex({r.x, r.y, 1.0f / pc[k].z, c.r, c.g, c.b});
      }
      for (std::size_t k = 1; k + 1 < n; ++k)
        draw_.add_triangle(ids[0], ids[k], ids[k + 1], /*skin=*/true);
      draw_.end_group();
    }
    fv += n;
  }
}

void Scene::sphere(float radius, float zmin, float zmax, float thetamax) {
  const int nu = 64, nvv = 32;
  const float pmin = std::asin(std::clamp(zmin / radius, -1.0f, 1.0f));
  const float pmax = std::asin(std::clamp(zmax / radius, -1.0f, 1.0f));
  std::vector<float> pts;
  for (int j = 0; j <= nvv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const float th = glm::radians(thetamax) * float(i) / float(nu);
      const float ph = pmin + (pmax - pmin) * float(j) / float(nvv);
      const glm::vec3 p(radius * std::cos(ph) * std::cos(th), radius * std::cos(ph) * std::sin(th),
                        radius * std::sin(ph));
      pts.insert(pts.end(), {p.x, p.y, p.z});
    }
  std::vector<int> nverts, verts;
  for (int j = 0; j < nvv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * (nu + 1) + i;
      nverts.push_back(4);
      verts.insert(verts.end(), {a, a + 1, a + nu + 2, a + nu + 1});
    }
  std::vector<Var> vars;
  ri::Declaration dp{StorageClass::kVertex, ValueType::kPoint, 1, "P"};
  ri::Declaration dn{StorageClass::kVertex, ValueType::kNormal, 1, "N"};
  vars.push_back(Var{dp, pts.data(), pts.size()});
  vars.push_back(Var{dn, pts.data(), pts.size()});  // a sphere's normal is its point
  polygons(nverts, verts, vars, pts.size() / 3);
}

RibWalker::Client::Archive Scene::on_archive(const RibArchive& a, const RibRequest& r,
                                             const RibPlace&) {
  if (skipped_in_motion(r)) return Archive::kSkip;
  if (a.delayed && !camera_.visible(attr().ctm, a.bound.data())) {
    ++stats_.archives_culled;
    return Archive::kSkip;
  }
  return Archive::kFollow;
}

void Scene::on_archive_missing(const RibArchive& a, const RibRequest& r, const RibPlace& at) {
  warn(at.where(r.line), "archive \"" + a.name + "\" not found, skipped");
}

void Scene::on_archive_begin(const RibArchive& a, const RibRequest&, const RibPlace&) {
  ++stats_.archives_opened;
  stats_.opened.push_back(a.path);
  // A DelayedReadArchive is read inside an attribute block of its own.
  if (!a.delayed) return;
  archive_levels_.push_back(attrs_.size());
  attrs_.push_back(attr());
  transform_marks_.push_back(int(transforms_.size()));
}

void Scene::on_archive_end(const RibArchive& a, const RibRequest&, const RibPlace&) {
  if (!a.delayed) return;
  attrs_.resize(archive_levels_.back());
  archive_levels_.pop_back();
  transforms_.resize(std::size_t(transform_marks_.back()));
  transform_marks_.pop_back();
}

const Texture* Scene::texture(const std::string& name, const std::string& where) {
  auto it = textures_.find(name);
  if (it != textures_.end()) return it->second.get();
  // The name as given, on the texture search path; a renderer's own format
  // (.tex, .tdl, .tx) is looked for as the OpenEXR image it was made from.
  std::vector<std::string> names{name};
  const std::size_t dot = name.rfind('.');
  if (dot != std::string::npos && name.find('/', dot) == std::string::npos)
    names.push_back(name.substr(0, dot) + ".exr");
  auto t = std::make_unique<Texture>();
  bool ok = false;
  for (const std::string& n : names) {
    std::vector<std::string> paths{n};
    if (!n.empty() && n[0] != '/') {
      std::size_t start = 0;
      const std::string& texture_path = walker_.searchpath("texture");
      while (start < texture_path.size()) {
        std::size_t end = texture_path.find(':', start);
        if (end == std::string::npos) end = texture_path.size();
        if (end > start) paths.push_back(texture_path.substr(start, end - start) + "/" + n);
        start = end + 1;
      }
    }
    for (const std::string& p : paths)
      if (!ok && is_file(p)) ok = load_exr(p, *t);
  }
  if (!ok) {
    unknown(where, "texture \"" + name +
                       "\" is not an OpenEXR image the preview can find; drawn without it");
    t.reset();
  }
  return textures_.emplace(name, std::move(t)).first->second.get();
}

const ri::ProceduralDso* Scene::load(const std::string& name, const std::string& where) {
  const std::string& searchpath = walker_.searchpath("procedural");
  const std::string path = ri::find_procedural(name, searchpath);
  if (path.empty()) {
    unknown(where, "procedural \"" + name + "\" not found on the search path \"" + searchpath +
                       "\", nothing drawn for it");
    return nullptr;
  }
  auto it = dsos_.find(path);
  if (it == dsos_.end()) {
    auto dso = std::make_unique<ri::ProceduralDso>();
    if (!dso->open(path)) {
      warn(where, dso->error());
      dso.reset();
    }
    it = dsos_.emplace(path, std::move(dso)).first;
  }
  return it->second.get();
}

void Scene::procedural(const std::string& name, const std::string& args, const float bound[6],
                       const std::string& where) {
  const glm::mat4 ctm = attr().ctm;
  if (!camera_.visible(ctm, bound)) {
    ++stats_.procedurals_culled;
    return;
  }
  const ri::ProceduralDso* loaded = load(name, where);
  if (loaded && !loaded->has_classic()) {
    unknown(where, "\"" + name + "\" has no ConvertParameters, Subdivide and Free, nothing drawn "
                   "for it");
    loaded = nullptr;
  }
  if (!loaded) {
    ++stats_.procedurals_failed;
    return;
  }
  const ri::ProceduralDso& dso = *loaded;
  Capture capture(*this, ctm, where);
  {
    ri::TargetScope scope(capture);
    RtPointer data = dso.convert(args.c_str());
    if (!data) {
      ++stats_.procedurals_failed;
      warn(where, "\"" + name + "\" refused its data; nothing drawn for it");
      return;
    }
    dso.subdivide(data, camera_.detail(ctm, bound));
    dso.free(data);
  }
  ++stats_.procedurals;
  for (const std::string& e : capture.errors()) warn(where, "\"" + name + "\": " + e);
}

void Scene::procedural2(const RibRequest& r, const std::string& where) {
  Procedural2Request p;
  std::string why;
  if (!parse_procedural2(r, p, why)) {
    unknown(where, why + ", skipped");
    return;
  }
  const glm::mat4 ctm = attr().ctm;
  // A "SimpleBound" box culls before the DSO is loaded, as a renderer does.
  if (p.has_box && p.bound == "SimpleBound" && !camera_.visible(ctm, p.box)) {
    ++stats_.procedurals_culled;
    return;
  }
  const ri::ProceduralDso* dso = load(p.dsoname, where);
  if (dso && !dso->has_procedural2()) {
    unknown(where, "\"" + p.dsoname + "\" has no Subdivide2, nothing drawn for it");
    dso = nullptr;
  }
  float box[6];
  if (dso && !procedural2_box(p, *dso, box, why)) {
    unknown(where, why + ", nothing drawn for it");
    dso = nullptr;
  }
  if (!dso) {
    ++stats_.procedurals_failed;
    return;
  }
  if (!camera_.visible(ctm, box)) {
    ++stats_.procedurals_culled;
    return;
  }
  Capture capture(*this, ctm, where);
  {
    ri::TargetScope scope(capture);
    dso->subdivide2(camera_.detail(ctm, box), p.params.size(), p.params.tokens(),
                    p.params.values());
  }
  if (capture.calls() == 0) {
    ++stats_.procedurals_failed;
    warn(where, "\"" + p.dsoname + "\" drew nothing (a bad payload?)");
    return;
  }
  ++stats_.procedurals;
  for (const std::string& e : capture.errors()) warn(where, "\"" + p.dsoname + "\": " + e);
}

bool Scene::on_request(const RibRequest& r, const RibPlace& place, std::string&) {
  const std::string where = place.where(r.line);
  const std::string& n = r.name;
  if (skipped_in_motion(r)) return true;
  if (n == "MotionBegin")
    motion_ = 0;
  else if (n == "MotionEnd")
    motion_ = -1;
  else if (n == "Option") {
    // Option "searchpath" is the walker's; the others change nothing drawn.
  } else if (!camera_request(r, where) && !transform_request(r, where) &&
             !attribute_request(r, where) && !geometry_request(r, where) &&
             ignored_requests().count(n) == 0) {
    unknown(where, n + " is not supported by the preview, skipped");
  }
  return true;
}

bool Scene::camera_request(const RibRequest& r, const std::string& where) {
  const Args a{r.args};
  const std::string& n = r.name;
  if (n == "Format") {
    camera_.width = std::max(1, int(a.num(0, 640)));
    camera_.height = std::max(1, int(a.num(1, 480)));
    camera_.pixel_aspect = a.num(2, 1.0f) > 0 ? a.num(2, 1.0f) : 1.0f;
  } else if (n == "PixelSamples") {
    pixel_samples_ = std::max(1, int(a.num(0, 1) * a.num(1, 1) + 0.5f));
  } else if (n == "ScreenWindow") {
    const std::vector<float> s = a.numbers(4);
    if (s.size() == 4) {
      camera_.screen = {s[0], s[1], s[2], s[3]};
      camera_.screen_given = true;
    }
  } else if (n == "Projection") {
    const std::string kind = a.str(0);
    camera_.perspective = kind == "perspective";
    attr().ctm = glm::mat4(1.0f);  // RISpec: what follows is the camera transform
    if (kind != "perspective" && kind != "orthographic")
      unknown(where, "Projection \"" + kind + "\" is not supported; orthographic used");
    for (std::size_t i = 1; i + 1 < a.size(); i += 2)
      if (bare_token_name(a.str(i)) == "fov" && !a.arr(i + 1).empty())
        camera_.fov = a.arr(i + 1)[0];
  } else if (n == "Clipping") {
    camera_.near = std::max(1e-6f, a.num(0, 1e-4f));
    camera_.far = a.num(1, 1e30f);
  } else if (n == "WorldBegin") {
    begin_world();
  } else {
    return false;
  }
  return true;
}

bool Scene::transform_request(const RibRequest& r, const std::string& where) {
  const Args a{r.args};
  const std::string& n = r.name;
  if (n == "Identity") {
    attr().ctm = world_ ? world_to_camera_ : glm::mat4(1.0f);
  } else if (n == "Transform" || n == "ConcatTransform") {
    const std::vector<float> m = a.arr(0);
    if (m.size() != 16) {
      warn(where, n + ": expected 16 numbers, skipped");
      return true;
    }
    const glm::mat4 t = glm::make_mat4(m.data());
    if (n == "ConcatTransform")
      attr().ctm = attr().ctm * t;
    else
      attr().ctm = (world_ ? world_to_camera_ : glm::mat4(1.0f)) * t;
  } else if (n == "Translate") {
    attr().ctm = glm::translate(attr().ctm, glm::vec3(a.num(0), a.num(1), a.num(2)));
  } else if (n == "Scale") {
    attr().ctm = glm::scale(attr().ctm, glm::vec3(a.num(0, 1), a.num(1, 1), a.num(2, 1)));
  } else if (n == "Rotate") {
    const glm::vec3 axis(a.num(1), a.num(2), a.num(3));
    if (glm::length(axis) > 0) attr().ctm = glm::rotate(attr().ctm, glm::radians(a.num(0)), axis);
  } else if (n == "CoordinateSystem") {
    coordsys_[a.str(0)] = attr().ctm;
  } else if (n == "CoordSysTransform") {
    const std::string s = a.str(0);
    if (s == "camera")
      attr().ctm = glm::mat4(1.0f);
    else if (coordsys_.count(s))
      attr().ctm = coordsys_[s];
    else
      unknown(where, "CoordSysTransform \"" + s + "\": unknown coordinate system");
  } else if (n == "TransformBegin") {
    transforms_.push_back(attr().ctm);
  } else if (n == "TransformEnd") {
    if (!transforms_.empty()) {
      attr().ctm = transforms_.back();
      transforms_.pop_back();
    }
  } else {
    return false;
  }
  return true;
}

bool Scene::attribute_request(const RibRequest& r, const std::string& where) {
  const Args a{r.args};
  const std::string& n = r.name;
  if (n == "AttributeBegin") {
    attrs_.push_back(attr());
    transform_marks_.push_back(int(transforms_.size()));
  } else if (n == "AttributeEnd") {
    if (attrs_.size() > 1) {
      attrs_.pop_back();
      transforms_.resize(std::size_t(transform_marks_.back()));
      transform_marks_.pop_back();
    } else {
      warn(where, "AttributeEnd without AttributeBegin, skipped");
    }
  } else if (n == "Color") {
    const std::vector<float> c = a.numbers(3);
    if (c.size() >= 3) attr().color = {c[0], c[1], c[2]};
  } else if (n == "Surface") {
    surface(r);
  } else if (n == "Declare") {
    std::string why;
    if (!declarations_.declare(a.str(0), a.str(1), why)) warn(where, why);
  } else if (n == "LightSource" || n == "AreaLightSource") {
    // The handle (a number or a string) is there when the count is even.
    if (!r.args.empty() && r.args[0].kind == RibValue::Kind::kString)
      light(r, r.args.size() % 2 == 0 ? 2 : 1, where);
  } else if (n == "Illuminate") {
    const std::string h = r.args.empty() ? std::string() : r.args[0].text;
    std::vector<char>& list = attr().lights_on;
    list.resize(lights_.size(), 0);
    for (std::size_t i = 0; i < lights_.size(); ++i)
      if (lights_[i].handle == h) list[i] = a.num(1, 1.0f) != 0.0f;
  } else if (n == "Basis") {
    basis(r);
  } else {
    return false;
  }
  return true;
}

void Scene::basis(const RibRequest& r) {
  // Basis "name" step "name" step, or matrices; the v basis is what curves use.
  static const std::map<std::string, std::array<float, 16>> named = {
      {"bezier", {-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0}},
      {"b-spline",
       {-1.f / 6, 3.f / 6, -3.f / 6, 1.f / 6, 3.f / 6, -6.f / 6, 3.f / 6, 0, -3.f / 6, 0, 3.f / 6,
        0, 1.f / 6, 4.f / 6, 1.f / 6, 0}},
      {"catmull-rom",
       {-0.5f, 1.5f, -1.5f, 0.5f, 1, -2.5f, 2, -0.5f, -0.5f, 0, 0.5f, 0, 0, 1, 0, 0}},
      {"hermite", {2, 1, -2, 1, -3, -2, 3, -1, 0, 1, 0, 0, 1, 0, 0, 0}},
      {"power", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}};
  const auto& a = r.args;
  if (a.size() < 4) return;
  if (a[2].kind == RibValue::Kind::kString && named.count(a[2].text))
    attr().basis = named.at(a[2].text);
  else if (a[2].kind == RibValue::Kind::kNumberArray && a[2].numbers.size() == 16)
    for (int i = 0; i < 16; ++i) attr().basis[std::size_t(i)] = float(a[2].numbers[std::size_t(i)]);
  attr().vstep = std::max(1, int(Args{a}.num(3, 3)));
}

bool Scene::geometry_request(const RibRequest& r, const std::string& where) {
  const Args a{r.args};
  const std::string& n = r.name;
  if (n == "ReadArchive") {
    // The walker follows those that name a file.
    warn(where, "archive \"\" not found, skipped");
  } else if (n == "Procedural2") {
    procedural2(r, where);
  } else if (n == "Procedural") {
    procedural_request(r, where);
  } else if (n == "Curves") {
    if (r.args.size() < 3 || r.args[1].kind != RibValue::Kind::kNumberArray) {
      warn(where, "Curves: malformed, skipped");
      return true;
    }
    std::vector<int> nv;
    for (double d : r.args[1].numbers) nv.push_back(int(d));
    std::vector<Var> vars;
    std::vector<std::vector<float>> store;
    if (!params(r, 3, vars, store, where)) return true;
    const Attributes at = attr();
    curves(a.str(0), a.str(2), nv, vars, at.basis, at.vstep, at.ctm, where);
  } else if (n == "Polygon") {
    polygon(r, where);
  } else if (n == "PointsPolygons" || n == "SubdivisionMesh") {
    points_polygons(r, where);
  } else if (n == "Sphere") {
    const std::vector<float> s = a.numbers(4);
    if (s.size() >= 4 && s[0] > 0) sphere(s[0], s[1], s[2], s[3]);
  } else {
    return false;
  }
  return true;
}

void Scene::procedural_request(const RibRequest& r, const std::string& where) {
  const Args a{r.args};
  const std::string kind = a.str(0);
  const std::vector<float> b = a.arr(2);
  if (r.args.size() < 3 || r.args[1].kind != RibValue::Kind::kStringArray || b.size() != 6) {
    warn(where, "Procedural: expected a name, [strings] and a bound of 6 numbers, skipped");
    return;
  }
  const auto& s = r.args[1].strings;
  if (kind == "DelayedReadArchive")
    // The walker follows those with a file and a bound, and nothing else.
    warn(where, "Procedural: expected a name, [strings] and a bound of 6 numbers, skipped");
  else if (kind == "DynamicLoad" && s.size() >= 2)
    procedural(s[0], s[1], b.data(), where);
  else
    unknown(where, "Procedural \"" + kind + "\" is not supported by the preview, skipped");
}

void Scene::polygon(const RibRequest& r, const std::string& where) {
  std::vector<Var> vars;
  std::vector<std::vector<float>> store;
  if (!params(r, 0, vars, store, where)) return;
  const Var* P = find_var(vars, "P");
  if (!P) return;
  const int np = int(P->n / 3);
  std::vector<int> verts(static_cast<std::size_t>(np));
  for (int i = 0; i < np; ++i) verts[std::size_t(i)] = i;
  // Polygon's varying values are per vertex, as PointsPolygons' are.
  polygons({np}, verts, vars, std::size_t(np));
}

void Scene::points_polygons(const RibRequest& r, const std::string& where) {
  const std::string& n = r.name;
  const auto& a = r.args;
  const std::size_t o = n == "SubdivisionMesh" ? 1 : 0;  // the scheme comes first
  if (a.size() < o + 2 || a[o].kind != RibValue::Kind::kNumberArray ||
      a[o + 1].kind != RibValue::Kind::kNumberArray) {
    warn(where, n + ": malformed, skipped");
    return;
  }
  std::vector<int> nv, vi;
  for (double d : a[o].numbers) nv.push_back(int(d));
  for (double d : a[o + 1].numbers) vi.push_back(int(d));
  std::size_t first = o + 2;
  if (n == "SubdivisionMesh") {
    // tags nargs intargs floatargs: skipped (the cage is drawn as polygons).
    first += 4;
    unknown(where, "SubdivisionMesh is drawn as its control polygons");
  }
  std::vector<Var> vars;
  std::vector<std::vector<float>> store;
  if (!params(r, first, vars, store, where)) return;
  int np = 0;
  for (int v : vi) np = std::max(np, v + 1);
  polygons(nv, vi, vars, std::size_t(np));
}

}  // namespace

bool render_preview(const std::string& path, const PreviewOptions& options, Image& image,
                    PreviewStats& stats, std::string& error) {
  stats = PreviewStats{};
  Scene scene(options, stats);
  if (!scene.read(path, error)) return false;
  RasterOptions ro;
  ro.width = scene.camera().width;
  ro.height = scene.camera().height;
  ro.samples = options.samples > 0         ? options.samples
               : scene.pixel_samples() > 0 ? scene.pixel_samples()
                                           : 16;
  ro.threads = options.threads;
  stats.triangles = scene.draw().triangles();
  if (!options.skin_check) {
    rasterize(scene.draw(), ro, image);
    return true;
  }
  Coverage coverage;
  rasterize(scene.draw(), ro, image, &coverage);
  double fractions = 0.0;  // summed in pixel order: the same for any thread count
  for (std::size_t i = 0; i < coverage.covered.size(); ++i) {
    const unsigned covered = coverage.covered[i], skin = coverage.skin[i];
    if (covered == 0) continue;
    ++stats.covered_pixels;
    if (2 * skin > covered) ++stats.skin_pixels;
    fractions += double(skin) / double(covered);
  }
  if (stats.covered_pixels > 0)
    stats.skin_sample_fraction = fractions / double(stats.covered_pixels);
  return true;
}

}  // namespace preview
FEATHERS_NAMESPACE_END
}  // namespace feathers
