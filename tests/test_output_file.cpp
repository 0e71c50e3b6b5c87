// read_file(): whole regular files only, bounded in size, with a reason for
// every refusal; write_file_atomically() round trip.
#include "feathers/io/output_file.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace feathers {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "feathers-read-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() { fs::remove_all(path); }
};

TEST(ReadFile, ReadsARegularFileWhole) {
  TempDir dir;
  const std::string data("FrameBegin 1\n\0binary\xff", 22);
  std::string error;
  ASSERT_TRUE(write_file_atomically((dir.path / "a.rib").string(), data, error)) << error;
  std::string text, why;
  ASSERT_TRUE(read_file((dir.path / "a.rib").string(), text, &why)) << why;
  EXPECT_EQ(text, data);
  // An empty file is read as empty.
  std::ofstream(dir.path / "empty");
  ASSERT_TRUE(read_file((dir.path / "empty").string(), text));
  EXPECT_TRUE(text.empty());
}

TEST(ReadFile, RefusesWhatIsNotARegularFile) {
  TempDir dir;
  std::string text = "untouched", why;
  EXPECT_FALSE(read_file(dir.path.string(), text, &why));
  EXPECT_EQ(why, "not a regular file");
  // A device that could be read forever is refused at once.
  if (fs::exists("/dev/zero")) {
    EXPECT_FALSE(read_file("/dev/zero", text, &why));
    EXPECT_EQ(why, "not a regular file");
  }
  EXPECT_FALSE(read_file((dir.path / "missing").string(), text, &why));
  EXPECT_NE(why.find("No such file"), std::string::npos) << why;
  EXPECT_EQ(text, "untouched");
}

TEST(ReadFile, RefusesAFileOverTheLimit) {
  TempDir dir;
  std::ofstream(dir.path / "ten") << "0123456789";
  std::string text, why;
  ASSERT_EQ(::setenv("FEATHERS_MAX_INPUT_BYTES", "4", 1), 0);
  EXPECT_FALSE(read_file((dir.path / "ten").string(), text, &why));
  EXPECT_NE(why.find("10 bytes, more than the limit of 4"), std::string::npos) << why;
  ASSERT_EQ(::setenv("FEATHERS_MAX_INPUT_BYTES", "lots", 1), 0);
  EXPECT_FALSE(read_file((dir.path / "ten").string(), text, &why));
  EXPECT_NE(why.find("FEATHERS_MAX_INPUT_BYTES=lots"), std::string::npos) << why;
  ASSERT_EQ(::unsetenv("FEATHERS_MAX_INPUT_BYTES"), 0);
  EXPECT_TRUE(read_file((dir.path / "ten").string(), text, &why)) << why;
  EXPECT_EQ(text, "0123456789");
}

}  // namespace
}  // namespace feathers
