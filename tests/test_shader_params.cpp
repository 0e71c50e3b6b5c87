// The parameters each shader in shaders/ declares (names, types, storage
// classes, defaults) against what feather_detail and ribgen bind
// (feathers/core/shading.h) and the C++ model's defaults. There is no RenderMan
// shader compiler among Debian's packages, so the shader's parameter list is
// read here with a small parser of RSL formals (RISpec 3.2 part II):
//   shadertype name ( [output] [uniform|varying] type name [= default] ; ... )
#include "feathers/core/rib_writer.h"
#include "feathers/core/shading.h"
#include "feathers/frames/shading_passes.h"
#include "feathers/io/rib_reader.h"
#include "feathers/ri/ri_stub.h"

#include <gtest/gtest.h>

#include <dirent.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace shading = feathers::shading;
namespace ri = feathers::ri;

struct Formal {
  std::string cls = "uniform";  // RSL: shader parameters are uniform unless declared varying
  std::string type;
  std::string name;
  std::string init;  // the default expression, as written
};

struct Shader {
  std::string kind, name;
  std::vector<Formal> formals;
  std::string error;
  const Formal* find(const std::string& n) const {
    for (const Formal& f : formals)
      if (f.name == n) return &f;
    return nullptr;
  }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string strip_comments(const std::string& src) {
  std::string out;
  for (std::size_t i = 0; i < src.size(); ++i) {
    if (src.compare(i, 2, "/*") == 0) {
      const std::size_t end = src.find("*/", i + 2);
      i = end == std::string::npos ? src.size() : end + 1;
      out.push_back(' ');
    } else if (src.compare(i, 2, "//") == 0) {
      while (i < src.size() && src[i] != '\n') ++i;
      out.push_back('\n');
    } else {
      out.push_back(src[i]);
    }
  }
  return out;
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

Shader parse_shader(const std::string& path) {
  Shader sh;
  const std::string src = strip_comments(slurp(path));
  if (src.empty()) {
    sh.error = path + ": empty or unreadable";
    return sh;
  }
  const std::size_t open = src.find('(');
  if (open == std::string::npos) {
    sh.error = path + ": no parameter list";
    return sh;
  }
  const std::vector<std::string> head = words(src.substr(0, open));
  if (head.size() != 2) {
    sh.error = path + ": expected 'shadertype name (' before the parameter list";
    return sh;
  }
  sh.kind = head[0];
  sh.name = head[1];
  // The matching ')', skipping nested parentheses and strings.
  int depth = 0;
  std::size_t close = std::string::npos;
  bool in_string = false;
  for (std::size_t i = open; i < src.size(); ++i) {
    const char c = src[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '(')
      ++depth;
    else if (c == ')' && --depth == 0) {
      close = i;
      break;
    }
  }
  if (close == std::string::npos) {
    sh.error = path + ": unbalanced parameter list";
    return sh;
  }
  // Body braces balance.
  int braces = 0;
  for (std::size_t i = close; i < src.size(); ++i) {
    braces += src[i] == '{';
    braces -= src[i] == '}';
    if (braces < 0) break;
  }
  if (braces != 0) sh.error = path + ": unbalanced braces in the body";
  const std::string list = src.substr(open + 1, close - open - 1);
  std::size_t start = 0;
  while (start < list.size()) {
    std::size_t end = list.find(';', start);
    if (end == std::string::npos) end = list.size();
    const std::string decl = list.substr(start, end - start);
    start = end + 1;
    if (words(decl).empty()) continue;
    Formal f;
    const std::size_t eq = decl.find('=');
    std::vector<std::string> w = words(decl.substr(0, eq));
    if (eq != std::string::npos) {
      f.init = decl.substr(eq + 1);
      f.init.erase(0, f.init.find_first_not_of(" \t\n"));
      f.init.erase(f.init.find_last_not_of(" \t\n") + 1);
    }
    std::size_t k = 0;
    if (k < w.size() && w[k] == "output") ++k;
    if (k < w.size() && (w[k] == "uniform" || w[k] == "varying")) f.cls = w[k++];
    if (k + 2 != w.size()) {
      sh.error = path + ": cannot read the parameter \"" + decl + "\" (one name per declaration)";
      return sh;
    }
    f.type = w[k];
    f.name = w[k + 1];
    sh.formals.push_back(f);
  }
  return sh;
}

std::string shader_path(const std::string& file) {
  return std::string(FEATHERS_SOURCE_DIR) + "/shaders/" + file;
}

/// The numbers of a default: "0.8", "color(1, 1, 1)", "normal(0, 0, 0)".
std::vector<float> numbers(const std::string& init) {
  std::vector<float> out;
  std::string s = init;
  for (char& c : s)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == 'e')) c = ' ';
  std::istringstream in(s);
  for (float x; in >> x;) out.push_back(x);
  return out;
}

