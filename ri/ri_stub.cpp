#include "feathers/ri/ri_stub.h"

#include "feathers/core/hash.h"

#include <cmath>
#include <cstring>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace ri {

namespace {

thread_local Target* g_current = nullptr;

constexpr RtFloat kBezier[4][4] = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};

bool is_bezier(const RtBasis b) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (b[i][j] != kBezier[i][j]) return false;
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// Splits off the first white-space separated word.
std::string_view take_word(std::string_view& s) {
  s = trim(s);
  std::size_t n = 0;
  while (n < s.size() && s[n] != ' ' && s[n] != '\t') ++n;
  const std::string_view w = s.substr(0, n);
  s.remove_prefix(n);
  s = trim(s);
  return w;
}

bool parse_class(std::string_view w, StorageClass& c) {
  static const std::pair<const char*, StorageClass> kClasses[] = {
      {"constant", StorageClass::kConstant},     {"uniform", StorageClass::kUniform},
      {"varying", StorageClass::kVarying},       {"vertex", StorageClass::kVertex},
      {"facevarying", StorageClass::kFaceVarying}, {"facevertex", StorageClass::kFaceVertex}};
  for (const auto& [name, cls] : kClasses)
    if (w == name) {
      c = cls;
      return true;
    }
  return false;
}

bool parse_type(std::string_view w, ValueType& t, int& array) {
  array = 1;
  const std::size_t bracket = w.find('[');
  if (bracket != std::string_view::npos) {
    if (w.back() != ']' || bracket + 2 > w.size() - 1) return false;
    int n = 0;
    for (std::size_t i = bracket + 1; i + 1 < w.size(); ++i) {
      if (w[i] < '0' || w[i] > '9' || n > 100000) return false;
      n = n * 10 + (w[i] - '0');
    }
    if (n < 1) return false;
    array = n;
    w = w.substr(0, bracket);
  }
  static const std::pair<const char*, ValueType> kTypes[] = {
      {"float", ValueType::kFloat},   {"int", ValueType::kInt},       {"integer", ValueType::kInt},
      {"string", ValueType::kString}, {"point", ValueType::kPoint},   {"vector", ValueType::kVector},
      {"normal", ValueType::kNormal}, {"color", ValueType::kColor},   {"hpoint", ValueType::kHPoint},
      {"matrix", ValueType::kMatrix}};
  for (const auto& [name, type] : kTypes)
    if (w == name) {
      t = type;
      return true;
    }
  return false;
}

}  // namespace

const char* class_name(StorageClass c) {
  switch (c) {
    case StorageClass::kConstant: return "constant";
    case StorageClass::kUniform: return "uniform";
    case StorageClass::kVarying: return "varying";
    case StorageClass::kVertex: return "vertex";
    case StorageClass::kFaceVarying: return "facevarying";
    case StorageClass::kFaceVertex: return "facevertex";
  }
  return "?";
}

const char* type_name(ValueType t) {
  switch (t) {
    case ValueType::kFloat: return "float";
    case ValueType::kInt: return "int";
    case ValueType::kString: return "string";
    case ValueType::kPoint: return "point";
    case ValueType::kVector: return "vector";
    case ValueType::kNormal: return "normal";
    case ValueType::kColor: return "color";
    case ValueType::kHPoint: return "hpoint";
    case ValueType::kMatrix: return "matrix";
  }
  return "?";
}

int components(ValueType t) {
  switch (t) {
    case ValueType::kPoint:
    case ValueType::kVector:
    case ValueType::kNormal:
    case ValueType::kColor: return 3;
    case ValueType::kHPoint: return 4;
    case ValueType::kMatrix: return 16;
    default: return 1;
  }
}

bool parse_class_type(std::string_view text, Declaration& d) {
  std::string_view rest = text;
  std::string_view w = take_word(rest);
  StorageClass cls = StorageClass::kUniform;  // RISpec: the default class is uniform
  if (parse_class(w, cls)) w = take_word(rest);
  if (!rest.empty()) return false;
  if (!parse_type(w, d.type, d.array)) return false;
  d.cls = cls;
  return true;
}

