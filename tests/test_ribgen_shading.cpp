// ribgen's shading: Surface "feather" with the groom's parameters inside
// every archive's attribute block (also with --archives-only, not with mode
// "none"), the RIS binding (PxrMarschnerHair, PxrPrimvar, Pxr lights), and
// the shadow passes: their files, read back with the project's RIB reader,
// hold the light's camera (fitted to everything the frame draws), the map's
// Display, the skin and the archives; the beauty pass binds each map; the
// preview renders a beauty frame with shadowed lights as unshadowed ones.
// The beauty frame's Display, Quantize and Exposure as the groom's display
// sets them, and none of it in the shadow passes.
#include "feathers/core/input_error.h"
#include "feathers/frames/generator.h"
#include "feathers/io/groom.h"
#include "feathers/io/renderer_family.h"
#include "feathers/io/rib_reader.h"
#include "feathers/preview/preview.h"
#include "feathers/preview/raster.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace feathers;
using json = nlohmann::json;

const std::string kTiny = std::string(FEATHERS_SOURCE_DIR) + "/tests/data/tiny/tiny.groom.json";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "feathers-shading-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() { fs::remove_all(path); }
};

/// The tiny groom, changed by `edit`, written into dir (its cache named
/// absolutely).
std::string tiny_groom(const fs::path& dir, const std::function<void(json&)>& edit) {
  json g = json::parse(read(kTiny));
  g["cache"]["obj_sequence"] = std::string(FEATHERS_SOURCE_DIR) + "/tests/data/tiny/skin.####.obj";
  edit(g);
  const std::string path = (dir / "groom.json").string();
  std::ofstream(path) << g.dump(2);
  return path;
}

/// Writes frame 1 of the groom into out.
void write_frame1(const std::string& groom_path, const fs::path& out,
                  const std::function<void(RibgenOptions&)>& edit = {}) {
  const Groom groom = read_groom(groom_path);
  RibgenOptions o;
  o.out_dir = out.string();
  o.archive_searchpath = out.string();
  if (edit) edit(o);
  Generator gen(groom, o);
  if (gen.simulated()) gen.simulate(1, 1);
  gen.write_frame(1);
}

/// The requests of a file, without its "version".
std::vector<RibRequest> requests(const fs::path& p) {
  std::vector<RibRequest> out;
  const std::string text = read(p);
  RibReader reader(text, p.string());
  EXPECT_TRUE(reader.read([&](const RibRequest& r) {
    if (r.name != "version") out.push_back(r);
    return true;
  })) << reader.error();
  return out;
}

std::vector<const RibRequest*> named(const std::vector<RibRequest>& rs, const std::string& name) {
  std::vector<const RibRequest*> out;
  for (const RibRequest& r : rs)
    if (r.name == name) out.push_back(&r);
  return out;
}

/// The value after the token `token` in a parameter list.
const RibValue* param(const RibRequest& r, const std::string& token) {
  for (std::size_t i = 0; i + 1 < r.args.size(); ++i)
    if (r.args[i].kind == RibValue::Kind::kString && r.args[i].text == token) return &r.args[i + 1];
  return nullptr;
}

std::vector<fs::path> archives(const fs::path& out, const std::string& stem) {
  std::vector<fs::path> a;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(stem + ".", 0) == 0 && n.find('_') != std::string::npos &&
        n.find("shadow") == std::string::npos)
      a.push_back(e.path());
  }
  std::sort(a.begin(), a.end());
  return a;
}

std::vector<std::string> archive_calls(const std::vector<RibRequest>& rs) {
  std::vector<std::string> names;
  for (const RibRequest* r : named(rs, "Procedural"))
    if (r->args.size() >= 2 && r->args[0].text == "DelayedReadArchive")
      names.push_back(r->args[1].strings.at(0));
  return names;
}

