// Painted maps: OpenEXR reading (scanline, tiled, one channel, any pixel
// type, data windows), bilinear sampling, and corrupt files.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfTiledOutputFile.h>
#include <gtest/gtest.h>
#include <half.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "feathers/io/texture_map.h"

namespace feathers {
namespace {

namespace fs = std::filesystem;

/// A fresh folder per test, removed afterwards.
class TextureMapTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("feathers_texture_map_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  /// The bytes of a good 4 x 4 half RGBA map in ZIP's blocks, to corrupt.
  std::string small_map_bytes() const;

  fs::path dir_;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// The texel centre (i, j), row j from the top.
glm::vec2 centre(const TextureMap& m, int i, int j) {
  return {(float(i) + 0.5f) / float(m.width()), 1.0f - (float(j) + 0.5f) / float(m.height())};
}

/// Texel centres of sizes other than powers of two are not exact in float,
/// so sampling there is within a few ulps of the texel.
void expect_vec4(const glm::vec4& got, const glm::vec4& want, const std::string& what,
                 float tol = 1e-5f) {
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], tol) << what << " channel " << c;
}

/// Expects load to throw InputError whose message starts with the path.
void expect_refused(const std::string& file, const std::string& fragment = {}) {
  try {
    TextureMap::load(file);
    ADD_FAILURE() << file << ": loaded";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(file + ": ", 0), 0u) << what;
    if (!fragment.empty()) {
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
    }
  }
}

/// Exactly representable in half: k / 8 for small k.
glm::vec4 texel_value(int i, int j) {
  return {float(i) / 8.0f, float(j) / 8.0f, float(i + j) / 4.0f, 1.0f - float(i) / 16.0f};
}

/// A w x h map of texel_value.
TextureMap gradient(int w, int h, const std::string& name = {}) {
  std::vector<glm::vec4> t;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) t.push_back(texel_value(i, j));
  return TextureMap(w, h, std::move(t), name);
}

// -- Sampling -------------------------------------------------------------

/// A 2 x 2 map: red 0 1 on the top row, 2 4 on the bottom row.
TextureMap two_by_two() {
  return TextureMap(2, 2,
                    {glm::vec4(0.0f, 10.0f, 0.0f, 1.0f), glm::vec4(1.0f, 20.0f, 0.0f, 1.0f),
                     glm::vec4(2.0f, 30.0f, 0.0f, 1.0f), glm::vec4(4.0f, 40.0f, 0.0f, 1.0f)});
}

TEST(TextureMapSample, ExactAtTexelCentres) {
  const TextureMap m = gradient(5, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i)
      expect_vec4(m.sample(centre(m, i, j)), texel_value(i, j),
                  "texel " + std::to_string(i) + " " + std::to_string(j));
}

TEST(TextureMapSample, FirstRowIsTheTop) {
  const TextureMap m = two_by_two();
  EXPECT_FLOAT_EQ(m.sample({0.25f, 0.75f}).r, 0.0f);  // top left
  EXPECT_FLOAT_EQ(m.sample({0.75f, 0.75f}).r, 1.0f);  // top right
  EXPECT_FLOAT_EQ(m.sample({0.25f, 0.25f}).r, 2.0f);  // bottom left
  EXPECT_FLOAT_EQ(m.sample({0.75f, 0.25f}).r, 4.0f);  // bottom right
}

TEST(TextureMapSample, BilinearBetweenTexels) {
  const TextureMap m = two_by_two();
  // The middle of the map: the mean of the four.
  EXPECT_FLOAT_EQ(m.sample({0.5f, 0.5f}).r, 1.75f);
  EXPECT_FLOAT_EQ(m.sample({0.5f, 0.5f}).g, 25.0f);
  // Halfway along the top row, and along the left column.
  EXPECT_FLOAT_EQ(m.sample({0.5f, 0.75f}).r, 0.5f);
  EXPECT_FLOAT_EQ(m.sample({0.25f, 0.5f}).r, 1.0f);
  // x a quarter of the way from the left centre: top 0.25, bottom 2.5;
  // y a quarter of the way down from the top centre: 0.25 * 0.75 + 2.5 * 0.25.
  EXPECT_FLOAT_EQ(m.sample({0.375f, 0.625f}).r, 0.8125f);
}