Declarations::Declarations() {
  auto add = [this](const char* name, StorageClass c, ValueType t, int array = 1) {
    table_[name] = Declaration{c, t, array, name};
  };
  add("P", StorageClass::kVertex, ValueType::kPoint);
  add("Pw", StorageClass::kVertex, ValueType::kHPoint);
  add("Pz", StorageClass::kVertex, ValueType::kFloat);
  add("N", StorageClass::kVarying, ValueType::kNormal);
  add("Cs", StorageClass::kVarying, ValueType::kColor);
  add("Os", StorageClass::kVarying, ValueType::kColor);
  add("width", StorageClass::kVarying, ValueType::kFloat);
  add("constantwidth", StorageClass::kConstant, ValueType::kFloat);
  add("s", StorageClass::kVarying, ValueType::kFloat);
  add("t", StorageClass::kVarying, ValueType::kFloat);
  add("st", StorageClass::kVarying, ValueType::kFloat, 2);
}

bool Declarations::resolve(std::string_view token, Declaration& out, std::string& why) const {
  std::string_view rest = trim(token);
  // An inline declaration has a type (and maybe a class) before the name.
  const std::size_t last_space = rest.find_last_of(" \t");
  if (last_space != std::string_view::npos) {
    const std::string_view name = rest.substr(last_space + 1);
    if (!parse_class_type(rest.substr(0, last_space), out) || name.empty()) {
      why = "malformed inline declaration \"" + std::string(token) + "\"";
      return false;
    }
    out.name = std::string(name);
    return true;
  }
  const auto it = table_.find(rest);
  if (it == table_.end()) {
    why = "undeclared token \"" + std::string(token) + "\"";
    return false;
  }
  out = it->second;
  return true;
}

bool Declarations::declare(std::string_view name, std::string_view declaration, std::string& why) {
  Declaration d;
  if (name.empty() || name.find_first_of(" \t") != std::string_view::npos ||
      !parse_class_type(declaration, d)) {
    why = "malformed declaration of \"" + std::string(name) + "\": \"" + std::string(declaration) +
          "\"";
    return false;
  }
  d.name = std::string(name);
  table_[d.name] = d;
  return true;
}

std::size_t CurveSizes::of(StorageClass c) const {
  switch (c) {
    case StorageClass::kConstant: return constant;
    case StorageClass::kUniform: return uniform;
    case StorageClass::kVarying:
    case StorageClass::kFaceVarying: return varying;
    case StorageClass::kVertex:
    case StorageClass::kFaceVertex: return vertex;
  }
  return 0;
}

CurveSizes curve_sizes(std::string_view type, std::string_view wrap, int ncurves,
                       const RtInt* nvertices, int vstep) {
  CurveSizes s;
  const bool cubic = type == "cubic";
  const bool periodic = wrap == "periodic";
  if (!cubic && type != "linear") {
    s.why = "curve type must be \"linear\" or \"cubic\", not \"" + std::string(type) + "\"";
    return s;
  }
  if (!periodic && wrap != "nonperiodic") {
    s.why = "wrap must be \"periodic\" or \"nonperiodic\", not \"" + std::string(wrap) + "\"";
    return s;
  }
  if (ncurves < 0 || (ncurves > 0 && !nvertices)) {
    s.why = "bad curve count";
    return s;
  }
  if (cubic && vstep < 1) {
    s.why = "bad basis step";
    return s;
  }
  s.uniform = std::size_t(ncurves);
  for (int i = 0; i < ncurves; ++i) {
    const long nv = nvertices[i];
    std::size_t varying = 0;
    if (cubic) {
      if (periodic ? (nv < vstep || nv % vstep != 0) : (nv < 4 || (nv - 4) % vstep != 0)) {
        s.why = "curve " + std::to_string(i) + " has " + std::to_string(nv) +
                " vertices, which a cubic " + std::string(wrap) + " curve with step " +
                std::to_string(vstep) + " cannot have";
        return s;
      }
      varying = periodic ? std::size_t(nv / vstep) : std::size_t((nv - 4) / vstep + 2);
    } else {
      if (nv < (periodic ? 3 : 2)) {
        s.why = "curve " + std::to_string(i) + " has too few vertices";
        return s;
      }
      varying = std::size_t(nv);
    }
    s.vertex += std::size_t(nv);
    s.varying += varying;
  }
  s.valid = true;
  return s;
}

