// Tests of the preview: the camera's culling and detail, the rasteriser,
// the RIB reading (unknown requests, culled archives, motion blocks,
// errors), the image encoders, and golden images of small renders through
// the real feather_detail.so.
//
// Golden images are tests/golden/preview/<name>.exr, compared per channel
// with a tolerance (mean absolute difference < 1e-3, largest < 0.05), not
// byte for byte. Set FEATHERS_UPDATE_GOLDEN=1 to (re)write them.
#include "feathers/preview/preview.h"

#include "dso_support.h"
#include "feathers/frames/generator.h"
#include "feathers/io/groom.h"
#include "feathers/io/output_file.h"
#include "golden_support.h"

#include <ImfRgbaFile.h>
#include <ImfStdIO.h>
#include <gtest/gtest.h>
#include <zlib.h>
#include <glm/gtc/matrix_transform.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using namespace feathers::preview;

std::string dso_folder() {
  const std::string p = FEATHERS_DSO_PATH;
  return p.substr(0, p.rfind('/'));
}

/// The folder holding this process's temporary files, removed at exit.
const std::string& temp_root() {
  struct Root {
    std::string path;
    Root() {
      const char* base = std::getenv("TMPDIR");
      path = std::string(base ? base : "/tmp") + "/feathers_preview_" + std::to_string(::getpid());
    }
    ~Root() {
      const std::string cmd = "rm -rf '" + path + "'";
      if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "cannot remove %s\n", path.c_str());
    }
  };
  static const Root root;
  return root.path;
}

/// A fresh folder under the process's temporary folder.
std::string temp_dir(const std::string& name) {
  const std::string dir = temp_root() + "/" + name;
  const std::string cmd = "mkdir -p '" + dir + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return dir;
}

void write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read(const std::string& path) {
  std::string text;
  feathers::read_file(path, text);
  return text;
}

bool render(const std::string& path, Image& image, PreviewStats& stats, std::string& error,
            int width = 0, int height = 0, int samples = 16) {
  PreviewOptions o;
  o.procedural_path = dso_folder();
  o.width = width;
  o.height = height;
  o.samples = samples;
  return render_preview(path, o, image, stats, error);
}

/// A camera 8 units above the x-z plane looking down -y, world z up the
/// image, and a key light.
const char* kHeader =
    "Format 64 48 1\n"
    "Projection \"perspective\" \"fov\" [40]\n"
    "Transform [1 0 0 0  0 0 -1 0  0 1 0 0  0 -1.5 8 1]\n"
    "WorldBegin\n"
    "LightSource \"ambientlight\" 1 \"intensity\" [0.1]\n"
    "LightSource \"distantlight\" 2 \"intensity\" [1] \"from\" [1 4 2] \"to\" [0 0 0]\n";

// ---------------------------------------------------------------------------
// Camera

Camera square_camera() {
  Camera c;
  c.width = c.height = 100;
  c.perspective = true;
  c.fov = 90;  // tan(45) = 1: the screen [-1, 1] spans x/z in [-1, 1]
  c.finish();
  return c;
}

TEST(PreviewCamera, DefaultScreenWindowFollowsTheAspectRatio) {
  Camera c;
  c.width = 640;
  c.height = 480;
  c.finish();
  EXPECT_FLOAT_EQ(c.screen[0], -4.0f / 3.0f);
  EXPECT_FLOAT_EQ(c.screen[3], 1.0f);
  c.width = 480;
  c.height = 640;
  c.finish();
  EXPECT_FLOAT_EQ(c.screen[0], -1.0f);
  EXPECT_FLOAT_EQ(c.screen[3], 4.0f / 3.0f);
}

TEST(PreviewCamera, RasterOfTheScreenCorners) {
  const Camera c = square_camera();
  // (1, 1, 1) is the top-right screen corner: raster (100, 0).
  const glm::vec3 r = c.to_raster({1, 1, 1});
  EXPECT_NEAR(r.x, 100.0f, 1e-4f);
  EXPECT_NEAR(r.y, 0.0f, 1e-4f);
  // (-1, -1, 2): screen (-0.5, -0.5), raster (25, 75).
  const glm::vec3 s = c.to_raster({-1, -1, 2});
  EXPECT_NEAR(s.x, 25.0f, 1e-4f);
  EXPECT_NEAR(s.y, 75.0f, 1e-4f);
}

TEST(PreviewCamera, DetailIsTheRasterAreaOfTheBound) {
  const Camera c = square_camera();
  const glm::mat4 I(1.0f);
  // At z = 2 the box [-1, 1]^2 spans raster 25..75: 50 x 50.
  const float flat[6] = {-1, 1, -1, 1, 2, 2};
  EXPECT_NEAR(c.detail(I, flat), 2500.0f, 1e-2f);
  // From z = 1 to 2 the near face spans the whole screen: 100 x 100.
  const float deep[6] = {-1, 1, -1, 1, 1, 2};
  EXPECT_NEAR(c.detail(I, deep), 10000.0f, 1e-2f);
  // Not clipped to the screen: at z = 1 the box [-2, 2]^2 spans 200 x 200.
  const float wide[6] = {-2, 2, -2, 2, 1, 1};
  EXPECT_NEAR(c.detail(I, wide), 40000.0f, 1e-1f);
  // Through the eye plane: RI_INFINITY.
  const float through[6] = {-1, 1, -1, 1, -1, 1};
  EXPECT_EQ(c.detail(I, through), 1.0e38f);
  // Under a transform: the flat box moved 2 further away halves each side.
  const glm::mat4 T = glm::translate(I, glm::vec3(0, 0, 2));
  EXPECT_NEAR(c.detail(T, flat), 625.0f, 1e-2f);
}

TEST(PreviewCamera, VisibleUnlessWhollyOutsideOnePlane) {
  const Camera c = square_camera();
  const glm::mat4 I(1.0f);
  const float in[6] = {-0.5f, 0.5f, -0.5f, 0.5f, 2, 3};
  const float behind[6] = {-1, 1, -1, 1, -3, -2};
  const float right[6] = {3, 4, -1, 1, 1, 2};        // x > z everywhere
  const float straddle[6] = {0.5f, 4, -1, 1, 1, 2};  // half in
  const float around_eye[6] = {-1, 1, -1, 1, -1, 1};
  EXPECT_TRUE(c.visible(I, in));
  EXPECT_FALSE(c.visible(I, behind));
  EXPECT_FALSE(c.visible(I, right));
  EXPECT_TRUE(c.visible(I, straddle));
  EXPECT_TRUE(c.visible(I, around_eye));
}