TEST(TextureMapSample, ClampsToTheEdge) {
  const TextureMap m = two_by_two();
  // Corners of the image: the corner texels.
  EXPECT_FLOAT_EQ(m.sample({0.0f, 1.0f}).r, 0.0f);
  EXPECT_FLOAT_EQ(m.sample({1.0f, 1.0f}).r, 1.0f);
  EXPECT_FLOAT_EQ(m.sample({0.0f, 0.0f}).r, 2.0f);
  EXPECT_FLOAT_EQ(m.sample({1.0f, 0.0f}).r, 4.0f);
  // On an edge, halfway between two centres: only along the edge.
  EXPECT_FLOAT_EQ(m.sample({0.5f, 1.0f}).r, 0.5f);
  EXPECT_FLOAT_EQ(m.sample({1.0f, 0.5f}).r, 2.5f);
  EXPECT_FLOAT_EQ(m.sample({0.5f, 0.0f}).r, 3.0f);
  // Far outside.
  EXPECT_FLOAT_EQ(m.sample({-7.0f, 9.0f}).r, 0.0f);
  EXPECT_FLOAT_EQ(m.sample({1e30f, -1e30f}).r, 4.0f);
  EXPECT_FLOAT_EQ(m.sample({-1e30f, 0.5f}).r, 1.0f);
}

TEST(TextureMapSample, NonFiniteUvDoesNotCrash) {
  const TextureMap m = two_by_two();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const glm::vec2 uv : {glm::vec2(nan, 0.5f), glm::vec2(0.5f, nan), glm::vec2(inf, -inf)}) {
    const float r = m.sample(uv).r;  // some edge value
    EXPECT_TRUE(r >= 0.0f && r <= 4.0f) << r;
  }
}

TEST(TextureMapSample, OneTexel) {
  const TextureMap m(1, 1, {glm::vec4(0.25f, 0.5f, 0.75f, 1.0f)});
  for (const glm::vec2 uv : {glm::vec2(0.0f), glm::vec2(0.5f), glm::vec2(1.0f), glm::vec2(-3.0f)})
    expect_vec4(m.sample(uv), glm::vec4(0.25f, 0.5f, 0.75f, 1.0f), "one texel");
}

TEST(TextureMapSample, OneRowAndOneColumn) {
  const TextureMap row(3, 1, {glm::vec4(0.0f), glm::vec4(3.0f), glm::vec4(6.0f)});
  EXPECT_FLOAT_EQ(row.sample({0.5f, 0.9f}).r, 3.0f);
  EXPECT_NEAR(row.sample({1.0f / 3.0f, 0.1f}).r, 1.5f, 1e-5f);
  const TextureMap column(1, 3, {glm::vec4(0.0f), glm::vec4(3.0f), glm::vec4(6.0f)});
  EXPECT_NEAR(column.sample({0.2f, 5.0f / 6.0f}).r, 0.0f, 1e-5f);  // the top row
  EXPECT_NEAR(column.sample({0.7f, 1.0f / 3.0f}).r, 4.5f, 1e-5f);
}

TEST(TextureMapSample, ConstructorRefusesBadSizes) {
  EXPECT_THROW(TextureMap(2, 2, std::vector<glm::vec4>(3)), std::invalid_argument);
  EXPECT_THROW(TextureMap(0, 1, {}), std::invalid_argument);
  EXPECT_THROW(TextureMap(1, -1, {}), std::invalid_argument);
}

// -- Reading and writing --------------------------------------------------

TEST_F(TextureMapTest, SaveThenLoad) {
  const std::string file = path("gradient.exr");
  gradient(5, 3).save(file);
  const TextureMap m = TextureMap::load(file);
  EXPECT_EQ(m.width(), 5);
  EXPECT_EQ(m.height(), 3);
  EXPECT_EQ(m.name(), file);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i)
      expect_vec4(m.sample(centre(m, i, j)), texel_value(i, j),
                  "texel " + std::to_string(i) + " " + std::to_string(j));
}