void Target::error(std::string what) { errors_.push_back(std::move(what)); }

bool Target::param(const char* request, const char* token, const void* values,
                   const CurveSizes* sizes, Param& p) {
  p.token = token ? token : "";
  std::string why;
  if (!declarations_.resolve(p.token, p.decl, why)) {
    error(std::string(request) + ": " + why);
    return false;
  }
  if (!values) {
    error(std::string(request) + ": no values for \"" + p.token + "\"");
    return false;
  }
  p.count = (sizes ? sizes->of(p.decl.cls) : 1) * std::size_t(components(p.decl.type)) *
            std::size_t(p.decl.array);
  if (p.decl.type == ValueType::kString)
    p.strings = static_cast<const char* const*>(values);
  else if (p.decl.type == ValueType::kInt)
    p.ints = static_cast<const RtInt*>(values);
  else
    p.floats = static_cast<const float*>(values);
  return true;
}

void Target::AttributeBegin() {
  ++calls_;
  blocks_.push_back('A');
  attributes_.push_back(attributes_.back());
  on_attribute_begin();
}

void Target::AttributeEnd() {
  ++calls_;
  if (blocks_.empty() || blocks_.back() != 'A') {
    error("AttributeEnd without a matching AttributeBegin");
    return;
  }
  blocks_.pop_back();
  attributes_.pop_back();
  on_attribute_end();
}

void Target::Basis(RtBasis u, RtInt ustep, RtBasis v, RtInt vstep) {
  ++calls_;
  if (ustep < 1 || vstep < 1) error("Basis with a step below 1");
  attributes_.back().vstep = vstep;
  attributes_.back().bezier = is_bezier(v);
  on_basis(u, ustep, v, vstep);
}

void Target::Curves(RtToken type, RtInt ncurves, RtInt nvertices[], RtToken wrap, RtInt n,
                    RtToken tokens[], RtPointer params[]) {
  ++calls_;
  CurvesCall c;
  c.type = type ? type : "";
  c.wrap = wrap ? wrap : "";
  c.ncurves = ncurves;
  c.nvertices = nvertices;
  c.sizes = curve_sizes(c.type, c.wrap, ncurves, nvertices, attributes_.back().vstep);
  if (!c.sizes.valid) {
    error("Curves: " + c.sizes.why);
    return;
  }
  bool have_p = false;
  for (int i = 0; i < n; ++i) {
    Param p;
    if (!param("Curves", tokens ? tokens[i] : nullptr, params ? params[i] : nullptr, &c.sizes, p))
      return;
    if (p.floats && check_values_)
      for (std::size_t k = 0; k < p.count; ++k)
        if (!std::isfinite(p.floats[k])) {
          error("Curves: \"" + p.token + "\" value " + std::to_string(k) + " is not finite");
          return;
        }
    if (p.decl.name == "P") {
      have_p = true;
      if (p.decl.cls != StorageClass::kVertex || p.decl.type != ValueType::kPoint)
        error("Curves: P must be a vertex point");
    }
    c.params.push_back(std::move(p));
  }
  if (!have_p) error("Curves: no \"P\"");
  if (motion_.expected > 0) {
    // FNV-1a over the request's type, wrap, counts and tokens.
    std::uint64_t sig = kFnvOffsetBasis;
    auto mix = [&sig](const void* data, std::size_t size) { sig = fnv1a(data, size, sig); };
    mix(c.type.data(), c.type.size() + 1);
    mix(c.wrap.data(), c.wrap.size() + 1);
    mix(nvertices, sizeof(RtInt) * std::size_t(ncurves));
    for (const Param& p : c.params) mix(p.token.data(), p.token.size() + 1);
    if (motion_.seen == 0)
      motion_.signature = sig;
    else if (sig != motion_.signature)
      error("MotionBegin: the requests of a motion block differ in counts or parameters");
    ++motion_.seen;
  }
  on_curves(c);
}