TEST(RibgenShading, RslBindsTheFeatherShaderInsideEveryArchive) {
  TempDir dir;
  write_frame1(tiny_groom(dir.path, [](json&) {}), dir.path);
  const auto found = archives(dir.path, "tiny.0001");
  ASSERT_FALSE(found.empty());
  for (const fs::path& a : found) {
    const auto rs = requests(a);
    ASSERT_GE(rs.size(), 4u) << a;
    EXPECT_EQ(rs.front().name, "AttributeBegin") << a;
    EXPECT_EQ(rs[1].name, "Surface") << a;
    EXPECT_EQ(rs[1].args.at(0).text, "feather") << a;
    EXPECT_EQ(rs[1].args.size(), 1u) << "no shading keys: the shader's defaults";
    EXPECT_EQ(rs.back().name, "AttributeEnd") << a;
    for (std::size_t i = 2; i + 1 < rs.size(); ++i) EXPECT_EQ(rs[i].name, "Procedural") << a;
  }
  const auto frame = requests(dir.path / "tiny.0001.rib");
  const auto surfaces = named(frame, "Surface");
  ASSERT_EQ(surfaces.size(), 1u) << "only the skin is bound in the frame";
  EXPECT_EQ(surfaces[0]->args.at(0).text, "feather_skin");
  EXPECT_EQ(named(frame, "LightSource").at(0)->args.at(0).text, "distantlight");
  EXPECT_TRUE(named(frame, "Bxdf").empty());
}

TEST(RibgenShading, GroomParametersAreWrittenWithTheirTypes) {
  TempDir dir;
  const std::string groom = tiny_groom(dir.path, [](json& g) {
    g["systems"][0]["shading"] = {{"Kd", 0.6},
                                  {"Ks", 0.05},
                                  {"roughness", 0.3},
                                  {"rootcolor", {1, 0.9, 0.8}},
                                  {"tipcolor", {0.1, 0.1, 0.1}},
                                  {"texture", "barb.tex"}};
  });
  write_frame1(groom, dir.path);
  const auto rs = requests(dir.path / "tiny.0001.0_0.rib");
  const auto s = named(rs, "Surface");
  ASSERT_EQ(s.size(), 1u);
  const RibRequest& r = *s[0];
  ASSERT_NE(param(r, "float Kd"), nullptr);
  EXPECT_FLOAT_EQ(float(param(r, "float Kd")->numbers.at(0)), 0.6f);
  EXPECT_FLOAT_EQ(float(param(r, "float Ks")->numbers.at(0)), 0.05f);
  EXPECT_FLOAT_EQ(float(param(r, "float roughness")->numbers.at(0)), 0.3f);
  ASSERT_NE(param(r, "color rootcolor"), nullptr);
  EXPECT_EQ(param(r, "color rootcolor")->numbers.size(), 3u);
  EXPECT_FLOAT_EQ(float(param(r, "color rootcolor")->numbers[1]), 0.9f);
  ASSERT_NE(param(r, "color tipcolor"), nullptr);
  ASSERT_NE(param(r, "string texturename"), nullptr);
  EXPECT_EQ(param(r, "string texturename")->strings.at(0), "barb.tex");
  EXPECT_EQ(r.args.size(), 1u + 2u * 6u);
}

TEST(RibgenShading, ArchivesOnlyStillBindsUnlessTheModeIsNone) {
  TempDir a, b;
  write_frame1(tiny_groom(a.path, [](json&) {}), a.path,
               [](RibgenOptions& o) { o.archives_only = true; });
  EXPECT_TRUE(fs::exists(a.path / "tiny.0001.feathers.rib"));
  for (const fs::path& p : archives(a.path, "tiny.0001")) {
    EXPECT_EQ(named(requests(p), "Surface").size(), 1u) << p;
  }
  EXPECT_TRUE(named(requests(a.path / "tiny.0001.feathers.rib"), "Surface").empty())
      << "the calls leave the studio's graphics state alone";

  write_frame1(tiny_groom(b.path, [](json& g) { g["shading"] = {{"mode", "none"}}; }), b.path,
               [](RibgenOptions& o) { o.archives_only = true; });
  for (const fs::path& p : archives(b.path, "tiny.0001")) {
    const auto rs = requests(p);
    EXPECT_TRUE(named(rs, "Surface").empty()) << p;
    EXPECT_TRUE(named(rs, "AttributeBegin").empty()) << p;
  }
}