TEST_F(TextureMapTest, SaveRoundsToHalf) {
  const std::string file = path("half.exr");
  TextureMap(1, 1, {glm::vec4(0.1f, 1000.3f, -2.0f, 0.5f)}).save(file);
  const glm::vec4 t = TextureMap::load(file).sample({0.5f, 0.5f});
  EXPECT_EQ(t.r, float(half(0.1f)));
  EXPECT_EQ(t.g, float(half(1000.3f)));
  EXPECT_EQ(t.b, -2.0f);
  EXPECT_EQ(t.a, 0.5f);
}

TEST_F(TextureMapTest, SaveReplacesAtomically) {
  const std::string file = path("map.exr");
  gradient(2, 2).save(file);
  gradient(4, 1).save(file);
  EXPECT_EQ(TextureMap::load(file).width(), 4);
  // Nothing but the map is left in the folder.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir_)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "map.exr");
  }
  EXPECT_EQ(entries, 1);
}

TEST_F(TextureMapTest, SaveToAMissingFolderThrowsNamingTheFile) {
  const std::string file = path("no/such/folder/map.exr");
  try {
    gradient(2, 2).save(file);
    FAIL() << "saved";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file + ": ", 0), 0u) << e.what();
  }
  EXPECT_FALSE(fs::exists(path("no")));
}

/// Writes a scanline file with one FLOAT channel per name, value f(c, x, y).
template <class F>
void write_channels(const std::string& file, const Imf::Header& header,
                    const std::vector<std::string>& names, Imf::PixelType type, F value) {
  Imf::Header h = header;
  for (const auto& n : names) h.channels().insert(n, Imf::Channel(type));
  const Imath::Box2i dw = h.dataWindow();
  const int w = dw.max.x - dw.min.x + 1, height = dw.max.y - dw.min.y + 1;
  std::vector<std::vector<float>> f(names.size(), std::vector<float>(std::size_t(w * height)));
  std::vector<std::vector<half>> hf(names.size(), std::vector<half>(std::size_t(w * height)));
  std::vector<std::vector<unsigned>> u(names.size(),
                                       std::vector<unsigned>(std::size_t(w * height)));
  Imf::FrameBuffer fb;
  for (std::size_t c = 0; c < names.size(); ++c) {
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < w; ++x) {
        const float v = value(c, x + dw.min.x, y + dw.min.y);
        const std::size_t k = std::size_t(y * w + x);
        f[c][k] = v;
        hf[c][k] = half(v);
        u[c][k] = unsigned(v);
      }
    const void* base = type == Imf::FLOAT  ? static_cast<const void*>(f[c].data())
                       : type == Imf::HALF ? static_cast<const void*>(hf[c].data())
                                           : static_cast<const void*>(u[c].data());
    fb.insert(names[c], Imf::Slice::Make(type, base, dw));
  }
  Imf::OutputFile out(file.c_str(), h);
  out.setFrameBuffer(fb);
  out.writePixels(height);
}

TEST_F(TextureMapTest, OneChannelFillsRgb) {
  for (const char* name : {"Y", "Z", "mask"}) {
    const std::string file = path(std::string(name) + ".exr");
    write_channels(file, Imf::Header(3, 2), {name}, Imf::FLOAT,
                   [](std::size_t, int x, int y) { return float(x + 10 * y); });
    const TextureMap m = TextureMap::load(file);
    ASSERT_EQ(m.width(), 3);
    ASSERT_EQ(m.height(), 2);
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 3; ++i) {
        const float v = float(i + 10 * j);
        expect_vec4(m.sample(centre(m, i, j)), glm::vec4(v, v, v, 1.0f), name);
      }
  }
}

TEST_F(TextureMapTest, LuminanceWithAlpha) {
  const std::string file = path("ya.exr");
  write_channels(file, Imf::Header(2, 1), {"Y", "A"}, Imf::HALF,
                 [](std::size_t c, int x, int) { return c == 0 ? 0.25f + float(x) : 0.5f; });
  const TextureMap m = TextureMap::load(file);
  expect_vec4(m.sample(centre(m, 0, 0)), glm::vec4(0.25f, 0.25f, 0.25f, 0.5f), "left");
  expect_vec4(m.sample(centre(m, 1, 0)), glm::vec4(1.25f, 1.25f, 1.25f, 0.5f), "right");
}

