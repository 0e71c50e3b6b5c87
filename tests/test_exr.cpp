// The OpenEXR writer: the bytes in memory are those OpenEXR writes to a
// file, pixels round-trip at half precision, failures name the file and
// leave nothing behind.
#include "feathers/io/exr.h"
#include "feathers/io/output_file.h"
#include "feathers/io/texture_map.h"

#include <ImfHeader.h>
#include <ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace feathers {
namespace {

namespace fs = std::filesystem;

class ExrTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string t = (fs::temp_directory_path() / "feathers-exr-XXXXXX").string();
    dir_ = ::mkdtemp(t.data());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

/// w x h pixels, none two alike, some beyond [0, 1].
std::vector<float> pixels(int w, int h) {
  std::vector<float> rgba;
  for (int i = 0; i < w * h; ++i)
    rgba.insert(rgba.end(), {0.01f * float(i), 2.5f - 0.1f * float(i), 0.5f, i % 3 ? 1.0f : 0.25f});
  return rgba;
}

TEST_F(ExrTest, TheBytesAreThoseOpenExrWritesToAFile) {
  const int w = 7, h = 40;  // more than one block of 16 lines
  const std::vector<float> rgba = pixels(w, h);
  std::string bytes, error;
  ASSERT_TRUE(encode_rgba_exr(rgba.data(), w, h, bytes, error)) << error;
  std::vector<Imf::Rgba> px;
  for (int i = 0; i < w * h; ++i)
    px.emplace_back(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2], rgba[4 * i + 3]);
  {
    Imf::RgbaOutputFile out(path("reference.exr").c_str(), Imf::Header(w, h), Imf::WRITE_RGBA);
    out.setFrameBuffer(px.data(), 1, std::size_t(w));
    out.writePixels(h);
  }
  std::string reference;
  ASSERT_TRUE(read_file(path("reference.exr"), reference));
  EXPECT_TRUE(bytes == reference);
}

TEST_F(ExrTest, PixelsComeBackAtHalfPrecision) {
  const int w = 5, h = 3;
  const std::vector<float> rgba = pixels(w, h);
  std::string error;
  ASSERT_TRUE(write_rgba_exr(path("a.exr"), rgba.data(), w, h, error)) << error;
  const TextureMap map = TextureMap::load(path("a.exr"));
  ASSERT_EQ(map.width(), w);
  ASSERT_EQ(map.height(), h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c) {
        const float want = rgba[std::size_t(4 * (y * w + x) + c)];
        EXPECT_NEAR(map.texel(x, y)[c], want, 2e-3f * std::max(1.0f, want)) << x << " " << y;
      }
}

TEST_F(ExrTest, FailuresNameTheFileAndLeaveNothing) {
  const std::vector<float> rgba = pixels(2, 2);
  std::string bytes, error;
  EXPECT_FALSE(encode_rgba_exr(rgba.data(), 0, 2, bytes, error));
  EXPECT_EQ(error.rfind("cannot encode OpenEXR: ", 0), 0u) << error;
  EXPECT_FALSE(write_rgba_exr(path("empty.exr"), rgba.data(), 2, 0, error));
  EXPECT_EQ(error.rfind(path("empty.exr") + ": cannot encode OpenEXR: ", 0), 0u) << error;
  const std::string missing = path("no/such/folder/a.exr");
  EXPECT_FALSE(write_rgba_exr(missing, rgba.data(), 2, 2, error));
  EXPECT_EQ(error.rfind(missing + ": ", 0), 0u) << error;
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace feathers