/// The tiny groom with a distant, a spot, a point and an ambient light.
void four_lights(json& g) {
  g["lights"] = json::array(
      {{{"type", "distant"}, {"name", "key"}, {"from", {1, 3, -1}}, {"to", {0, 0, 0}}},
       {{"type", "spot"},
        {"name", "rim"},
        {"from", {-2, 2, 1}},
        {"to", {0, 0, 0}},
        {"cone_angle", 25},
        {"cone_delta", 5},
        {"intensity", 4}},
       {{"type", "point"}, {"from", {0, 2, -2}}, {"intensity", 2}},
       {{"type", "ambient"}, {"intensity", 0.1}}});
}

/// p (world) through a row-vector Transform matrix.
glm::vec3 through(const std::vector<double>& m, const glm::vec3& p) {
  glm::vec3 q;
  for (int c = 0; c < 3; ++c)
    q[c] = float(p.x * m[std::size_t(c)] + p.y * m[std::size_t(4 + c)] +
                 p.z * m[std::size_t(8 + c)] + m[std::size_t(12 + c)]);
  return q;
}

TEST(RibgenShadows, APassPerDistantAndSpotLightBoundInTheBeautyPass) {
  TempDir dir;
  const std::string groom = tiny_groom(dir.path, [](json& g) {
    four_lights(g);
    g["shadows"] = {{"enabled", true}, {"resolution", 512}};
  });
  write_frame1(groom, dir.path);
  ASSERT_TRUE(fs::exists(dir.path / "tiny.0001.shadow_key.rib"));
  ASSERT_TRUE(fs::exists(dir.path / "tiny.0001.shadow_rim.rib"));
  EXPECT_FALSE(fs::exists(dir.path / "tiny.0001.shadow_light2.rib")) << "point lights cast none";
  EXPECT_FALSE(fs::exists(dir.path / "tiny.0001.shadow_light3.rib"));

  const auto beauty = requests(dir.path / "tiny.0001.rib");
  const auto calls = archive_calls(beauty);
  ASSERT_FALSE(calls.empty());
  const auto lights = named(beauty, "LightSource");
  ASSERT_EQ(lights.size(), 4u);
  EXPECT_EQ(lights[0]->args.at(0).text, "shadowdistant");
  EXPECT_EQ(lights[1]->args.at(0).text, "shadowspot");
  EXPECT_EQ(lights[2]->args.at(0).text, "pointlight");
  EXPECT_EQ(lights[3]->args.at(0).text, "ambientlight");
  ASSERT_NE(param(*lights[1], "coneangle"), nullptr);
  EXPECT_NEAR(param(*lights[1], "coneangle")->numbers.at(0), 25.0 * 3.14159265358979 / 180.0, 1e-6);

  for (int k = 0; k < 2; ++k) {
    const std::string light = k == 0 ? "key" : "rim";
    const auto pass = requests(dir.path / ("tiny.0001.shadow_" + light + ".rib"));
    const auto display = named(pass, "Display");
    ASSERT_EQ(display.size(), 1u);
    EXPECT_EQ(display[0]->args.at(1).text, "shadow");
    EXPECT_EQ(display[0]->args.at(2).text, "z");
    const std::string map = display[0]->args.at(0).text;
    EXPECT_EQ(map, (dir.path / ("tiny.0001." + light + ".shd")).string());
    const RibValue* shadowname = param(*lights[std::size_t(k)], "string shadowname");
    ASSERT_NE(shadowname, nullptr);
    EXPECT_EQ(shadowname->strings.at(0), map) << "the beauty pass reads the map the pass writes";
    EXPECT_EQ(named(pass, "Format").at(0)->args.at(0).number, 512);
    EXPECT_EQ(named(pass, "WorldBegin").size(), 1u);
    EXPECT_EQ(named(pass, "PointsPolygons").size(), 1u) << "the skin casts shadows too";
    EXPECT_EQ(archive_calls(pass), calls) << "the same feathers as the beauty pass";
    const auto projection = named(pass, "Projection");
    ASSERT_EQ(projection.size(), 1u);
    EXPECT_EQ(projection[0]->args.at(0).text, k == 0 ? "orthographic" : "perspective");
    if (k == 1) {
      EXPECT_FLOAT_EQ(float(param(*projection[0], "fov")->numbers.at(0)), 50.0f);
    }
  }
}