TEST_F(TextureMapTest, MissingChannelsReadAsZeroAndAlphaOne) {
  const std::string file = path("rb.exr");
  write_channels(file, Imf::Header(2, 2), {"R", "B"}, Imf::HALF,
                 [](std::size_t c, int x, int y) { return c == 0 ? float(x) : float(y) + 0.5f; });
  const TextureMap m = TextureMap::load(file);
  expect_vec4(m.sample(centre(m, 1, 1)), glm::vec4(1.0f, 0.0f, 1.5f, 1.0f), "texel 1 1");
}

TEST_F(TextureMapTest, EveryPixelTypeReadsAsFloat) {
  const Imf::PixelType types[] = {Imf::UINT, Imf::HALF, Imf::FLOAT};
  for (const Imf::PixelType type : types) {
    const std::string file = path("type" + std::to_string(int(type)) + ".exr");
    write_channels(file, Imf::Header(2, 1), {"R", "G", "B", "A"}, type,
                   [](std::size_t c, int x, int) { return float(c * 2 + std::size_t(x)); });
    const TextureMap m = TextureMap::load(file);
    expect_vec4(m.sample(centre(m, 1, 0)), glm::vec4(1.0f, 3.0f, 5.0f, 7.0f),
                "type " + std::to_string(int(type)));
  }
}

TEST_F(TextureMapTest, ChannelsOtherThanRgbaOrYAreRefused) {
  const std::string file = path("zw.exr");
  write_channels(file, Imf::Header(2, 2), {"Z", "W"}, Imf::FLOAT,
                 [](std::size_t, int, int) { return 1.0f; });
  expect_refused(file, "no R, G, B, A or Y channel");
}

TEST_F(TextureMapTest, NonFiniteTexelsAreRefused) {
  const std::string file = path("nan.exr");
  write_channels(
      file, Imf::Header(2, 2), {"R", "G", "B"}, Imf::FLOAT, [](std::size_t c, int x, int y) {
        return c == 1 && x == 1 && y == 0 ? std::numeric_limits<float>::infinity() : 0.0f;
      });
  expect_refused(file, "texel (1, 0) of channel G is not finite");
}

/// A w x h RGBA float map of texel_value in tiles of 2 x 2.
void write_tiled(const std::string& file, int w, int h) {
  Imf::Header header(w, h);
  header.channels().insert("R", Imf::Channel(Imf::FLOAT));
  header.channels().insert("G", Imf::Channel(Imf::FLOAT));
  header.channels().insert("B", Imf::Channel(Imf::FLOAT));
  header.channels().insert("A", Imf::Channel(Imf::FLOAT));
  header.setTileDescription(Imf::TileDescription(2, 2, Imf::ONE_LEVEL));
  std::vector<glm::vec4> px;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) px.push_back(texel_value(i, j));
  {
    Imf::TiledOutputFile out(file.c_str(), header);
    Imf::FrameBuffer fb;
    const char* names[] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&px[0][c]),
                                     sizeof(glm::vec4), sizeof(glm::vec4) * std::size_t(w)));
    out.setFrameBuffer(fb);
    out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
  }
}

TEST_F(TextureMapTest, Tiled) {
  const std::string file = path("tiled.exr");
  const int w = 5, h = 3;  // partial tiles on the right and the bottom
  write_tiled(file, w, h);
  const TextureMap m = TextureMap::load(file);
  ASSERT_EQ(m.width(), w);
  ASSERT_EQ(m.height(), h);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i)
      expect_vec4(m.sample(centre(m, i, j)), texel_value(i, j),
                  "texel " + std::to_string(i) + " " + std::to_string(j));
}