void Target::MotionBegin(RtInt n, const RtFloat times[]) {
  ++calls_;
  if (motion_.expected > 0) error("MotionBegin inside a motion block");
  if (n < 1 || !times) error("MotionBegin with no times");
  for (int i = 1; i < n && times; ++i)
    if (times[i] < times[i - 1]) error("MotionBegin: times must not decrease");
  blocks_.push_back('M');
  motion_ = Motion{n < 1 ? 1 : n, 0, {}};
  on_motion_begin(times, n);
}

void Target::MotionEnd() {
  ++calls_;
  if (blocks_.empty() || blocks_.back() != 'M') {
    error("MotionEnd without a matching MotionBegin");
    return;
  }
  if (motion_.seen != motion_.expected)
    error("MotionEnd: block has " + std::to_string(motion_.seen) + " requests for " +
          std::to_string(motion_.expected) + " times");
  blocks_.pop_back();
  motion_ = Motion{};
  on_motion_end();
}

void Target::Declare(const char* name, const char* declaration) {
  ++calls_;
  std::string why;
  if (!declarations_.declare(name ? name : "", declaration ? declaration : "", why)) {
    error("Declare: " + why);
    return;
  }
  on_declare(name, declaration);
}

namespace {
/// A parameter list as RIB: each token, then its values in brackets.
void write_params(RibWriter& rib, const std::vector<Param>& params) {
  for (const Param& p : params) {
    rib.str(p.token);
    if (p.floats)
      rib.floats(p.floats, p.count);
    else if (p.ints)
      rib.ints(p.ints, p.count);
    else
      rib.strings(p.strings, p.count);
  }
}
}  // namespace

void write_curves(RibWriter& rib, const CurvesCall& c) {
  rib.request("Curves").str(c.type).ints(c.nvertices, std::size_t(c.ncurves)).str(c.wrap);
  write_params(rib, c.params);
}

void Target::Procedural2(RtProc2SubdivFunc subdivide, RtProc2BoundFunc bound, RtInt n,
                         RtToken const tokens[], RtPointer const values[]) {
  ++calls_;
  Procedural2Call c;
  if (subdivide == &RiProc2DynamicLoad) {
    c.subdivide = "DynamicLoad";
  } else {
    error("Procedural2: only RiProc2DynamicLoad can be recorded as RIB");
    return;
  }
  if (bound == &RiSimpleBound) {
    c.bound = "SimpleBound";
  } else if (bound == &RiDSOBound) {
    c.bound = "DSOBound";
  } else {
    error("Procedural2: only RiSimpleBound and RiDSOBound can be recorded as RIB");
    return;
  }
  for (RtInt i = 0; i < n; ++i) {
    Param p;
    if (!param("Procedural2", tokens ? tokens[i] : nullptr, values ? values[i] : nullptr, nullptr,
               p))
      return;
    if (p.strings)
      for (std::size_t k = 0; k < p.count; ++k)
        if (!p.strings[k]) {
          error("Procedural2: \"" + p.token + "\" string " + std::to_string(k) + " is NULL");
          return;
        }
    c.params.push_back(std::move(p));
  }
  if (c.bound == "SimpleBound") {
    RtBound b[2];
    if (!simple_bound(n, tokens, values, b))
      error("Procedural2: \"SimpleBound\" without a \"float[6] bound\" parameter");
  }
  on_procedural2(c);
}