// ---------------------------------------------------------------------------
// Rasteriser

void quad(DrawList& d, float x0, float y0, float x1, float y1, float z, float r, float g, float b,
          bool skin = false) {
  const auto a = d.add_vertex({x0, y0, 1.0f / z, r, g, b});
  const auto bb = d.add_vertex({x1, y0, 1.0f / z, r, g, b});
  const auto c = d.add_vertex({x1, y1, 1.0f / z, r, g, b});
  const auto e = d.add_vertex({x0, y1, 1.0f / z, r, g, b});
  d.add_triangle(a, bb, c, skin);
  d.add_triangle(a, c, e, skin);
  d.end_group();
}

TEST(PreviewRaster, APixelSquareCoversItsPixelOnly) {
  DrawList d;
  quad(d, 0, 0, 1, 1, 1, 0.5f, 0.25f, 1);
  Image im;
  RasterOptions o;
  o.width = o.height = 2;
  rasterize(d, o, im);
  EXPECT_FLOAT_EQ(im.at(0, 0)[0], 0.5f);
  EXPECT_FLOAT_EQ(im.at(0, 0)[1], 0.25f);
  EXPECT_FLOAT_EQ(im.at(0, 0)[3], 1.0f);
  for (auto [x, y] : {std::pair{1, 0}, {0, 1}, {1, 1}}) EXPECT_EQ(im.at(x, y)[3], 0.0f);
}

TEST(PreviewRaster, CoverageIsAntiAliased) {
  DrawList d;
  quad(d, 0, 0, 0.5f, 1, 1, 1, 1, 1);   // half of pixel (0, 0)
  quad(d, 1, 0, 1.25f, 1, 1, 1, 1, 1);  // a quarter of pixel (1, 0)
  Image im;
  RasterOptions o;
  o.width = 2;
  o.height = 1;
  o.samples = 64;
  rasterize(d, o, im);
  EXPECT_NEAR(im.at(0, 0)[3], 0.5f, 1.0f / 16);
  EXPECT_NEAR(im.at(1, 0)[3], 0.25f, 1.0f / 16);
  EXPECT_FLOAT_EQ(im.at(0, 0)[0], im.at(0, 0)[3]);  // premultiplied white
}

TEST(PreviewRaster, NearestWinsWhateverTheOrder) {
  for (int order = 0; order < 2; ++order) {
    DrawList d;
    if (order == 0) quad(d, 0, 0, 4, 4, 2.0f, 1, 0, 0);
    quad(d, 0, 0, 4, 4, 1.0f, 0, 1, 0);  // nearer
    if (order == 1) quad(d, 0, 0, 4, 4, 2.0f, 1, 0, 0);
    Image im;
    RasterOptions o;
    o.width = o.height = 4;
    rasterize(d, o, im);
    EXPECT_FLOAT_EQ(im.at(2, 2)[0], 0.0f) << "order " << order;
    EXPECT_FLOAT_EQ(im.at(2, 2)[1], 1.0f) << "order " << order;
  }
}

TEST(PreviewRaster, SameImageForAnyThreadCountAndTileSize) {
  DrawList d;
  for (int i = 0; i < 200; ++i) {
    const float x = float((i * 37) % 61), y = float((i * 53) % 47);
    const auto a = d.add_vertex({x, y, 1.0f / (1 + float(i % 7)), 1, 0.5f, 0});
    const auto b = d.add_vertex({x + 9.3f, y + 2.1f, 0.3f, 0, 1, 0.5f});
    const auto c = d.add_vertex({x + 1.7f, y + 11.9f, 0.6f, 0.5f, 0, 1});
    d.add_triangle(a, b, c);
    d.end_group();
  }
  RasterOptions o;
  o.width = 64;
  o.height = 48;
  Image one, many, small;
  rasterize(d, o, one);
  o.threads = 3;
  rasterize(d, o, many);
  o.tile = 8;
  rasterize(d, o, small);
  EXPECT_EQ(one.rgba, many.rgba);
  EXPECT_EQ(one.rgba, small.rgba);
}

TEST(PreviewRaster, CoverageSumsToTheTriangleArea) {
  // Seeded random triangles, each alone: the alpha of the image adds up to
  // the triangle's area (clipped by nothing: they lie inside the image).
  std::uint32_t seed = 12345u;
  auto rnd = [&seed] {
    seed = seed * 1664525u + 1013904223u;
    return float(seed >> 8) / float(1u << 24);
  };
  for (int k = 0; k < 20; ++k) {
    DrawList d;
    const float ax = 4 + 56 * rnd(), ay = 4 + 40 * rnd();
    const float bx = 4 + 56 * rnd(), by = 4 + 40 * rnd();
    const float cx = 4 + 56 * rnd(), cy = 4 + 40 * rnd();
    const double area = 0.5 * std::fabs(double((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)));
    if (area < 50) continue;
    d.add_triangle(d.add_vertex({ax, ay, 1, 1, 1, 1}), d.add_vertex({bx, by, 1, 1, 1, 1}),
                   d.add_vertex({cx, cy, 1, 1, 1, 1}));
    d.end_group();
    Image im;
    RasterOptions o;
    o.width = 64;
    o.height = 48;
    rasterize(d, o, im);
    double sum = 0;
    for (std::size_t i = 3; i < im.rgba.size(); i += 4) sum += im.rgba[i];
    EXPECT_NEAR(sum, area, 0.02 * area + 1.0) << "triangle " << k;
  }
}