TEST_F(TextureMapTest, DataWindowInsideTheDisplayWindow) {
  // Display 4 x 4, data only at (1, 1) .. (2, 2): the rest is black, and
  // transparent because the file has alpha.
  const std::string file = path("window.exr");
  Imf::Header header(Imath::Box2i({0, 0}, {3, 3}), Imath::Box2i({1, 1}, {2, 2}));
  write_channels(file, header, {"R", "G", "B", "A"}, Imf::HALF,
                 [](std::size_t c, int x, int y) { return c == 3 ? 1.0f : float(x * 10 + y); });
  const TextureMap m = TextureMap::load(file);
  ASSERT_EQ(m.width(), 4);
  ASSERT_EQ(m.height(), 4);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      const bool inside = i >= 1 && i <= 2 && j >= 1 && j <= 2;
      const float v = inside ? float(i * 10 + j) : 0.0f;
      expect_vec4(m.sample(centre(m, i, j)), glm::vec4(v, v, v, inside ? 1.0f : 0.0f),
                  "texel " + std::to_string(i) + " " + std::to_string(j));
    }
}

TEST_F(TextureMapTest, OutsideTheDataWindowWithoutAlphaIsOpaqueBlack) {
  const std::string file = path("rgb_window.exr");
  Imf::Header header(Imath::Box2i({0, 0}, {2, 0}), Imath::Box2i({1, 0}, {1, 0}));
  write_channels(file, header, {"R", "G", "B"}, Imf::FLOAT,
                 [](std::size_t, int, int) { return 0.5f; });
  const TextureMap m = TextureMap::load(file);
  expect_vec4(m.sample(centre(m, 0, 0)), glm::vec4(0.0f, 0.0f, 0.0f, 1.0f), "left");
  expect_vec4(m.sample(centre(m, 1, 0)), glm::vec4(0.5f, 0.5f, 0.5f, 1.0f), "middle");
  expect_vec4(m.sample(centre(m, 2, 0)), glm::vec4(0.0f, 0.0f, 0.0f, 1.0f), "right");
}

TEST_F(TextureMapTest, DataWindowOverlappingTheDisplayWindow) {
  // Display (10, 20) .. (12, 21); data (9, 21) .. (11, 23): it starts left of
  // the display window and runs below it.
  const std::string file = path("overlap.exr");
  Imf::Header header(Imath::Box2i({10, 20}, {12, 21}), Imath::Box2i({9, 21}, {11, 23}));
  write_channels(file, header, {"R"}, Imf::FLOAT,
                 [](std::size_t, int x, int y) { return float(x * 100 + y); });
  const TextureMap m = TextureMap::load(file);
  ASSERT_EQ(m.width(), 3);
  ASSERT_EQ(m.height(), 2);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 3; ++i) {
      const int x = 10 + i, y = 20 + j;
      const bool inside = x <= 11 && y >= 21;
      EXPECT_NEAR(m.sample(centre(m, i, j)).r, inside ? float(x * 100 + y) : 0.0f, 1e-3f)
          << i << " " << j;
    }
}

TEST_F(TextureMapTest, DataWindowOutsideTheDisplayWindowIsAllBlack) {
  const std::string file = path("outside.exr");
  Imf::Header header(Imath::Box2i({0, 0}, {1, 1}), Imath::Box2i({5, 5}, {6, 6}));
  write_channels(file, header, {"R", "G", "B", "A"}, Imf::HALF,
                 [](std::size_t, int, int) { return 1.0f; });
  const TextureMap m = TextureMap::load(file);
  expect_vec4(m.sample({0.5f, 0.5f}), glm::vec4(0.0f), "centre");
}

TEST_F(TextureMapTest, ManyRowsAcrossReadChunks) {
  const std::string file = path("tall.exr");
  const int w = 3, h = 700;
  std::vector<glm::vec4> t;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) t.push_back(glm::vec4(float(j), float(i), 0.0f, 1.0f));
  TextureMap(w, h, t).save(file);
  const TextureMap m = TextureMap::load(file);
  for (int j = 0; j < h; j += 37)
    for (int i = 0; i < w; ++i)
      expect_vec4(m.sample(centre(m, i, j)), glm::vec4(float(j), float(i), 0.0f, 1.0f),
                  std::to_string(j), 1e-3f);
}

// -- Bad files ------------------------------------------------------------