bool same(const shading::Params& a, const shading::Params& b) {
  return a.Ka == b.Ka && a.Kd == b.Kd && a.Ks == b.Ks && a.roughness == b.roughness &&
         a.fibrediffuse == b.fibrediffuse && a.specularcolor == b.specularcolor &&
         a.rootcolor == b.rootcolor && a.tipcolor == b.tipcolor &&
         a.tipfadestart == b.tipfadestart && a.tipfadeend == b.tipfadeend &&
         a.specbandstart == b.specbandstart && a.specbandend == b.specbandend &&
         a.specbandfade == b.specbandfade;
}

/// Whether a primitive variable of class cls may bind a parameter of class
/// param_cls: a uniform parameter takes only constant and uniform values.
bool binds(ri::StorageClass cls, const std::string& param_cls) {
  if (param_cls == "varying") return true;
  return cls == ri::StorageClass::kConstant || cls == ri::StorageClass::kUniform;
}

ri::Declaration declared(const char* decl) {
  ri::Declaration d;
  std::string why;
  EXPECT_TRUE(ri::Declarations().resolve(decl, d, why)) << decl << ": " << why;
  return d;
}

TEST(ShaderParams, EveryShaderParses) {
  DIR* dir = opendir((std::string(FEATHERS_SOURCE_DIR) + "/shaders").c_str());
  ASSERT_NE(dir, nullptr);
  int shaders = 0;
  for (dirent* e; (e = readdir(dir));) {
    const std::string n = e->d_name;
    if (n.size() < 4 || n.compare(n.size() - 3, 3, ".sl") != 0) continue;
    ++shaders;
    const Shader sh = parse_shader(shader_path(n));
    EXPECT_TRUE(sh.error.empty()) << sh.error;
    EXPECT_TRUE(sh.kind == "surface" || sh.kind == "light" || sh.kind == "displacement" ||
                sh.kind == "volume" || sh.kind == "imager")
        << n << ": " << sh.kind;
    EXPECT_EQ(sh.name + ".sl", n) << "a shader is named after its file";
    for (const Formal& f : sh.formals) {
      EXPECT_FALSE(f.init.empty()) << n << ": " << f.name << " has no default";
      EXPECT_TRUE(f.type == "float" || f.type == "color" || f.type == "point" ||
                  f.type == "vector" || f.type == "normal" || f.type == "matrix" ||
                  f.type == "string")
          << n << ": " << f.name << ": type " << f.type;
    }
  }
  closedir(dir);
  EXPECT_GE(shaders, 2);
}

TEST(ShaderParams, FeatherShaderIsNamedAsRibgenBindsIt) {
  const Shader sh = parse_shader(shader_path("feather.sl"));
  ASSERT_TRUE(sh.error.empty()) << sh.error;
  EXPECT_EQ(sh.kind, "surface");
  EXPECT_EQ(sh.name, shading::kFeatherShader);
}

TEST(ShaderParams, SkinNormalMatchesWhatTheDsoEmits) {
  const Shader sh = parse_shader(shader_path("feather.sl"));
  const ri::Declaration d = declared(shading::kSkinNormalDecl);
  EXPECT_EQ(d.name, shading::kSkinNormal);
  EXPECT_EQ(d.type, ri::ValueType::kNormal);
  const Formal* f = sh.find(shading::kSkinNormal);
  ASSERT_NE(f, nullptr) << "feather.sl lacks the parameter " << shading::kSkinNormal;
  EXPECT_EQ(f->type, "normal");
  // Varying, so that a uniform (per curve) or a varying Nskin both bind.
  EXPECT_EQ(f->cls, "varying");
  EXPECT_TRUE(binds(d.cls, f->cls));
  // The default means "absent": a zero normal.
  EXPECT_EQ(numbers(f->init), (std::vector<float>{0, 0, 0}));
}

TEST(ShaderParams, StandardVariablesTheDsoEmitsBindTheGlobals) {
  // s, t, Cs and N are RSL globals, not parameters: the DSO's declarations
  // must name them with their global types.
  struct Global {
    const char* decl;
    const char* name;
    ri::ValueType type;
  };
  for (const Global& g : {Global{shading::kBarbParamDecl, "s", ri::ValueType::kFloat},
                          Global{shading::kRachisParamDecl, "t", ri::ValueType::kFloat},
                          Global{shading::kColorDecl, "Cs", ri::ValueType::kColor},
                          Global{shading::kRibbonNormalDecl, "N", ri::ValueType::kNormal}}) {
    const ri::Declaration d = declared(g.decl);
    EXPECT_EQ(d.name, g.name) << g.decl;
    EXPECT_EQ(d.type, g.type) << g.decl;
  }
  EXPECT_STREQ(shading::kBarbParam, "s");
  EXPECT_STREQ(shading::kRachisParam, "t");
  EXPECT_STREQ(shading::kColor, "Cs");
  const Shader sh = parse_shader(shader_path("feather.sl"));
  for (const char* g : {"s", "t", "Cs", "N"})
    EXPECT_EQ(sh.find(g), nullptr) << "feather.sl must not shadow the global " << g;
}