TEST(RibgenShadows, TheDistantCameraSeesEverythingTheFrameDraws) {
  TempDir dir;
  write_frame1(tiny_groom(dir.path, [](json& g) { four_lights(g); }), dir.path,
               [](RibgenOptions& o) { o.shadows = true; });
  const auto pass = requests(dir.path / "tiny.0001.shadow_key.rib");
  const std::vector<double> m = named(pass, "Transform").at(0)->args.at(0).numbers;
  ASSERT_EQ(m.size(), 16u);
  const RibRequest& sw = *named(pass, "ScreenWindow").at(0);
  const RibRequest& clip = *named(pass, "Clipping").at(0);
  const double w = sw.args.at(1).number, znear = clip.args.at(0).number,
               zfar = clip.args.at(1).number;
  EXPECT_DOUBLE_EQ(sw.args.at(0).number, -w);
  std::vector<glm::vec3> points;
  for (const RibRequest* r : named(pass, "Procedural")) {
    const auto& b = r->args.at(2).numbers;
    for (int c = 0; c < 8; ++c)
      points.emplace_back(b[(c & 1) ? 1 : 0], b[(c & 2) ? 3 : 2], b[(c & 4) ? 5 : 4]);
  }
  const auto& P = param(*named(pass, "PointsPolygons").at(0), "P")->numbers;
  for (std::size_t i = 0; i + 2 < P.size(); i += 3) points.emplace_back(P[i], P[i + 1], P[i + 2]);
  ASSERT_GT(points.size(), 8u);
  for (const glm::vec3& p : points) {
    const glm::vec3 q = through(m, p);
    EXPECT_LE(std::fabs(q.x), w);
    EXPECT_LE(std::fabs(q.y), w);
    EXPECT_GE(q.z, znear);
    EXPECT_LE(q.z, zfar);
  }
  // The camera looks along the light: from -> to is +z in its space.
  const glm::vec3 a = through(m, {0, 0, 0}), b = through(m, {-1, -3, 1});
  EXPECT_NEAR(b.x - a.x, 0.0f, 1e-4f);
  EXPECT_NEAR(b.y - a.y, 0.0f, 1e-4f);
  EXPECT_GT(b.z - a.z, 0.0f);
}

TEST(RibgenShadows, DeepShadowMaps) {
  TempDir dir;
  const std::string groom = tiny_groom(dir.path, [](json& g) {
    g["shadows"] = {{"enabled", true}, {"deep", true}};
  });
  write_frame1(groom, dir.path);
  const auto pass = requests(dir.path / "tiny.0001.shadow_light0.rib");
  const RibRequest& d = *named(pass, "Display").at(0);
  EXPECT_EQ(d.args.at(1).text, "deepshad");
  EXPECT_EQ(d.args.at(2).text, "deepopacity");
  EXPECT_EQ(d.args.at(0).text, (dir.path / "tiny.0001.light0.dsm").string());
  EXPECT_EQ(named(pass, "PixelSamples").at(0)->args.at(0).number, 4);
  const auto beauty = requests(dir.path / "tiny.0001.rib");
  EXPECT_EQ(param(*named(beauty, "LightSource").at(0), "string shadowname")->strings.at(0),
            d.args.at(0).text);
}

TEST(RibgenShadows, NoPassesWithoutLightsOfOursOrInRis) {
  TempDir a, b;
  write_frame1(tiny_groom(a.path, [](json& g) { g["shadows"] = {{"enabled", true}}; }), a.path,
               [](RibgenOptions& o) { o.archives_only = true; });
  EXPECT_FALSE(fs::exists(a.path / "tiny.0001.shadow_light0.rib"));
  write_frame1(tiny_groom(b.path, [](json& g) { g["shadows"] = {{"enabled", true}}; }), b.path,
               [](RibgenOptions& o) { o.shading_mode = "ris"; });
  EXPECT_FALSE(fs::exists(b.path / "tiny.0001.shadow_light0.rib")) << "RIS traces its shadows";
}

/// The frame header's requests before WorldBegin.
std::vector<RibRequest> before_world(const std::vector<RibRequest>& rs) {
  std::vector<RibRequest> out;
  for (const RibRequest& r : rs) {
    if (r.name == "WorldBegin") return out;
    out.push_back(r);
  }
  ADD_FAILURE() << "no WorldBegin";
  return out;
}