bool simple_bound(RtInt n, RtToken const tokens[], RtPointer const values[], RtBound result[2]) {
  if (result)
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 6; ++i) result[k][i] = 0.0f;
  const Declarations standard;
  for (RtInt i = 0; i < n && tokens && values; ++i) {
    Declaration d;
    std::string why;
    if (!tokens[i] || !standard.resolve(tokens[i], d, why) || d.name != "bound" ||
        d.type != ValueType::kFloat || d.array != 6 || !values[i])
      continue;
    const auto* v = static_cast<const float*>(values[i]);
    if (result)
      for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 6; ++j) result[k][j] = v[j];
    return true;
  }
  return false;
}

void RibTarget::on_attribute_begin() { rib_.request("AttributeBegin"); }
void RibTarget::on_attribute_end() { rib_.request("AttributeEnd"); }

void RibTarget::on_basis(const RtBasis u, int us, const RtBasis v, int vs) {
  rib_.request("Basis");
  if (is_bezier(u))
    rib_.str("bezier");
  else
    rib_.floats(&u[0][0], 16);
  rib_.num(us);
  if (is_bezier(v))
    rib_.str("bezier");
  else
    rib_.floats(&v[0][0], 16);
  rib_.num(vs);
}

void RibTarget::on_curves(const CurvesCall& c) { write_curves(rib_, c); }

void RibTarget::on_motion_begin(const RtFloat* t, int n) {
  rib_.request("MotionBegin").floats(t, t ? std::size_t(n) : 0);
}

void RibTarget::on_motion_end() { rib_.request("MotionEnd"); }

void RibTarget::on_declare(const char* name, const char* declaration) {
  rib_.request("Declare").str(name).str(declaration);
}

void RibTarget::on_procedural2(const Procedural2Call& c) {
  rib_.request("Procedural2").str(c.subdivide).str(c.bound);
  write_params(rib_, c.params);
}

const CapturedParam* CapturedCurves::find(std::string_view name) const {
  for (const CapturedParam& p : params)
    if (p.decl.name == name) return &p;
  return nullptr;
}

void CaptureTarget::on_curves(const CurvesCall& c) {
  RibTarget::on_curves(c);
  CapturedCurves cc;
  cc.type = c.type;
  cc.wrap = c.wrap;
  cc.nvertices.assign(c.nvertices, c.nvertices + c.ncurves);
  cc.motion_times = motion_;
  if (motion_index_ >= 0) cc.motion_sample = motion_index_++;
  for (const Param& p : c.params) {
    CapturedParam cp;
    cp.decl = p.decl;
    if (p.floats) cp.values.assign(p.floats, p.floats + p.count);
    if (p.ints)
      for (std::size_t i = 0; i < p.count; ++i) cp.values.push_back(float(p.ints[i]));
    cc.params.push_back(std::move(cp));
  }
  curves_.push_back(std::move(cc));
}

void CaptureTarget::on_motion_begin(const RtFloat* t, int n) {
  RibTarget::on_motion_begin(t, n);
  motion_.assign(t, t ? t + n : t);
  motion_index_ = 0;
}

void CaptureTarget::on_motion_end() {
  RibTarget::on_motion_end();
  motion_.clear();
  motion_index_ = -1;
}

void CountingTarget::on_curves(const CurvesCall& c) {
  ++curves_calls;
  curves += std::size_t(c.ncurves);
  vertices += c.sizes.vertex;
  for (const Param& p : c.params) values += p.count;
}

TargetScope::TargetScope(Target& t) : previous_(g_current) { g_current = &t; }
TargetScope::~TargetScope() { g_current = previous_; }

Target* current() { return g_current; }

}  // namespace ri
FEATHERS_NAMESPACE_END
}  // namespace feathers