TEST(ShaderParams, TextureNameIsAUniformString) {
  const Shader sh = parse_shader(shader_path("feather.sl"));
  const Formal* f = sh.find(shading::kTextureParam);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->type, "string");
  EXPECT_EQ(f->cls, "uniform");
  EXPECT_EQ(f->init, "\"\"");
}

TEST(ShaderParams, FeatherParametersAndDefaultsAreTheCppModels) {
  const Shader sh = parse_shader(shader_path("feather.sl"));
  ASSERT_TRUE(sh.error.empty()) << sh.error;
  shading::Params p;
  int set = 0;
  for (const Formal& f : sh.formals) {
    if (f.name == shading::kSkinNormal || f.name == shading::kTextureParam) continue;
    const std::vector<float> x = numbers(f.init);
    EXPECT_EQ(x.size(), f.type == "color" ? 3u : 1u) << f.name << " = " << f.init;
    EXPECT_EQ(f.cls, "uniform") << f.name;
    EXPECT_TRUE(shading::set_param(p, f.name, x.data(), x.size()))
        << "feathers::shading::Params has no " << f.type << " " << f.name;
    ++set;
  }
  EXPECT_TRUE(same(p, shading::Params{})) << "a default of feather.sl differs from shading.h's";
  // Every field of Params is a shader parameter: 10 floats and 3 colours.
  EXPECT_EQ(set, 13);
}

TEST(ShaderParams, SkinShaderMatchesTheCppSkin) {
  const Shader sh = parse_shader(shader_path("feather_skin.sl"));
  ASSERT_TRUE(sh.error.empty()) << sh.error;
  EXPECT_EQ(sh.name, shading::kSkinShader);
  const shading::SkinParams d;
  const Formal* ka = sh.find("Ka");
  const Formal* kd = sh.find("Kd");
  ASSERT_TRUE(ka && kd);
  EXPECT_EQ(numbers(ka->init), std::vector<float>{d.Ka});
  EXPECT_EQ(numbers(kd->init), std::vector<float>{d.Kd});
  EXPECT_EQ(sh.formals.size(), 2u);
}

TEST(ShaderParams, EveryParameterRibgenCanBindIsDeclaredWithItsType) {
  const Shader sh = parse_shader(shader_path("feather.sl"));
  ASSERT_TRUE(sh.error.empty()) << sh.error;
  // A system that sets every parameter ribgen knows, as the groom would.
  feathers::FeatherSystem system;
  system.name = "all";
  for (const feathers::BoundParam& b : feathers::feather_bound_params()) {
    feathers::ShaderParam p;
    p.type = b.type;
    p.name = b.name;
    if (p.type == "color")
      p.values = {0.5f, 0.5f, 0.5f};
    else if (p.type == "float")
      p.values = {0.5f};
    else
      p.text = "feather.tex";
    system.shading.push_back(p);
  }
  feathers::Groom groom;
  std::string text;
  {
    feathers::RibWriter rib(text);
    ASSERT_TRUE(feathers::write_feather_binding(rib, groom, system, feathers::ShadingMode::kRsl));
    rib.request("AttributeEnd");
  }
  // What was written, read back: Surface "feather" "type name" [value] ...
  std::vector<feathers::RibRequest> requests;
  feathers::RibReader reader(text, "binding");
  ASSERT_TRUE(reader.read([&](const feathers::RibRequest& r) {
    requests.push_back(r);
    return true;
  })) << reader.error();
  const feathers::RibRequest* surface = nullptr;
  for (const auto& r : requests)
    if (r.name == "Surface") surface = &r;
  ASSERT_NE(surface, nullptr);
  EXPECT_EQ(surface->args.at(0).text, shading::kFeatherShader);
  std::size_t checked = 0;
  for (std::size_t i = 1; i + 1 < surface->args.size(); i += 2) {
    const std::vector<std::string> w = words(surface->args[i].text);
    ASSERT_EQ(w.size(), 2u) << "declared inline as \"type name\": " << surface->args[i].text;
    const Formal* f = sh.find(w[1]);
    ASSERT_NE(f, nullptr) << "ribgen binds " << w[1] << ", which feather.sl does not declare";
    EXPECT_EQ(f->type, w[0]) << w[1];
    EXPECT_EQ(f->cls, "uniform") << w[1];
    const feathers::RibValue& v = surface->args[i + 1];
    if (w[0] == "string")
      EXPECT_EQ(v.kind, feathers::RibValue::Kind::kStringArray) << w[1];
    else
      EXPECT_EQ(v.numbers.size(), w[0] == "color" ? 3u : 1u) << w[1];
    ++checked;
  }
  EXPECT_EQ(checked, feathers::feather_bound_params().size()) << "every parameter was written";
  // And every uniform parameter of the shader can be set from the groom.
  for (const Formal& f : sh.formals) {
    if (f.name == shading::kSkinNormal) continue;
    bool bound = false;
    for (const feathers::BoundParam& b : feathers::feather_bound_params())
      bound = bound || (f.name == b.name && f.type == b.type);
    EXPECT_TRUE(bound) << "feather.sl's " << f.name << " cannot be set from the groom";
  }
}

}  // namespace