/// Display, Quantize and Exposure, one each, one after the other, before
/// WorldBegin; returns the three.
std::vector<const RibRequest*> display_requests(const std::vector<RibRequest>& header) {
  std::vector<const RibRequest*> out;
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i].name == "Display") {
      EXPECT_TRUE(out.empty()) << "one Display";
      EXPECT_LT(i + 2, header.size());
      if (i + 2 >= header.size()) return {};
      EXPECT_EQ(header[i + 1].name, "Quantize");
      EXPECT_EQ(header[i + 2].name, "Exposure");
      out = {&header[i], &header[i + 1], &header[i + 2]};
    }
  EXPECT_EQ(named(header, "Quantize").size(), 1u);
  EXPECT_EQ(named(header, "Exposure").size(), 1u);
  return out;
}

std::vector<double> numbers_after(const RibRequest& r, std::size_t first) {
  std::vector<double> out;
  for (std::size_t i = first; i < r.args.size(); ++i) {
    EXPECT_EQ(r.args[i].kind, RibValue::Kind::kNumber) << r.name << " argument " << i;
    out.push_back(r.args[i].number);
  }
  return out;
}

TEST(RibgenDisplay, TheDefaultIsAnEightBitImageEncodedForGamma22) {
  TempDir dir;
  write_frame1(tiny_groom(dir.path, [](json&) {}), dir.path);
  const auto header = before_world(requests(dir.path / "tiny.0001.rib"));
  const auto d = display_requests(header);
  ASSERT_EQ(d.size(), 3u);
  ASSERT_EQ(d[0]->args.size(), 3u);
  EXPECT_EQ(d[0]->args[0].text, "tiny.0001.tif");
  EXPECT_EQ(d[0]->args[1].text, "tiff");
  EXPECT_EQ(d[0]->args[2].text, "rgba");
  ASSERT_FALSE(d[1]->args.empty());
  EXPECT_EQ(d[1]->args[0].text, "rgba");
  EXPECT_EQ(numbers_after(*d[1], 1), (std::vector<double>{255, 0, 255, 0.5}));
  const std::vector<double> e = numbers_after(*d[2], 0);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], 1.0);
  EXPECT_FLOAT_EQ(float(e[1]), 2.2f);
  // The text as written, as docs/groom.md shows it.
  const std::string text = read(dir.path / "tiny.0001.rib");
  EXPECT_NE(text.find("Display \"tiny.0001.tif\" \"tiff\" \"rgba\"\n  Quantize \"rgba\" 255 0 255 "
                      "0.5\n  Exposure 1 2.2\n"),
            std::string::npos)
      << text.substr(0, 400);
}

TEST(RibgenDisplay, TheObjectSetsEveryPart) {
  struct Case {
    json display;
    std::vector<std::string> names;  // Display name type mode
    std::vector<double> quantize;    // one min max ditheramplitude
    double gamma;
  };
  const Case cases[] = {
      {{{"file", "out/NAME.####.exr"}, {"driver", "openexr"}, {"quantize", "float"}, {"gamma", 1}},
       {"out/tiny.0001.exr", "openexr", "rgba"},
       {0, 0, 0, 0},
       1.0},
      {{{"quantize", 16}, {"mode", "rgb"}},
       {"tiny.0001.tif", "tiff", "rgb"},
       {65535, 0, 65535, 0.5},
       2.2},
      {{{"quantize", 8}, {"gamma", 1.8}, {"driver", "it"}},
       {"tiny.0001.tif", "it", "rgba"},
       {255, 0, 255, 0.5},
       1.8},
      {"NAME_beauty.####.tif", {"tiny_beauty.0001.tif", "tiff", "rgba"}, {255, 0, 255, 0.5}, 2.2},
  };
  for (const Case& c : cases) {
    TempDir dir;
    write_frame1(tiny_groom(dir.path, [&](json& g) { g["display"] = c.display; }), dir.path);
    const auto header = before_world(requests(dir.path / "tiny.0001.rib"));
    const auto d = display_requests(header);
    ASSERT_EQ(d.size(), 3u) << c.display.dump();
    ASSERT_EQ(d[0]->args.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i)
      EXPECT_EQ(d[0]->args[i].text, c.names[i]) << c.display.dump();
    EXPECT_EQ(d[1]->args.at(0).text, "rgba");
    EXPECT_EQ(numbers_after(*d[1], 1), c.quantize) << c.display.dump();
    const std::vector<double> e = numbers_after(*d[2], 0);
    ASSERT_EQ(e.size(), 2u);
    EXPECT_EQ(e[0], 1.0);
    EXPECT_FLOAT_EQ(float(e[1]), float(c.gamma)) << c.display.dump();
  }
}