TEST_F(TextureMapTest, MissingFile) {
  const std::string file = path("absent.exr");
  try {
    TextureMap::load(file);
    FAIL() << "loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), file + ": no such file");
  }
}

TEST_F(TextureMapTest, Folder) {
  expect_refused(dir_.string(), "folder");
}

TEST_F(TextureMapTest, EmptyFile) {
  const std::string file = path("empty.exr");
  write_bytes(file, "");
  expect_refused(file, "cannot read OpenEXR image");
}

TEST_F(TextureMapTest, TextFileNamedExr) {
  const std::string file = path("notes.exr");
  write_bytes(file, "This is not an image.\nIt is a text file.\n");
  expect_refused(file, "cannot read OpenEXR image");
}

TEST_F(TextureMapTest, EveryTruncation) {
  const std::string good = path("good.exr");
  gradient(16, 16).save(good);
  const std::string bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 100u);
  const std::string file = path("cut.exr");
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    write_bytes(file, bytes.substr(0, n));
    expect_refused(file);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "truncated to " << n << " of " << bytes.size() << " bytes";
      return;
    }
  }
}

TEST_F(TextureMapTest, RandomBytes) {
  std::mt19937 rng(7);
  const std::string file = path("random.exr");
  const char magic[8] = {0x76, 0x2f, 0x31, 0x01, 0x02, 0x00, 0x00, 0x00};
  for (int n = 0; n < 300; ++n) {
    std::string bytes(std::size_t(rng() % 2048), '\0');
    for (char& c : bytes) c = char(rng());
    if (n % 2 == 1 && bytes.size() >= 8) std::memcpy(&bytes[0], magic, 8);  // past the magic
    write_bytes(file, bytes);
    expect_refused(file);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST_F(TextureMapTest, CorruptedBytesNeverCrash) {
  // One flipped bit in each byte of a valid file in turn: an InputError or a
  // map, never a crash.
  const std::string good = path("good.exr");
  gradient(8, 8).save(good);
  const std::string bytes = read_bytes(good);
  const std::string file = path("flipped.exr");
  std::mt19937 rng(11);
  int refused = 0;
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::string b = bytes;
    b[i] = char(b[i] ^ char(1u << (rng() % 8u)));
    write_bytes(file, b);
    try {
      const TextureMap m = TextureMap::load(file);
      EXPECT_GE(m.width(), 1);
    } catch (const InputError& e) {
      ++refused;
      EXPECT_EQ(std::string(e.what()).rfind(file + ": ", 0), 0u) << e.what();
    }
  }
  EXPECT_GT(refused, 0);
}

std::string TextureMapTest::small_map_bytes() const {
  const std::string file = path("small.exr");
  gradient(4, 4).save(file);
  return read_bytes(file);
}

/// bytes with the value of its attribute `name` of `type` overwritten (after
/// the int32 size).
std::string with_value(std::string bytes, const std::string& name, const std::string& type,
                       const void* value, std::size_t size) {
  const std::string attr = name + '\0' + type + '\0';
  const std::size_t at = bytes.find(attr);
  EXPECT_NE(at, std::string::npos) << name;
  if (at != std::string::npos) std::memcpy(&bytes[at + attr.size() + 4], value, size);
  return bytes;
}

TEST_F(TextureMapTest, AbsurdSizeIsRefusedBeforeReading) {
  // A valid file whose windows claim 32768 x 32768 texels (2^30).
  std::string bytes = small_map_bytes();
  const std::int32_t box[4] = {0, 0, 32767, 32767};
  for (const char* name : {"dataWindow", "displayWindow"})
    bytes = with_value(bytes, name, "box2i", box, sizeof box);
  const std::string file = path("huge.exr");
  write_bytes(file, bytes);
  expect_refused(file, "2^28");
}

TEST_F(TextureMapTest, AttributeClaimingMoreBytesThanTheFileIsRefused) {
  // The library allocates the claimed size of an attribute of an unknown
  // type (or a string) before reading it: a 400-byte file could ask for
  // 2 GiB (found by fuzz_exr).
  const std::string bytes = small_map_bytes();
  const auto with_attribute = [&](const std::string& type, std::int32_t size) {
    std::string attr = std::string("huge") + '\0' + type + '\0' + "SIZE";
    std::memcpy(&attr[attr.size() - 4], &size, 4);
    return bytes.substr(0, 8) + attr + bytes.substr(8);
  };
  const std::string file = path("claims.exr");
  write_bytes(file, with_attribute("mystery", 0x7fffffff));
  expect_refused(file,
                 "corrupt header: attribute 'huge' (mystery) claims 2147483647 bytes, "
                 "the file has ");
  write_bytes(file, with_attribute("string", -5));
  expect_refused(file, "corrupt header: attribute 'huge' (string) claims -5 bytes");
  // A preview image's size is its width x height x 4 (found by fuzz_exr:
  // 0xffffffff squared overflowed a 64-bit product).
  std::string preview = std::string("huge") + '\0' + "preview" + '\0' + "SIZEWWWWHHHH";
  const std::int32_t size = 8;
  const std::uint32_t side = 0xffffffffu, small = 1000;
  std::memcpy(&preview[13], &size, 4);
  std::memcpy(&preview[17], &side, 4);
  std::memcpy(&preview[21], &side, 4);
  write_bytes(file, bytes.substr(0, 8) + preview + bytes.substr(8));
  expect_refused(file, "corrupt header: attribute 'huge' (preview) claims over 2^63 bytes");
  std::memcpy(&preview[21], &small, 4);
  write_bytes(file, bytes.substr(0, 8) + preview + bytes.substr(8));
  expect_refused(file, "corrupt header: attribute 'huge' (preview) claims 17179869180000 bytes");
}

TEST_F(TextureMapTest, HugeTilesAreRefusedBeforeTheLibraryAllocatesThem) {
  // The library allocates a tile's buffer, and its compressor's, at the
  // tile's unpacked size before it reads a pixel (a 500-byte file asked for
  // 2 GiB, found by fuzz_exr); reading a tiled file by scan lines it also
  // keeps a row of tiles as wide as the data window.
  const std::string good = path("tiled.exr");
  write_tiled(good, 5, 3);
  const std::string bytes = read_bytes(good);
  const std::string file = path("claims.exr");
  const auto with_tiles = [&](std::uint32_t x, std::uint32_t y) {
    const std::uint32_t tiles[2] = {x, y};
    write_bytes(file, with_value(bytes, "tiles", "tiledesc", tiles, sizeof tiles));
  };
  with_tiles(8192, 8192);
  expect_refused(file,
                 "corrupt header: a tile of 8192 x 8192 texels of 16-byte pixels takes "
                 "1073741824 bytes unpacked, more than the limit of 2^28 "
                 "(FEATHERS_MAX_MAP_BLOCK_BYTES lowers it)");
  with_tiles(1, 1 << 24);  // one tile is the limit, a row of five is not
  expect_refused(file, "corrupt header: a row of tiles 5 x 16777216 texels of 16-byte pixels");
  with_tiles(0, 2);
  expect_refused(file, "corrupt header: tiles of 0 x 2 texels");
  with_tiles(4, 4);  // one tile holds the whole map: still a good file's header
  try {
    TextureMap::load(file);  // its tile table no longer matches: any refusal but these
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find("corrupt header"), std::string::npos) << e.what();
  }
}

