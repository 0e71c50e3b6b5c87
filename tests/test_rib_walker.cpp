// RibWalker: archives followed through the search path, skipped or handed
// on; the nesting guard; files that cannot be read.
#include "feathers/io/rib_walker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace feathers {
namespace {

namespace fs = std::filesystem;

/// Records what the walk hands on, one line an event.
class Recorder : public RibWalker::Client {
 public:
  std::vector<std::string> events;
  Archive how = Archive::kFollow;

  bool on_request(const RibRequest& r, const RibPlace& at, std::string&) override {
    events.push_back(fs::path(at.file).filename().string() + " " + std::to_string(at.depth) +
                     " " + r.name);
    return true;
  }
  Archive on_archive(const RibArchive&, const RibRequest&, const RibPlace&) override {
    return how;
  }
  void on_archive_missing(const RibArchive& a, const RibRequest& r, const RibPlace&) override {
    events.push_back(std::string("missing ") + r.name + " " + a.name);
  }
  void on_archive_begin(const RibArchive& a, const RibRequest&, const RibPlace&) override {
    events.push_back(std::string("begin ") + a.request_name() + " " +
                     fs::path(a.path).parent_path().filename().string() + "/" + a.name +
                     (a.delayed ? " " + std::to_string(a.bound[5]) : std::string()));
  }
  void on_archive_end(const RibArchive& a, const RibRequest&, const RibPlace&) override {
    events.push_back(std::string("end ") + a.name);
  }
};

class RibWalkerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string t = (fs::temp_directory_path() / "feathers-walker-XXXXXX").string();
    root_ = ::mkdtemp(t.data());
    fs::create_directories(root_ / "lib");
    fs::create_directories(root_ / "scene");
  }
  void TearDown() override { fs::remove_all(root_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(root_ / name) << text;
    return (root_ / name).string();
  }
  fs::path root_;
};

TEST_F(RibWalkerTest, FollowsArchivesOnTheSearchPathInTheirPlace) {
  write("lib/a.rib", "Sphere 1 -1 1 360\n");
  write("scene/b.rib", "Color 1 0 0\n");
  const std::string frame =
      write("scene/frame.rib",
            "Option \"searchpath\" \"string archive\" \"&:" + (root_ / "lib").string() + "\"\n"
            "ReadArchive \"a.rib\"\n"
            "Procedural \"DelayedReadArchive\" [\"b.rib\"] [0 1 0 1 0 2]\n"
            "ReadArchive \"none.rib\"\n"
            "WorldEnd\n");
  Recorder rec;
  RibWalker::Options o;
  o.searchpaths = {{"archive", "/default"}};
  RibWalker walker(rec, o);
  EXPECT_EQ(walker.searchpath("archive"), "/default");
  std::string error;
  ASSERT_TRUE(walker.walk(frame, error)) << error;
  const std::vector<std::string> want = {"frame.rib 0 Option",
                                         "begin ReadArchive lib/a.rib",
                                         "a.rib 1 Sphere",
                                         "end a.rib",
                                         "begin DelayedReadArchive scene/b.rib 2.000000",
                                         "b.rib 1 Color",
                                         "end b.rib",
                                         "missing ReadArchive none.rib",
                                         "frame.rib 0 WorldEnd"};
  EXPECT_EQ(rec.events, want);
  EXPECT_EQ(walker.searchpath("archive"), "/default:" + (root_ / "lib").string());
  EXPECT_EQ(walker.requests(), 7u);
}

TEST_F(RibWalkerTest, SearchPathsOfEveryKeyWithTheirDefaults) {
  const std::string frame = write("f.rib",
                                  "Option \"searchpath\" \"procedural\" \"x:@\" \"texture\" "
                                  "[\"t:&\"] \"string archive\" \"@:&\"\n"
                                  "Option \"searchpath\" \"texture\" \"u:&\"\n");
  Recorder rec;
  RibWalker::Options o;
  o.searchpaths = {{"procedural", "/dso"}, {"archive", "/a"}};
  RibWalker walker(rec, o);
  std::string error;
  ASSERT_TRUE(walker.walk(frame, error)) << error;
  EXPECT_EQ(walker.searchpath("procedural"), "x:/dso");
  EXPECT_EQ(walker.searchpath("texture"), "u:t");
  EXPECT_EQ(walker.searchpath("archive"), "/a:/a");
  EXPECT_EQ(walker.searchpath("shader"), "");
}

TEST_F(RibWalkerTest, SkippedOrHandedOnAsTheClientChooses) {
  write("a.rib", "Sphere 1 -1 1 360\n");
  const std::string frame =
      write("f.rib", "ReadArchive \"a.rib\"\nProcedural \"DelayedReadArchive\" [\"a.rib\"] "
                     "[0 1 0 1 0 1]\nReadArchive 3\n");
  for (const auto how : {RibWalker::Client::Archive::kSkip, RibWalker::Client::Archive::kAsRequest}) {
    Recorder rec;
    rec.how = how;
    RibWalker walker(rec, {});
    std::string error;
    ASSERT_TRUE(walker.walk(frame, error)) << error;
    // A ReadArchive without a name is not an archive request.
    const std::vector<std::string> want =
        how == RibWalker::Client::Archive::kSkip
            ? std::vector<std::string>{"f.rib 0 ReadArchive"}
            : std::vector<std::string>{"f.rib 0 ReadArchive", "f.rib 0 Procedural",
                                       "f.rib 0 ReadArchive"};
    EXPECT_EQ(rec.events, want);
  }
}

TEST_F(RibWalkerTest, NestingDeeperThanTheLimitIsAnError) {
  const std::string self = write("self.rib", "Color 1 1 1\nReadArchive \"self.rib\"\n");
  Recorder rec;
  RibWalker::Options o;
  o.max_depth = 3;
  RibWalker walker(rec, o);
  std::string error;
  EXPECT_FALSE(walker.walk(self, error));
  EXPECT_EQ(error, self + ":2: archives nested deeper than 3 (does \"self.rib\" include itself?)");
  EXPECT_EQ(std::count(rec.events.begin(), rec.events.end(), "self.rib 3 Color"), 1);
}

TEST_F(RibWalkerTest, UnreadableAndMalformedFilesStopTheWalk) {
  Recorder rec;
  RibWalker walker(rec, {});
  std::string error;
  const std::string missing = (root_ / "missing.rib").string();
  EXPECT_FALSE(walker.walk(missing, error));
  EXPECT_EQ(error, missing + ": cannot read");
  write("bad.rib", "Color [1 0\n");
  const std::string frame = write("f.rib", "WorldBegin\nReadArchive \"bad.rib\"\n");
  EXPECT_FALSE(walker.walk(frame, error));
  EXPECT_NE(error.find("bad.rib:"), std::string::npos) << error;
  EXPECT_EQ(rec.events.back(), "begin ReadArchive " + root_.filename().string() + "/bad.rib");
}

}  // namespace
}  // namespace feathers
