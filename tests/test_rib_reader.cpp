// expand_searchpath: '@' and '&' in a RIB search path.
#include "feathers/io/rib_reader.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace feathers {
namespace {

TEST(ExpandSearchpath, DefaultAndPreviousReplaced) {
  EXPECT_EQ(expand_searchpath("a:@:&", "d", "p"), "a:d:p");
  EXPECT_EQ(expand_searchpath("@", "/x:/y", ""), "/x:/y");
  // Empty pieces are dropped, whether written or standing for nothing.
  EXPECT_EQ(expand_searchpath("::a::&:", "d", ""), "a");
  EXPECT_EQ(expand_searchpath("", "d", "p"), "");
  // Only whole pieces are replaced.
  EXPECT_EQ(expand_searchpath("@x:&y", "d", "p"), "@x:&y");
}

}  // namespace
}  // namespace feathers

namespace feathers {
namespace {

TEST(FindArchive, SearchpathThenHereThenTheIncludingFolder) {
  namespace fs = std::filesystem;
  std::string t = (fs::temp_directory_path() / "feathers-archive-XXXXXX").string();
  const fs::path root = ::mkdtemp(t.data());
  fs::create_directories(root / "lib");
  fs::create_directories(root / "scene");
  std::ofstream(root / "lib" / "a.rib") << "#";
  std::ofstream(root / "scene" / "a.rib") << "#";
  std::ofstream(root / "scene" / "b.rib") << "#";
  const std::string including = (root / "scene" / "frame.rib").string();
  EXPECT_EQ(find_archive("a.rib", (root / "lib").string(), including), (root / "lib" / "a.rib").string());
  EXPECT_EQ(find_archive("b.rib", (root / "lib").string(), including), (root / "scene" / "b.rib").string());
  EXPECT_EQ(find_archive("c.rib", (root / "lib").string(), including), "");
  EXPECT_EQ(find_archive((root / "scene" / "b.rib").string(), "", including), (root / "scene" / "b.rib").string());
  // A folder of that name is not an archive.
  EXPECT_EQ(find_archive("scene", root.string(), including), "");
  fs::remove_all(root);
}

}  // namespace
}  // namespace feathers