TEST_F(TextureMapTest, OffsetTableLargerThanTheFileIsRefused) {
  // 1 x 2^24 texels are within the texel limit, but their 2^20 blocks of 16
  // lines need 8 MiB of offsets, which a file of a few hundred bytes lacks.
  std::string bytes = small_map_bytes();
  const std::int32_t box[4] = {0, 0, 0, (1 << 24) - 1};
  for (const char* name : {"dataWindow", "displayWindow"})
    bytes = with_value(bytes, name, "box2i", box, sizeof box);
  const std::string file = path("tall.exr");
  write_bytes(file, bytes);
  expect_refused(file,
                 "corrupt header: its 1048576 blocks need an offset table of 8388608 bytes, "
                 "the file has " +
                     std::to_string(bytes.size()));
}

TEST_F(TextureMapTest, EveryPartOfAMultiPartFileIsChecked) {
  // The library reads every part's header and offset table when it opens a
  // multi-part file, whichever part is read: a second part's absurd window
  // is refused as the first's would be. The map is the first part.
  const std::string file = path("parts.exr");
  {
    std::vector<Imf::Header> headers(2, Imf::Header(4, 2));
    headers[1] = Imf::Header(Imath::Box2i({0, 0}, {3, 1}), Imath::Box2i({0, 0}, {2, 1}));
    for (int p = 0; p < 2; ++p) {
      headers[std::size_t(p)].setName(p == 0 ? "colour" : "mask");
      headers[std::size_t(p)].setType(Imf::SCANLINEIMAGE);
      headers[std::size_t(p)].channels().insert("Y", Imf::Channel(Imf::FLOAT));
    }
    Imf::MultiPartOutputFile out(file.c_str(), headers.data(), 2);
    for (int p = 0; p < 2; ++p) {
      const Imath::Box2i dw = headers[std::size_t(p)].dataWindow();
      std::vector<float> y(std::size_t(dw.max.x + 1) * std::size_t(dw.max.y + 1),
                           0.25f * float(p + 1));
      Imf::OutputPart part(out, p);
      Imf::FrameBuffer fb;
      fb.insert("Y", Imf::Slice::Make(Imf::FLOAT, y.data(), dw));
      part.setFrameBuffer(fb);
      part.writePixels(dw.max.y + 1);
    }
  }
  const TextureMap m = TextureMap::load(file);
  EXPECT_EQ(m.width(), 4);
  EXPECT_EQ(m.height(), 2);
  expect_vec4(m.sample({0.5f, 0.5f}), glm::vec4(0.25f, 0.25f, 0.25f, 1.0f), "the first part");

  std::string bytes = read_bytes(file);
  const std::string attr = std::string("dataWindow") + '\0' + "box2i" + '\0';
  const std::size_t second = bytes.find(attr, bytes.find(attr) + 1);
  ASSERT_NE(second, std::string::npos);
  const std::int32_t box[4] = {0, 0, 32767, 32767};
  std::memcpy(&bytes[second + attr.size() + 4], box, sizeof box);
  write_bytes(file, bytes);
  expect_refused(file, "data window of 32768 x 32768 texels is larger than the limit of 2^28");
}