TEST(RibgenDisplay, ShadowPassesKeepTheirDepthUnencoded) {
  TempDir dir;
  write_frame1(tiny_groom(dir.path,
                          [](json& g) {
                            four_lights(g);
                            g["display"] = {{"quantize", 16}, {"gamma", 2.4}};
                          }),
               dir.path, [](RibgenOptions& o) { o.shadows = true; });
  ASSERT_EQ(named(requests(dir.path / "tiny.0001.rib"), "Exposure").size(), 1u);
  for (const char* light : {"key", "rim"}) {
    const auto pass = requests(dir.path / ("tiny.0001.shadow_" + std::string(light) + ".rib"));
    EXPECT_TRUE(named(pass, "Quantize").empty()) << light;
    EXPECT_TRUE(named(pass, "Exposure").empty()) << light;
    const auto display = named(pass, "Display");
    ASSERT_EQ(display.size(), 1u);
    EXPECT_EQ(display[0]->args.at(1).text, "shadow");
    EXPECT_EQ(display[0]->args.at(2).text, "z");
  }
}

TEST(RibgenDisplay, AHeaderOfTheStudiosWritesItsOwn) {
  TempDir dir;
  const fs::path header = dir.path / "header.rib";
  std::ofstream(header) << "Display \"studio.tif\" \"tiff\" \"rgb\"\nFormat 32 24 1\nWorldBegin\n";
  write_frame1(tiny_groom(dir.path,
                          [&](json& g) {
                            g["header"] = header.string();
                            g["display"] = {{"gamma", 1}, {"quantize", "float"}};
                          }),
               dir.path);
  const auto rs = requests(dir.path / "tiny.0001.rib");
  ASSERT_EQ(named(rs, "Display").size(), 1u);
  EXPECT_EQ(named(rs, "Display")[0]->args.at(0).text, "studio.tif");
  EXPECT_TRUE(named(rs, "Quantize").empty());
  EXPECT_TRUE(named(rs, "Exposure").empty());
}

preview::Image render(const fs::path& rib, preview::PreviewStats& stats) {
  preview::PreviewOptions o;
  o.procedural_path = std::string(FEATHERS_BINARY_DIR) + "/dso";
  o.samples = 4;
  preview::Image image;
  std::string error;
  EXPECT_TRUE(preview::render_preview(rib.string(), o, image, stats, error)) << error;
  return image;
}

TEST(RibgenShadows, ThePreviewRendersShadowedLightsAsUnshadowed) {
  TempDir with, without;
  write_frame1(tiny_groom(with.path, [](json& g) { four_lights(g); }), with.path,
               [](RibgenOptions& o) { o.shadows = true; });
  write_frame1(tiny_groom(without.path, [](json& g) { four_lights(g); }), without.path);
  preview::PreviewStats s1, s2;
  const preview::Image a = render(with.path / "tiny.0001.rib", s1);
  const preview::Image b = render(without.path / "tiny.0001.rib", s2);
  EXPECT_TRUE(s1.warnings.empty()) << s1.warnings.at(0);
  EXPECT_GT(s1.curves, 0u);
  ASSERT_EQ(a.rgba.size(), b.rgba.size());
  EXPECT_EQ(a.rgba, b.rgba);
  double sum = 0.0;
  for (float v : a.rgba) sum += v;
  EXPECT_GT(sum, 0.0) << "the frame is lit";
}