TEST(PreviewRaster, SkinSamplesAreCountedPerPixel) {
  // Skin over [0, 8) x [0, 4) at z = 2; in front of it, at z = 1, a feather
  // over [0, 4.5) x [0, 2) and, over nothing, one over [8, 10) x [0, 2).
  DrawList d;
  quad(d, 0, 0, 8, 4, 2.0f, 0, 0, 1, /*skin=*/true);
  quad(d, 0, 0, 4.5f, 2, 1.0f, 1, 1, 1);
  quad(d, 8, 0, 10, 2, 1.0f, 1, 1, 1);
  RasterOptions o;
  o.width = 12;
  o.height = 6;
  o.samples = 16;
  Image plain, counted;
  Coverage c;
  rasterize(d, o, plain);
  rasterize(d, o, counted, &c);
  EXPECT_EQ(plain.rgba, counted.rgba) << "counting does not change the image";
  ASSERT_EQ(c.width, 12);
  ASSERT_EQ(c.height, 6);
  ASSERT_EQ(c.covered.size(), 72u);
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 12; ++x) {
      const std::size_t i = c.index(x, y);
      const bool on_skin = x < 8 && y < 4, on_feather = (x < 5 || (x >= 8 && x < 10)) && y < 2;
      EXPECT_EQ(c.covered[i], on_skin || on_feather ? 16 : 0) << x << ", " << y;
      if (x == 4 && y < 2) {
        // Half feather, half skin: every sample is one or the other.
        EXPECT_GT(c.skin[i], 3) << x << ", " << y;
        EXPECT_LT(c.skin[i], 13) << x << ", " << y;
        EXPECT_NEAR(counted.at(x, y)[2], 1.0f, 1e-6f) << "blue either way";
        EXPECT_NEAR(counted.at(x, y)[0], 1.0f - float(c.skin[i]) / 16.0f, 1e-6f);
      } else {
        EXPECT_EQ(c.skin[i], on_feather || !on_skin ? 0 : 16) << x << ", " << y;
      }
    }
}

TEST(PreviewRaster, SkinCountsAreTheSameForAnyThreadCountAndTileSize) {
  DrawList d;
  for (int i = 0; i < 300; ++i) {
    const float x = float((i * 37) % 61), y = float((i * 53) % 47);
    const auto a = d.add_vertex({x, y, 1.0f / (1 + float(i % 7)), 1, 0.5f, 0});
    const auto b = d.add_vertex({x + 9.3f, y + 2.1f, 0.3f, 0, 1, 0.5f});
    const auto c = d.add_vertex({x + 1.7f, y + 11.9f, 0.6f, 0.5f, 0, 1});
    d.add_triangle(a, b, c, i % 3 == 0);
    d.end_group();
  }
  RasterOptions o;
  o.width = 64;
  o.height = 48;
  Image image;
  Coverage one, many, small;
  rasterize(d, o, image, &one);
  o.threads = 3;
  rasterize(d, o, image, &many);
  o.tile = 8;
  rasterize(d, o, image, &small);
  EXPECT_EQ(one.covered, many.covered);
  EXPECT_EQ(one.skin, many.skin);
  EXPECT_EQ(one.covered, small.covered);
  EXPECT_EQ(one.skin, small.skin);
  std::size_t covered = 0, skin = 0;
  for (std::size_t i = 0; i < one.covered.size(); ++i) {
    EXPECT_LE(one.skin[i], one.covered[i]);
    covered += one.covered[i];
    skin += one.skin[i];
  }
  EXPECT_GT(skin, 0u);
  EXPECT_LT(skin, covered);
}

// ---------------------------------------------------------------------------
// RIB reading

TEST(PreviewRib, UnknownRequestsAreReportedOnceAndSkipped) {
  const std::string dir = temp_dir("unknown");
  write(dir + "/a.rib",
        std::string(kHeader) +
            "Frobnicate 1 2 3\nFrobnicate \"x\"\nGeneralPolygon [3] \"P\" [0 0 0 1 0 0 0 1 0]\n"
            "Frobnicate\nWorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/a.rib", im, st, error)) << error;
  int frob = 0, gp = 0;
  for (const std::string& w : st.warnings) {
    frob += w.find("Frobnicate") != std::string::npos;
    gp += w.find("GeneralPolygon") != std::string::npos;
  }
  EXPECT_EQ(frob, 1);
  EXPECT_EQ(gp, 1);
  ASSERT_FALSE(st.warnings.empty());
  EXPECT_NE(st.warnings[0].find("a.rib:7:"), std::string::npos) << st.warnings[0];
}