TEST_F(TextureMapTest, DeepDataIsRefused) {
  std::string bytes = small_map_bytes();
  bytes[5] = char(bytes[5] | 0x08);  // the version's non-image flag, 0x800
  const std::string file = path("deep.exr");
  write_bytes(file, bytes);
  expect_refused(file, "the image holds deep data, which a map cannot be read from");
}

TEST_F(TextureMapTest, LimitsCanBeLoweredFromTheEnvironment) {
  // 4 x 4 half RGBA: 16 texels, and ZIP's blocks of 16 lines, 16 x 4 x 8 bytes.
  const std::string file = path("small.exr");
  gradient(4, 4).save(file);
  struct Limit {
    const char* variable;
    const char* under;  // just under what the file needs, then just enough
    const char* enough;
    const char* message;
  };
  const Limit limits[] = {
      {"FEATHERS_MAX_MAP_TEXELS", "15", "16",
       "display window of 4 x 4 texels is larger than the limit of 15 texels "
       "(FEATHERS_MAX_MAP_TEXELS lowers it)"},
      {"FEATHERS_MAX_MAP_BLOCK_BYTES", "511", "512",
       "corrupt header: a block of 16 lines of 4 texels of 8-byte pixels takes 512 bytes "
       "unpacked, more than the limit of 511 (FEATHERS_MAX_MAP_BLOCK_BYTES lowers it)"}};
  for (const Limit& l : limits) {
    ASSERT_EQ(::setenv(l.variable, l.under, 1), 0);
    expect_refused(file, l.message);
    ASSERT_EQ(::setenv(l.variable, l.enough, 1), 0);
    EXPECT_EQ(TextureMap::load(file).width(), 4) << l.variable;
    ASSERT_EQ(::unsetenv(l.variable), 0);
  }
}

}  // namespace
}  // namespace feathers