TEST(RibgenShading, RisBindsTheHairBxdfAndPxrLights) {
  TempDir dir;
  const std::string groom = tiny_groom(dir.path, [](json& g) {
    four_lights(g);
    g["shading"] = {{"mode", "ris"}};
    g["systems"][0]["shading"] = {{"Kd", 0.7}, {"Ks", 0.2}};
  });
  write_frame1(groom, dir.path);
  const auto rs = requests(dir.path / "tiny.0001.0_0.rib");
  EXPECT_TRUE(named(rs, "Surface").empty());
  const RibRequest& pattern = *named(rs, "Pattern").at(0);
  EXPECT_EQ(pattern.args.at(0).text, "PxrPrimvar");
  EXPECT_EQ(param(pattern, "string varname")->strings.at(0), "Cs");
  EXPECT_EQ(param(pattern, "string type")->strings.at(0), "color");
  const RibRequest& bxdf = *named(rs, "Bxdf").at(0);
  EXPECT_EQ(bxdf.args.at(0).text, "PxrMarschnerHair");
  ASSERT_NE(param(bxdf, "reference color diffuseColor"), nullptr);
  EXPECT_EQ(param(bxdf, "reference color diffuseColor")->strings.at(0),
            pattern.args.at(1).text + ":resultRGB");
  EXPECT_FLOAT_EQ(float(param(bxdf, "float diffuseGain")->numbers.at(0)), 0.7f);
  EXPECT_FLOAT_EQ(float(param(bxdf, "float specularGainR")->numbers.at(0)), 0.2f);

  const auto frame = requests(dir.path / "tiny.0001.rib");
  EXPECT_TRUE(named(frame, "LightSource").empty());
  EXPECT_TRUE(named(frame, "Surface").empty());
  const auto lights = named(frame, "Light");
  ASSERT_EQ(lights.size(), 4u);
  EXPECT_EQ(lights[0]->args.at(0).text, "PxrDistantLight");
  EXPECT_EQ(lights[0]->args.at(1).text, "key");
  EXPECT_EQ(lights[1]->args.at(0).text, "PxrDiskLight");
  EXPECT_EQ(lights[2]->args.at(0).text, "PxrSphereLight");
  EXPECT_EQ(lights[3]->args.at(0).text, "PxrDomeLight");
  EXPECT_EQ(named(frame, "Bxdf").at(0)->args.at(0).text, "PxrDiffuse");
  EXPECT_EQ(named(frame, "Hider").at(0)->args.at(0).text, "raytrace");
  EXPECT_EQ(named(frame, "Integrator").at(0)->args.at(0).text, "PxrPathTracer");
}

std::string groom_error(const std::function<void(json&)>& edit) {
  TempDir dir;
  try {
    read_groom(tiny_groom(dir.path, edit));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RibgenShading, BadGroomKeysAreNamed) {
  EXPECT_NE(groom_error([](json& g) { g["shading"] = {{"mode", "reyes"}}; }).find("shading.mode"),
            std::string::npos);
  EXPECT_NE(groom_error([](json& g) { g["systems"][0]["shading"] = {{"Kdd", 1}}; })
                .find("systems[0].shading.Kdd: unknown key (did you mean \"Kd\"?)"),
            std::string::npos);
  EXPECT_NE(groom_error([](json& g) { g["systems"][0]["shading"] = {{"roughness", 0}}; })
                .find("roughness"),
            std::string::npos);
  EXPECT_NE(groom_error([](json& g) { g["shadows"] = {{"resolution", 8}}; })
                .find("shadows.resolution"),
            std::string::npos);
  EXPECT_NE(groom_error([](json& g) {
              g["lights"] = json::array({{{"type", "spot"}, {"cone_angle", 10}, {"cone_delta", 20}}});
            }).find("lights[0].cone_delta"),
            std::string::npos);
  EXPECT_NE(groom_error([](json& g) {
              g["lights"] = json::array({{{"name", "a"}}, {{"name", "a"}}});
            }).find("lights[1].name"),
            std::string::npos);
  EXPECT_EQ(groom_error([](json& g) { four_lights(g); }), "");
}

}  // namespace

// ---------------------------------------------------------------------------
// Driver names per renderer family (renderer_family.h): a portable driver
// in the groom, written as the named renderers call it.