TEST(PreviewRib, OffScreenArchivesAreNeverOpened) {
  const std::string dir = temp_dir("culling");
  write(dir + "/on.rib", "Sphere 0.5 -0.5 0.5 360\n");
  // off.rib does not even exist: looking for it would warn.
  write(dir + "/frame.rib",
        std::string(kHeader) + "Option \"searchpath\" \"string archive\" [\"" + dir +
            "\"]\n"
            "Procedural \"DelayedReadArchive\" [\"on.rib\"] [-0.5 0.5 -0.5 0.5 -0.5 0.5]\n"
            "Procedural \"DelayedReadArchive\" [\"off.rib\"] [20 21 -0.5 0.5 -0.5 0.5]\n"
            "Procedural \"DelayedReadArchive\" [\"off.rib\"] [-0.5 0.5 9 10 -0.5 0.5]\n"
            "WorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_EQ(st.archives_opened, 1u);
  EXPECT_EQ(st.archives_culled, 2u);
  ASSERT_EQ(st.opened.size(), 1u);
  EXPECT_EQ(st.opened[0], dir + "/on.rib");
  EXPECT_TRUE(st.warnings.empty()) << st.warnings[0];
  EXPECT_GT(st.triangles, 0u);
}

TEST(PreviewRib, OffScreenProceduralsAreNeverConverted) {
  const std::string dir = temp_dir("proc");
  const std::string payload = read(std::string(FEATHERS_GOLDEN_DIR) + "/bent.payload");
  ASSERT_FALSE(payload.empty());
  write(dir + "/frame.rib", std::string(kHeader) +
                                "Procedural \"DynamicLoad\" [\"feather_detail\" \"" + payload +
                                "\"] [-2 2 -1 1 -1 4]\n"
                                "Procedural \"DynamicLoad\" [\"feather_detail\" \"" +
                                payload + "\"] [40 44 -1 1 -1 4]\nWorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_EQ(st.procedurals, 1u);
  EXPECT_EQ(st.procedurals_culled, 1u);
  EXPECT_GT(st.curves, 2u);
}

// Procedural2 "DynamicLoad", with either bounder, draws what the classic
// call draws, and is culled by its bound the same way.
TEST(PreviewRib, Procedural2DrawsWhatDynamicLoadDraws) {
  const std::string dir = temp_dir("proc2");
  const std::string payload = read(std::string(FEATHERS_GOLDEN_DIR) + "/bent.payload");
  ASSERT_FALSE(payload.empty());
  const std::string bound = "[-2 2 -1 1 -1 4]";
  const std::string off = "[40 44 -1 1 -1 4]";
  const std::string p2 = "\"string dsoname\" [\"feather_detail\"] \"string payload\" [\"" + payload + "\"]";
  write(dir + "/classic.rib", std::string(kHeader) + "Procedural \"DynamicLoad\" [\"feather_detail\" \"" +
                                  payload + "\"] " + bound + "\nWorldEnd\n");
  write(dir + "/simple.rib", std::string(kHeader) + "Procedural2 \"DynamicLoad\" \"SimpleBound\" " + p2 +
                                 " \"float[6] bound\" " + bound + "\n" +
                                 "Procedural2 \"DynamicLoad\" \"SimpleBound\" " + p2 +
                                 " \"float[6] bound\" " + off + "\nWorldEnd\n");
  write(dir + "/dso.rib", std::string(kHeader) + "Procedural2 \"DynamicLoad\" \"DSOBound\" " + p2 +
                              "\nWorldEnd\n");
  Image classic, simple, dso;
  PreviewStats sc, ss, sd;
  std::string error;
  ASSERT_TRUE(render(dir + "/classic.rib", classic, sc, error)) << error;
  ASSERT_TRUE(render(dir + "/simple.rib", simple, ss, error)) << error;
  ASSERT_TRUE(render(dir + "/dso.rib", dso, sd, error)) << error;
  for (const PreviewStats* st : {&sc, &ss, &sd}) {
    EXPECT_TRUE(st->warnings.empty()) << st->warnings[0];
    EXPECT_EQ(st->procedurals, 1u);
  }
  EXPECT_EQ(ss.procedurals_culled, 1u);
  EXPECT_GT(sc.curves, 2u);
  EXPECT_EQ(ss.curves, sc.curves);
  EXPECT_EQ(simple.rgba, classic.rgba);
  // The DSO's Bound is set_bound, tighter or looser than the one written,
  // so the detail (and the barbs kept) may differ; the feather is drawn.
  EXPECT_GT(sd.curves, 2u);
}

TEST(PreviewRib, MalformedProcedural2IsReportedAndSkipped) {
  const std::string dir = temp_dir("proc2bad");
  write(dir + "/frame.rib", std::string(kHeader) +
                                "Procedural2 \"DynamicLoad\" \"SimpleBound\" \"string payload\" [\"x\"]\n"
                                "Procedural2 \"RunProgram\" \"SimpleBound\"\nWorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  ASSERT_EQ(st.warnings.size(), 2u);
  EXPECT_NE(st.warnings[0].find("dsoname"), std::string::npos) << st.warnings[0];
  EXPECT_NE(st.warnings[1].find("\"RunProgram\""), std::string::npos) << st.warnings[1];
  EXPECT_EQ(st.procedurals, 0u);
}

TEST(PreviewRib, SmallerOnScreenMeansFewerBarbs) {
  const std::string dir = temp_dir("lod");
  const std::string payload = read(std::string(FEATHERS_GOLDEN_DIR) + "/high_detail.payload");
  write(dir + "/frame.rib", std::string(kHeader) +
                                "Procedural \"DynamicLoad\" [\"feather_detail\" \"" + payload +
                                "\"] [-3 3 -3 3 -3 6]\nWorldEnd\n");
  Image im;
  PreviewStats big, small;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, big, error, 640, 480)) << error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, small, error, 2, 2)) << error;
  EXPECT_LT(small.curves, big.curves);
}

TEST(PreviewRib, OnlyTheFirstMotionSampleIsDrawn) {
  const std::string dir = temp_dir("motion");
  write(dir + "/frame.rib",
        std::string(kHeader) +
            "MotionBegin [0 1]\n"
            "Curves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 0 0 0 1] \"constantwidth\" [0.1]\n"
            "Curves \"linear\" [2] \"nonperiodic\" \"P\" [1 0 0 1 0 1] \"constantwidth\" [0.1]\n"
            "MotionEnd\nWorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_EQ(st.curves, 1u);
}

TEST(PreviewRib, ProceduralsInMotionGiveTheirFirstSample) {
  const std::string dir = temp_dir("dso_motion");
  const std::string payload = read(std::string(FEATHERS_GOLDEN_DIR) + "/motion.payload");
  ASSERT_FALSE(payload.empty());
  // The bound reaches through the eye plane (y = 8): detail is RI_INFINITY.
  write(dir + "/frame.rib", std::string(kHeader) +
                                "Procedural \"DynamicLoad\" [\"feather_detail\" \"" + payload +
                                "\"] [-3 3 -3 10 -3 6]\nWorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_TRUE(st.warnings.empty()) << st.warnings[0];
  ASSERT_TRUE(dsotest::dso().is_open()) << dsotest::dso().error();
  const dsotest::Emission e = dsotest::render(payload, 1.0e38f);
  std::size_t first = 0, later = 0;
  for (const auto& c : e.curves) (c.motion_sample <= 0 ? first : later) += c.nvertices.size();
  EXPECT_GT(later, 0u) << "the payload has several motion samples";
  EXPECT_EQ(st.curves, first);
}

TEST(PreviewRib, RibbonsFaceTheirNormal) {
  const std::string dir = temp_dir("ribbon");
  // A ribbon along z at the origin, 1 wide; the camera looks down -y.
  const std::string curve =
      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [0 0 0 0 0 2] \"constantwidth\" [1] ";
  write(dir + "/facing.rib", std::string(kHeader) + curve + "\"N\" [0 1 0 0 1 0]\nWorldEnd\n");
  write(dir + "/edge.rib", std::string(kHeader) + curve + "\"N\" [1 0 0 1 0 0]\nWorldEnd\n");
  write(dir + "/camera.rib", std::string(kHeader) + curve + "\nWorldEnd\n");
  auto coverage = [&](const std::string& name) {
    Image im;
    PreviewStats st;
    std::string error;
    EXPECT_TRUE(render(dir + "/" + name, im, st, error)) << error;
    double a = 0;
    for (std::size_t i = 3; i < im.rgba.size(); i += 4) a += im.rgba[i];
    return a;
  };
  const double facing = coverage("facing.rib"), edge = coverage("edge.rib");
  EXPECT_GT(facing, 20.0);  // about 1 x 2 units at 8.2 pixels a unit
  EXPECT_LT(edge, 1e-6);    // seen edge-on
  EXPECT_NEAR(coverage("camera.rib"), facing, 0.05 * facing);
}

TEST(PreviewRib, FeatherTextureIsLookedUpAtST) {
  const std::string dir = temp_dir("texture");
  Image tex;  // left pixel red, right pixel blue
  tex.width = 2;
  tex.height = 1;
  tex.rgba = {1, 0, 0, 1, 0, 0, 1, 1};
  std::string data, error;
  ASSERT_TRUE(encode_exr(tex, data, error)) << error;
  write(dir + "/barb.exr", data);
  // Ambient light only, no ramp: Ci is the texture's colour.
  const std::string header =
      "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\n"
      "Transform [1 0 0 0  0 0 -1 0  0 1 0 0  0 -1.5 8 1]\nWorldBegin\n"
      "LightSource \"ambientlight\" 1 \"intensity\" [1]\n";
  const std::string curves =
      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [-1 0 0 -1 0 2] \"constantwidth\" [0.5] "
      "\"varying float s\" [0.1 0.1] \"varying float t\" [0.5 0.5]\n"
      "Curves \"linear\" [2] \"nonperiodic\" \"P\" [1 0 0 1 0 2] \"constantwidth\" [0.5] "
      "\"varying float s\" [0.9 0.9] \"varying float t\" [0.5 0.5]\nWorldEnd\n";
  const std::string surface =
      "Surface \"feather\" \"Kd\" [0] \"Ks\" [0] \"color tipcolor\" [1 1 1] \"string "
      "texturename\" ";
  write(dir + "/frame.rib", header + "Option \"searchpath\" \"string texture\" [\"" + dir +
                                "\"]\n" + surface + "[\"barb.tex\"]\n" + curves);
  Image im;
  PreviewStats st;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_TRUE(st.warnings.empty()) << st.warnings[0];
  // x = -1 lands on raster column 23.8, x = +1 on 40.2; z = 1 on row 28.1.
  const float* left = im.at(23, 28);
  const float* right = im.at(40, 28);
  ASSERT_GT(left[3], 0.9f);
  ASSERT_GT(right[3], 0.9f);
  EXPECT_NEAR(left[0], left[3], 1e-3f);
  EXPECT_NEAR(left[2], 0.0f, 1e-3f);
  EXPECT_NEAR(right[0], 0.0f, 1e-3f);
  EXPECT_NEAR(right[2], right[3], 1e-3f);
  // A texture that cannot be found is reported once, and the curves drawn without it.
  write(dir + "/missing.rib", header + surface + "[\"nowhere.tex\"]\n" + curves);
  ASSERT_TRUE(render(dir + "/missing.rib", im, st, error)) << error;
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_NE(st.warnings[0].find("nowhere.tex"), std::string::npos);
  EXPECT_NEAR(im.at(23, 28)[2], im.at(23, 28)[3], 1e-3f);  // white
  // Textures are read as the painted maps are, within their limits: one
  // larger than FEATHERS_MAX_MAP_TEXELS allows is refused before the
  // library reads it, and drawn without, like one that is not an image.
  ASSERT_EQ(::setenv("FEATHERS_MAX_MAP_TEXELS", "1", 1), 0);
  const bool rendered = render(dir + "/frame.rib", im, st, error);
  ASSERT_EQ(::unsetenv("FEATHERS_MAX_MAP_TEXELS"), 0);
  ASSERT_TRUE(rendered) << error;
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_NE(st.warnings[0].find("barb.tex"), std::string::npos);
  EXPECT_NEAR(im.at(23, 28)[2], im.at(23, 28)[3], 1e-3f);  // white, not red
  write(dir + "/barb.exr", "v/1\x01 not an EXR");
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_NEAR(im.at(23, 28)[2], im.at(23, 28)[3], 1e-3f);
}

TEST(PreviewRib, LightsBelongToTheAttributeState) {
  const std::string dir = temp_dir("lights");
  // Three squares in the x-z plane, left, middle and right, lit by an
  // ambient light: defined inside the first one's block, defined again
  // outside and switched off for the third.
  auto square = [](float x) {
    const std::string a = std::to_string(x - 0.5f), b = std::to_string(x + 0.5f);
    return "Polygon \"P\" [" + a + " 0 1 " + b + " 0 1 " + b + " 0 2 " + a + " 0 2]\n";
  };
  write(dir + "/frame.rib",
        "Format 64 48 1\nProjection \"perspective\" \"fov\" [40]\n"
        "Transform [1 0 0 0  0 0 -1 0  0 1 0 0  0 -1.5 8 1]\nWorldBegin\n"
        "AttributeBegin\nLightSource \"ambientlight\" 1 \"intensity\" [0.5]\n" +
            square(-2) + "AttributeEnd\n" + square(0) +
            "LightSource \"ambientlight\" \"two\" \"intensity\" [0.25]\n" + square(1.5f) +
            "Illuminate \"two\" 0\n" + square(2.6f) + "WorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  // x = -2, 0, 1.5, 2.6 at depth 8: raster columns 24 (x / (8 tan 20) + 4/3) = 15.5, 32,
  // 44.4, 53.4; z = 1.5: row 24.
  EXPECT_NEAR(im.at(15, 24)[0], 0.5f, 1e-4f);
  EXPECT_NEAR(im.at(32, 24)[0], 0.0f, 1e-4f);
  EXPECT_NEAR(im.at(32, 24)[3], 1.0f, 1e-4f);
  EXPECT_NEAR(im.at(44, 24)[0], 0.25f, 1e-4f);
  EXPECT_NEAR(im.at(53, 24)[0], 0.0f, 1e-4f);
  EXPECT_NEAR(im.at(53, 24)[3], 1.0f, 1e-4f);
}

/// One unit a pixel: an orthographic camera on a 64 x 48 screen, raster
/// (x + 32, 24 - y); world space is camera space (z forward).
const char* kUnitHeader =
    "Format 64 48 1\n"
    "Projection \"orthographic\"\n"
    "ScreenWindow -32 32 -24 24\n"
    "WorldBegin\n"
    "LightSource \"distantlight\" 1 \"intensity\" [2] \"from\" [0 0 0] \"to\" [0.3 -0.2 1]\n";

TEST(PreviewRib, ConstantSurfaceIsItsColourUnlit) {
  const std::string dir = temp_dir("constant");
  const std::string square =
      "Color [0.2 0.4 0.6]\nPolygon \"P\" [-8 -8 5  8 -8 5  8 8 5  -8 8 5]\nWorldEnd\n";
  write(dir + "/constant.rib", std::string(kUnitHeader) + "Surface \"constant\"\n" + square);
  write(dir + "/matte.rib", std::string(kUnitHeader) + "Surface \"matte\"\n" + square);
  Image constant, matte;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/constant.rib", constant, st, error)) << error;
  EXPECT_TRUE(st.warnings.empty()) << st.warnings.at(0);
  ASSERT_TRUE(render(dir + "/matte.rib", matte, st, error)) << error;
  // Raster (24 .. 40) x (16 .. 32): pixel (32, 24) is inside.
  const float* c = constant.at(32, 24);
  EXPECT_FLOAT_EQ(c[0], 0.2f);
  EXPECT_FLOAT_EQ(c[1], 0.4f);
  EXPECT_FLOAT_EQ(c[2], 0.6f);
  EXPECT_FLOAT_EQ(c[3], 1.0f);
  EXPECT_FLOAT_EQ(constant.at(24, 16)[0], 0.2f) << "the same at every vertex: not shaded";
  EXPECT_GT(std::fabs(matte.at(32, 24)[0] - 0.2f), 0.02f) << "matte is lit, constant is not";
  EXPECT_EQ(st.covered_pixels, 0u) << "counted only by the skin check";
}

/// A skin square, [-16, 16] x [-8, 8] at z = 5 (raster columns 16 .. 48,
/// rows 16 .. 32), half covered by a feather in front of it: a ribbon 16
/// wide facing the camera over x in [-16, 0], from y = -12 to 12 (rows 12
/// .. 36), four rows beyond the square above and below.
const std::string kHalfCovered = std::string(kUnitHeader) +
                                 "Surface \"matte\"\n"
                                 "Polygon \"P\" [-16 -8 5  16 -8 5  16 8 5  -16 8 5]\n"
                                 "Curves \"linear\" [2] \"nonperiodic\" \"P\" [-8 -12 4  -8 12 4] "
                                 "\"constantwidth\" [16] \"N\" [0 0 -1  0 0 -1]\n"
                                 "WorldEnd\n";

TEST(PreviewRib, SkinCheckCountsThePixelsWhereSkinShows) {
  const std::string dir = temp_dir("skin_check");
  write(dir + "/frame.rib", kHalfCovered);
  PreviewOptions o;
  o.procedural_path = dso_folder();
  o.samples = 16;
  o.skin_check = true;
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render_preview(dir + "/frame.rib", o, im, st, error)) << error;
  EXPECT_TRUE(st.warnings.empty()) << st.warnings.at(0);
  // Worked out by hand: the square is 32 x 16 = 512 pixels, the feather 16
  // x 24 = 384, of which 256 lie over the square; every pixel is wholly
  // one or the other. The creature: 512 + 128 = 640 pixels; skin shows in
  // the square's right half, 16 x 16 = 256, each with all its samples skin.
  EXPECT_EQ(st.covered_pixels, 640u);
  EXPECT_EQ(st.skin_pixels, 256u);
  EXPECT_DOUBLE_EQ(st.skin_sample_fraction, 256.0 / 640.0);
  // The skin is pure blue, unlit; the feather is shaded as before.
  const float* skin = im.at(40, 24);
  EXPECT_EQ(skin[0], 0.0f);
  EXPECT_EQ(skin[1], 0.0f);
  EXPECT_FLOAT_EQ(skin[2], 1.0f);
  EXPECT_FLOAT_EQ(skin[3], 1.0f);
  Image plain;
  PreviewStats plain_stats;
  o.skin_check = false;
  ASSERT_TRUE(render_preview(dir + "/frame.rib", o, plain, plain_stats, error)) << error;
  EXPECT_EQ(plain_stats.covered_pixels, 0u);
  EXPECT_EQ(plain_stats.skin_pixels, 0u);
  EXPECT_EQ(plain_stats.skin_sample_fraction, 0.0);
  EXPECT_NE(plain.at(40, 24)[0], 0.0f) << "without the check the skin is shaded";
  for (int y = 12; y < 36; ++y)
    for (int x = 16; x < 32; ++x)
      for (int k = 0; k < 4; ++k)
        ASSERT_EQ(im.at(x, y)[k], plain.at(x, y)[k]) << "the feather at " << x << ", " << y;

  // The same counts for any thread count.
  o.skin_check = true;
  o.threads = 3;
  PreviewStats threaded;
  Image im3;
  ASSERT_TRUE(render_preview(dir + "/frame.rib", o, im3, threaded, error)) << error;
  EXPECT_EQ(threaded.covered_pixels, st.covered_pixels);
  EXPECT_EQ(threaded.skin_pixels, st.skin_pixels);
  EXPECT_EQ(threaded.skin_sample_fraction, st.skin_sample_fraction);
  EXPECT_EQ(im3.rgba, im.rgba);
}

TEST(PreviewRib, SkinCheckOfASquareHalfCovered) {
  // The feather ends at the square's edges (y from -8 to 8): half of the
  // creature's samples are skin, and half of its pixels show it.
  const std::string dir = temp_dir("skin_half");
  std::string rib = kHalfCovered;
  rib.replace(rib.find("[-8 -12 4  -8 12 4]"), 19, "[-8 -8 4  -8 8 4]");
  write(dir + "/frame.rib", rib);
  PreviewOptions o;
  o.procedural_path = dso_folder();
  o.samples = 8;
  o.skin_check = true;
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render_preview(dir + "/frame.rib", o, im, st, error)) << error;
  EXPECT_EQ(st.covered_pixels, 512u);
  EXPECT_EQ(st.skin_pixels, 256u);
  EXPECT_DOUBLE_EQ(st.skin_sample_fraction, 0.5);
}

TEST(PreviewRib, ErrorsNameTheFileAndLine) {
  const std::string dir = temp_dir("errors");
  Image im;
  PreviewStats st;
  std::string error;
  EXPECT_FALSE(render(dir + "/missing.rib", im, st, error));
  EXPECT_NE(error.find("missing.rib: cannot read"), std::string::npos) << error;
  write(dir + "/bad.rib", "WorldBegin\nSphere 1 -1 1 360 \"unterminated\n");
  EXPECT_FALSE(render(dir + "/bad.rib", im, st, error));
  EXPECT_NE(error.find("bad.rib:2:"), std::string::npos) << error;
  // A malformed archive fails the same way, naming the archive.
  write(dir + "/outer.rib", "WorldBegin\nReadArchive \"" + dir + "/bad.rib\"\n");
  EXPECT_FALSE(render(dir + "/outer.rib", im, st, error));
  EXPECT_NE(error.find("bad.rib:2:"), std::string::npos) << error;
}

TEST(PreviewRib, MissingDsoIsWarnedAndSkipped) {
  const std::string dir = temp_dir("nodso");
  write(dir + "/frame.rib",
        std::string(kHeader) +
            "Procedural \"DynamicLoad\" [\"no_such_dso\" \"x\"] [-1 1 -1 1 -1 1]\n"
            "Procedural \"DynamicLoad\" [\"no_such_dso\" \"x\"] [-1 1 -1 1 -1 1]\n"
            "WorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_EQ(st.procedurals_failed, 2u);
  ASSERT_EQ(st.warnings.size(), 1u);
  EXPECT_NE(st.warnings[0].find("no_such_dso"), std::string::npos);
}

// ---------------------------------------------------------------------------
// Encoders

TEST(PreviewImage, PngIsValidAndDecodes) {
  Image im;
  im.width = 2;
  im.height = 1;
  im.rgba = {1, 0, 0, 1, 0.1f, 0.1f, 0.1f, 0.5f};  // premultiplied
  std::string png;
  encode_png(im, png);
  ASSERT_GT(png.size(), 8u + 25u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  // The IDAT data inflates to two filtered rows' worth: 1 + 2 * 4 bytes.
  const std::size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  const auto* b = reinterpret_cast<const unsigned char*>(png.data());
  const std::size_t len = (std::size_t(b[idat - 4]) << 24) | (std::size_t(b[idat - 3]) << 16) |
                          (std::size_t(b[idat - 2]) << 8) | std::size_t(b[idat - 1]);
  unsigned char raw[16];
  uLongf rawlen = sizeof raw;
  ASSERT_EQ(uncompress(raw, &rawlen, b + idat + 4, uLong(len)), Z_OK);
  ASSERT_EQ(rawlen, 9u);
  EXPECT_EQ(raw[0], 1);  // Sub filter
  EXPECT_EQ(raw[1], 255);
  EXPECT_EQ(raw[4], 255);
  // Second pixel: un-premultiplied 0.2, sRGB 124; alpha 128; stored less the first.
  EXPECT_EQ(std::uint8_t(raw[5] + raw[1]), 124);
  EXPECT_EQ(std::uint8_t(raw[8] + raw[4]), 128);
}

bool decode_exr(const std::string& data, Image& im) {
  try {
    std::istringstream s(data);
    Imf::StdISStream stream;
    stream.str(data);
    Imf::RgbaInputFile file(stream);
    const auto dw = file.dataWindow();
    im.width = dw.max.x - dw.min.x + 1;
    im.height = dw.max.y - dw.min.y + 1;
    std::vector<Imf::Rgba> px(std::size_t(im.width) * std::size_t(im.height));
    file.setFrameBuffer(px.data() - dw.min.x - dw.min.y * im.width, 1, std::size_t(im.width));
    file.readPixels(dw.min.y, dw.max.y);
    im.rgba.clear();
    for (const Imf::Rgba& p : px)
      for (float c : {float(p.r), float(p.g), float(p.b), float(p.a)}) im.rgba.push_back(c);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

TEST(PreviewImage, ExrRoundTripsAtHalfPrecision) {
  Image im;
  im.width = 3;
  im.height = 2;
  for (int i = 0; i < 24; ++i) im.rgba.push_back(float(i) / 7.0f);
  std::string data, error;
  ASSERT_TRUE(encode_exr(im, data, error)) << error;
  Image back;
  ASSERT_TRUE(decode_exr(data, back));
  ASSERT_EQ(back.width, 3);
  ASSERT_EQ(back.height, 2);
  for (std::size_t i = 0; i < im.rgba.size(); ++i) EXPECT_NEAR(back.rgba[i], im.rgba[i], 2e-3f);
}

// ---------------------------------------------------------------------------
// Golden images

/// Compares image with tests/golden/preview/<name>.exr (or writes it).
void check_golden(const std::string& name, const Image& image) {
  const std::string path = std::string(FEATHERS_GOLDEN_DIR) + "/preview/" + name + ".exr";
  std::string data, error;
  ASSERT_TRUE(encode_exr(image, data, error)) << error;
  if (golden::update_requested()) {
    ASSERT_TRUE(feathers::write_file_atomically(path, data, error)) << error;
    std::printf("[ golden   ] wrote %s (FEATHERS_UPDATE_GOLDEN=1)\n", path.c_str());
    return;
  }
  Image want, got;
  ASSERT_TRUE(decode_exr(read(path), want))
      << "missing or unreadable golden image " << path << "; FEATHERS_UPDATE_GOLDEN=1 writes it";
  ASSERT_TRUE(decode_exr(data, got));  // the same half precision as the golden
  ASSERT_EQ(got.width, want.width);
  ASSERT_EQ(got.height, want.height);
  for (int c = 0; c < 4; ++c) {
    double sum = 0, largest = 0;
    int wx = 0, wy = 0;
    for (int y = 0; y < got.height; ++y)
      for (int x = 0; x < got.width; ++x) {
        const double d = std::fabs(double(got.at(x, y)[c]) - double(want.at(x, y)[c]));
        sum += d;
        if (d > largest) {
          largest = d;
          wx = x;
          wy = y;
        }
      }
    const double mean = sum / double(got.width * got.height);
    EXPECT_LT(mean, 1e-3) << name << " channel "
                          << "RGBA"[c] << ": mean difference " << mean
                          << " (FEATHERS_UPDATE_GOLDEN=1 accepts the new image)";
    EXPECT_LT(largest, 0.05) << name << " channel "
                             << "RGBA"[c] << ": difference " << largest << " at pixel (" << wx
                             << ", " << wy << ")";
  }
}

TEST(PreviewGolden, ExampleScene) {
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(
      render(std::string(FEATHERS_SOURCE_DIR) + "/examples/scene.rib", im, st, error, 64, 48))
      << error;
  EXPECT_EQ(st.procedurals, 15u);
  EXPECT_TRUE(st.warnings.empty()) << st.warnings[0];
  check_golden("scene", im);
}

// The example's look: frame 1 of examples/bird.groom.json, every solver on,
// as ribgen writes it and the preview renders it at 160 x 120. A change to
// the groom, a solver, the DSO or the shading that changes how the bird
// looks shows here, and is accepted with FEATHERS_UPDATE_GOLDEN=1.
TEST(PreviewGolden, ExampleBird) {
  const std::string dir = temp_dir("golden_bird");
  const feathers::Groom groom =
      feathers::read_groom(std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json");
  feathers::RibgenOptions ro;
  ro.out_dir = dir;
  ro.archive_searchpath = dir;
  feathers::Generator gen(groom, ro);
  if (gen.simulated()) gen.simulate(gen.simulation_start(), 1);
  const feathers::FrameStats fs = gen.write_frame(1);
  EXPECT_EQ(fs.cvs_inside_skin_after, 0u);
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(gen.frame_file(1), im, st, error, 160, 120)) << error;
  EXPECT_EQ(st.procedurals + st.procedurals_culled, fs.procedurals);
  EXPECT_EQ(st.procedurals_failed, 0u);
  EXPECT_TRUE(st.warnings.empty()) << st.warnings[0];
  check_golden("bird", im);
  // Bare skin shows in few of the bird's pixels.
  PreviewOptions o;
  o.procedural_path = dso_folder();
  o.width = 160;
  o.height = 120;
  o.samples = 16;
  o.skin_check = true;
  Image check;
  PreviewStats cs;
  ASSERT_TRUE(render_preview(gen.frame_file(1), o, check, cs, error)) << error;
  ASSERT_GT(cs.covered_pixels, 1000u);
  EXPECT_LT(double(cs.skin_pixels), 0.2 * double(cs.covered_pixels))
      << cs.skin_pixels << " of " << cs.covered_pixels << " pixels show skin";
}

TEST(PreviewGolden, ThreeFeathersFromAbove) {
  const std::string dir = temp_dir("golden_several");
  const std::string payload = read(std::string(FEATHERS_GOLDEN_DIR) + "/several.payload");
  ASSERT_FALSE(payload.empty());
  write(dir + "/frame.rib", std::string(kHeader) +
                                "Procedural \"DynamicLoad\" [\"feather_detail\" \"" + payload +
                                "\"] [-4 4 -2 2 -1 4]\nWorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_EQ(st.procedurals, 1u);
  check_golden("several", im);
}

TEST(PreviewGolden, CurvesAndSkinFromRib) {
  const std::string dir = temp_dir("golden_curves");
  write(dir + "/frame.rib",
        std::string(kHeader) +
            "AttributeBegin\n"
            "  Color [0.3 0.25 0.2]\n"
            "  Polygon \"P\" [-3 -0.1 -1  3 -0.1 -1  3 -0.1 4  -3 -0.1 4]\n"
            "AttributeEnd\n"
            "AttributeBegin\n"
            "  Translate -1.5 0 1.5\n"
            "  Sphere 0.8 -0.8 0.8 360\n"
            "AttributeEnd\n"
            "Surface \"feather\" \"Ks\" [0.5] \"uniform color tipcolor\" [0.1 0.1 0.3]\n"
            "Basis \"bezier\" 3 \"bezier\" 3\n"
            "Curves \"cubic\" [4 4] \"nonperiodic\" \"P\" [0 0 -1 1 0 0 1 0 2 2 0 3  0.5 0 -1 1.5 "
            "0 0 "
            "1.5 0 2 2.5 0 3] \"width\" [0.3 0.05 0.3 0.05] \"varying color Cs\" [1 0.5 0.2 1 1 1 "
            "0.2 0.5 1 1 1 1] \"N\" [0 1 0 0 1 0 0 1 0.3 0 1 0.3] \"uniform normal Nskin\" [0 1 0 "
            "0 1 0]\n"
            "Curves \"cubic\" [4] \"nonperiodic\" \"P\" [2.5 0 -1 2.5 0.5 0 3 0.5 2 3 0 3] "
            "\"constantwidth\" [0.15] \"Cs\" [0.9 0.9 0.2 0.9 0.9 0.2]\n"
            "WorldEnd\n");
  Image im;
  PreviewStats st;
  std::string error;
  ASSERT_TRUE(render(dir + "/frame.rib", im, st, error)) << error;
  EXPECT_EQ(st.curves, 3u);
  EXPECT_TRUE(st.warnings.empty()) << st.warnings[0];
  check_golden("curves", im);
}

}  // namespace