TEST(RendererFamily, PortableDriversAndShadowMapsByFamily) {
  using F = RendererFamily;
  struct Row {
    F family;
    const char *tiff, *exr, *framebuffer, *depth, *deep, *deep_mode;
  };
  const Row rows[] = {
      {F::kAny, "tiff", "", "framebuffer", "shadow", "deepshad", "deepopacity"},
      {F::kPRMan, "tiff", "openexr", "it", "shadow", "deepshad", "deepopacity"},
      {F::k3Delight, "tiff", "exr", "idisplay", "shadowmap", "dsm", "rgbaz"},
      {F::kAqsis, "tiff", "exr", "framebuffer", "shadow", "", ""},
  };
  for (const Row& r : rows) {
    const std::string name = renderer_family_name(r.family);
    F parsed = F::kAny;
    ASSERT_TRUE(parse_renderer_family(name, parsed));
    EXPECT_EQ(parsed, r.family);
    std::string why;
    EXPECT_EQ(display_driver("tiff", r.family, &why), r.tiff) << name;
    EXPECT_EQ(display_driver("exr", r.family, &why), r.exr) << name;
    EXPECT_EQ(display_driver("framebuffer", r.family, &why), r.framebuffer) << name;
    EXPECT_EQ(display_driver("d_custom", r.family, &why), "d_custom") << "own names as given";
    EXPECT_EQ(shadow_display(false, r.family, &why).driver, r.depth) << name;
    EXPECT_EQ(shadow_display(false, r.family, &why).mode, "z") << name;
    EXPECT_EQ(shadow_display(true, r.family, &why).driver, r.deep) << name;
    EXPECT_EQ(shadow_display(true, r.family, &why).mode, r.deep_mode) << name;
  }
  std::string why;
  EXPECT_TRUE(display_driver("exr", F::kAny, &why).empty());
  EXPECT_NE(why.find("openexr"), std::string::npos) << why;
  F f;
  EXPECT_FALSE(parse_renderer_family("renderman", f));
}

TEST(RendererFamily, TheGroomAndTheOptionNameTheDrivers) {
  {
    TempDir dir;
    write_frame1(tiny_groom(dir.path,
                            [](json& g) {
                              g["renderer"] = "prman";
                              g["display"] = {{"file", "NAME.####.exr"}, {"driver", "exr"}};
                            }),
                 dir.path);
    const auto header = before_world(requests(dir.path / "tiny.0001.rib"));
    const auto d = display_requests(header);
    ASSERT_EQ(d.size(), 3u);
    EXPECT_EQ(d[0]->args.at(1).text, "openexr");
  }
  {
    // The option replaces the groom's family, shadow passes included.
    TempDir dir;
    write_frame1(tiny_groom(dir.path,
                            [](json& g) {
                              g["renderer"] = "prman";
                              g["display"] = {{"driver", "exr"}};
                              g["shadows"] = {{"enabled", true}, {"deep", true}};
                            }),
                 dir.path, [](RibgenOptions& o) { o.renderer = "3delight"; });
    const auto header = before_world(requests(dir.path / "tiny.0001.rib"));
    const auto d = display_requests(header);
    EXPECT_EQ(d.at(0)->args.at(1).text, "exr");
    const auto pass = requests(dir.path / "tiny.0001.shadow_light0.rib");
    const RibRequest& s = *named(pass, "Display").at(0);
    EXPECT_EQ(s.args.at(1).text, "dsm");
    EXPECT_EQ(s.args.at(2).text, "rgbaz");
  }
}

TEST(RendererFamily, ADriverTheFamilyLacksIsAnErrorBeforeAnythingIsWritten) {
  auto refused = [](const std::function<void(json&)>& edit,
                    const std::function<void(RibgenOptions&)>& options, const char* what) {
    TempDir dir;
    const std::string groom = tiny_groom(dir.path, edit);
    RibgenOptions o;
    o.out_dir = dir.path.string();
    options(o);
    try {
      Generator gen(read_groom(groom), o);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir.path / "tiny.0001.rib"));
  };
  refused([](json& g) { g["display"] = {{"driver", "exr"}}; }, [](RibgenOptions&) {},
          "display.driver: the driver \"exr\" has no name every renderer knows");
  refused([](json& g) { g["shadows"] = {{"enabled", true}, {"deep", true}}; },
          [](RibgenOptions& o) { o.renderer = "aqsis"; }, "shadows: aqsis writes no deep shadow");
  refused([](json&) {}, [](RibgenOptions& o) { o.renderer = "renderman"; },
          "expected any, prman, 3delight or aqsis");
  TempDir dir;
  try {
    read_groom(tiny_groom(dir.path, [](json& g) { g["renderer"] = "maya"; }));
    ADD_FAILURE() << "an unknown renderer was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("renderer: expected \"any\""), std::string::npos) << e.what();
  }
}
