// Binary and gzip RIB: the writer's binary encoding (RISpec 3.2 appendix C)
// byte for byte on a small stream; the reader decoding it, mixed with ASCII,
// to the same requests and values as the ASCII writer's stream, bit for bit;
// every malformed binary or gzip input refused with "file:byte N: what";
// and every frame and archive of the example bird written both ways (and
// gzip-compressed) reading back the same.
#include "feathers/core/rib_writer.h"
#include "feathers/frames/generator.h"
#include "feathers/io/output_file.h"
#include "feathers/io/rib_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace feathers;

std::string bytes(std::initializer_list<int> b) {
  std::string s;
  for (int c : b) s.push_back(char(c));
  return s;
}

std::vector<RibRequest> read_all(std::string_view text, std::string* error = nullptr,
                                 std::size_t max_bytes = 0) {
  std::vector<RibRequest> out;
  RibReader reader(text, "x.rib");
  if (max_bytes) reader.set_max_bytes(max_bytes);
  const bool ok = reader.read([&](const RibRequest& r) {
    out.push_back(r);
    return true;
  });
  if (error) *error = ok ? std::string() : reader.error();
  EXPECT_TRUE(ok || error) << reader.error();
  return out;
}

/// Reading input (with a decoded-size limit of max_bytes, 0 the default)
/// fails with an error that says `what`.
void expect_refused(std::string_view input, std::size_t max_bytes, const std::string& what) {
  std::string error;
  read_all(input, &error, max_bytes);
  EXPECT_NE(error.find(what), std::string::npos) << "expected \"" << what << "\", got: " << error;
}

/// Requests equal name by name, value by value; numbers compared as the
/// floats they stand for, bit for bit, and as text.
void expect_same(const std::vector<RibRequest>& a, const std::vector<RibRequest>& b,
                 const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  auto same_number = [](double x, double y) {
    const float fx = float(x), fy = float(y);
    return std::memcmp(&fx, &fy, sizeof fx) == 0;
  };
  for (std::size_t i = 0; i < a.size(); ++i) {
    const RibRequest& p = a[i];
    const RibRequest& q = b[i];
    ASSERT_EQ(p.name, q.name) << what << ": request " << i;
    ASSERT_EQ(p.args.size(), q.args.size()) << what << ": " << p.name << " (request " << i << ")";
    for (std::size_t k = 0; k < p.args.size(); ++k) {
      const RibValue& u = p.args[k];
      const RibValue& v = q.args[k];
      const std::string where = what + ": " + p.name + " (request " + std::to_string(i) +
                                "), argument " + std::to_string(k);
      ASSERT_EQ(int(u.kind), int(v.kind)) << where;
      switch (u.kind) {
        case RibValue::Kind::kNumber:
          EXPECT_TRUE(same_number(u.number, v.number)) << where << ": " << u.text << " " << v.text;
          EXPECT_EQ(u.text, v.text) << where;
          break;
        case RibValue::Kind::kString: EXPECT_EQ(u.text, v.text) << where; break;
        case RibValue::Kind::kNumberArray:
          ASSERT_EQ(u.numbers.size(), v.numbers.size()) << where;
          for (std::size_t j = 0; j < u.numbers.size(); ++j) {
            ASSERT_TRUE(same_number(u.numbers[j], v.numbers[j])) << where << "[" << j << "]";
            ASSERT_EQ(u.numbers_text[j], v.numbers_text[j]) << where << "[" << j << "]";
          }
          break;
        case RibValue::Kind::kStringArray: EXPECT_EQ(u.strings, v.strings) << where; break;
      }
    }
  }
}

/// A stream of every kind of argument, in the given format.
std::string sample(RibFormat format) {
  std::string out;
  RibWriter w(out, format);
  w.header();
  w.comment("a comment");
  w.request("FrameBegin").num(1);
  const float fov = 37.5f;
  w.request("Projection").str("perspective").str("fov").floats(&fov, 1);
  w.request("WorldBegin");
  const int nv[3] = {3, 4, -70000};
  const float P[6] = {0.1f, -2.5e-8f, 3.0f, 1e30f, -0.0f, 16777217.0f};
  w.request("PointsPolygons").ints(nv, 3).ints(nv, 2).str("P").floats(P, 6);
  w.request("PointsPolygons").ints(nv, 3).ints(nv, 2).str("P").floats(P, 6);
  const std::string payload(300, 'p');
  const char* args[2] = {"feather_detail", payload.c_str()};
  const float bound[6] = {-1, 1, -2, 2, -3, 3};
  for (int i = 0; i < 3; ++i)
    w.request("Procedural").str("DynamicLoad").strings(args, 2).floats(bound, 6);
  w.request("Format").num(640).num(480).num(1.0f);
  w.request("Sides").num(2000000).num(-129).num(127).num(-32769);
  w.request("Attribute").str("").str(std::string(16, 'x')).str(std::string(15, 'y'));
  w.request("WorldEnd");
  w.request("FrameEnd");
  return out;
}

TEST(BinaryRibWriter, EncodesAsTheSpecificationSays) {
  std::string out;
  {
    RibWriter w(out, RibFormat::kBinary);
    w.request("Sides").num(2);
    w.request("Sides").num(-300);
    const float one = 1.0f;
    w.request("Color").floats(&one, 1).str("P").str("P").str("P");
  }
  EXPECT_EQ(out, bytes({0314, 0, 0225, 'S', 'i', 'd', 'e', 's', 0246, 0,  // define 0, use
                        0200, 2,                                         // 1-byte integer
                        0246, 0, 0201, 0xfe, 0xd4,                      // -300 in 2 bytes
                        0314, 1, 0225, 'C', 'o', 'l', 'o', 'r', 0246, 1,
                        0310, 1, 0x3f, 0x80, 0, 0,  // [1.0]
                        0221, 'P',                  // first time: inline
                        0315, 0, 0221, 'P', 0317, 0,  // second: defined as token 0, used
                        0317, 0}));                   // then by token
}

TEST(BinaryRibWriter, SmallerThanAsciiAndDeterministic) {
  const std::string a = sample(RibFormat::kAscii), b = sample(RibFormat::kBinary);
  EXPECT_LT(b.size(), a.size());
  EXPECT_EQ(b, sample(RibFormat::kBinary));
  // The header stays text, so that tools recognise the file.
  EXPECT_EQ(b.rfind("##RenderMan RIB\nversion 3.04\n", 0), 0u);
}

TEST(BinaryRibReader, ReadsTheSameRequestsAsAscii) {
  expect_same(read_all(sample(RibFormat::kAscii)), read_all(sample(RibFormat::kBinary)), "sample");
}

TEST(BinaryRibReader, RandomFloatsRoundTripBitForBit) {
  std::mt19937 rng(19);
  std::vector<float> v;
  std::uniform_int_distribution<std::uint32_t> bits;
  while (v.size() < 4000) {
    const std::uint32_t b = bits(rng);
    float f;
    std::memcpy(&f, &b, sizeof f);
    if (std::isfinite(f)) v.push_back(f);
  }
  std::string a, b;
  RibWriter(a, RibFormat::kAscii).request("P").floats(v.data(), v.size());
  RibWriter(b, RibFormat::kBinary).request("P").floats(v.data(), v.size());
  expect_same(read_all(a), read_all(b), "random floats");
  const auto r = read_all(b);
  ASSERT_EQ(r.size(), 1u);
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(float(r[0].args[0].numbers[i]), v[i]);
}

TEST(BinaryRibReader, MixesAsciiAndBinaryAndSpliceRedefines) {
  // An ASCII request, then binary ones whose codes are redefined by a
  // spliced stream, then ASCII again.
  std::string inner;
  {
    RibWriter w(inner, RibFormat::kBinary);
    w.request("Procedural").str("DelayedReadArchive").str("DelayedReadArchive");
  }
  std::string out = "Option \"a\" 1\n";
  {
    RibWriter w(out, RibFormat::kBinary);
    w.request("AttributeBegin").str("DelayedReadArchive").str("DelayedReadArchive");
    w.splice(inner);
    w.request("AttributeEnd").str("DelayedReadArchive").str("DelayedReadArchive");
    w.raw("[1 2.5]");
  }
  out += "\nSides 2 [ \"x\" ] # done\n";
  const auto r = read_all(out);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0].name, "Option");
  EXPECT_EQ(r[1].name, "AttributeBegin");
  EXPECT_EQ(r[2].name, "Procedural");
  EXPECT_EQ(r[3].name, "AttributeEnd");
  ASSERT_EQ(r[3].args.size(), 3u);
  EXPECT_EQ(r[3].args[1].text, "DelayedReadArchive");
  EXPECT_EQ(r[3].args[2].numbers_text, (std::vector<std::string>{"1", "2.5"}));
  EXPECT_EQ(r[4].name, "Sides");
  // Fixed-point numbers and doubles, which the writer does not use.
  const auto f = read_all("Sides" + bytes({0205, 0x01, 0x80, 0212, 0xff, 0x00, 0x40, 0245, 0x3f,
                                           0xf8, 0, 0, 0, 0, 0, 0}));
  ASSERT_EQ(f.size(), 1u);
  ASSERT_EQ(f[0].args.size(), 3u);
  EXPECT_EQ(f[0].args[0].number, 1.5);
  EXPECT_EQ(f[0].args[1].number, -1.0 + 0x40 / 65536.0);
  EXPECT_EQ(f[0].args[2].number, 1.5);
}

TEST(BinaryRibReader, MalformedInputIsRefusedWithTheByte) {
  const struct {
    std::string input;
    std::string error;
  } cases[] = {
      {bytes({0246, 7}), "x.rib:byte 0: request code 7 is used before it is defined (0314)"},
      {bytes({0246}), "x.rib:byte 0: truncated request code (1 bytes needed, 0 left)"},
      {"Sides " + bytes({0203, 1, 2}), "x.rib:byte 6: truncated integer (4 bytes needed, 2 left)"},
      {"Sides " + bytes({0244, 1}), "x.rib:byte 6: truncated float (4 bytes needed, 1 left)"},
      {"Sides " + bytes({0245, 1}), "x.rib:byte 6: truncated double (8 bytes needed, 1 left)"},
      {"Sides " + bytes({0225, 'a'}), "x.rib:byte 6: truncated string (5 bytes needed, 1 left)"},
      {"Sides " + bytes({0243, 0xff, 0xff, 0xff, 0xff}),
       "x.rib:byte 6: truncated string (4294967295 bytes needed, 0 left)"},
      {"Sides " + bytes({0241, 1}), "x.rib:byte 6: truncated string length (2 bytes needed, 1 left)"},
      {"P " + bytes({0313, 0x40, 0, 0, 0, 1, 2, 3, 4}),
       "x.rib:byte 2: truncated float array (1073741824 floats, 4 bytes left)"},
      {"P " + bytes({0317, 3}), "x.rib:byte 2: string token 3 is used before it is defined (0315)"},
      {"P " + bytes({0320, 1}), "x.rib:byte 2: truncated string token (2 bytes needed, 1 left)"},
      {bytes({0314, 0, 0200, 1}), "x.rib:byte 0: expected a string after the definition's code"},
      {bytes({0314, 0, 0223, '1', '2', '3'}),
       "x.rib:byte 0: request code 0 defined as '123', which is not a request name"},
      {bytes({0314, 0, 0220}), "x.rib:byte 0: request code 0 defined as '', which is not a request name"},
      {bytes({0314}), "x.rib:byte 0: truncated request definition (1 bytes needed, 0 left)"},
      {bytes({0315, 0}), "x.rib:byte 0: expected a string after the definition's code"},
      {bytes({0316, 0}), "x.rib:byte 0: truncated string definition (2 bytes needed, 1 left)"},
      {"P " + bytes({0247}), "x.rib:byte 2: reserved byte 0247"},
      {"P " + bytes({0377}), "x.rib:byte 2: reserved byte 0377"},
      {"P " + bytes({0321}), "x.rib:byte 2: reserved byte 0321"},
      {bytes({0200, 1}), "x.rib:byte 0: expected a request, found a value"},
      {"P [" + bytes({0200, 1, 0221, 'a'}) + "]", "x.rib:byte 5: array mixes numbers and strings"},
      {"P [" + bytes({0310, 0}) + "]", "x.rib:byte 3: a float array inside an array"},
      {"P [" + bytes({0314, 0, 0221, 'Q', 0246, 0}) + "]", "x.rib:byte 7: request Q inside an array"},
      {"P \001", "x.rib:1: unexpected byte 0001"},
  };
  for (const auto& c : cases) {
    std::string error;
    read_all(c.input, &error);
    EXPECT_EQ(error, c.error) << "input of " << c.input.size() << " bytes";
  }
}

TEST(BinaryRibReader, InterpolatedStringsAreBounded) {
  // One 1000-byte string, interpolated 2000 times in one request: 2 MB
  // from 4 kB of input, over a limit of 1 MB.
  std::string s = bytes({0314, 0, 0221, 'P', 0315, 0, 0241, 0x03, 0xe8}) + std::string(1000, 's');
  s += bytes({0246, 0});
  for (int i = 0; i < 2000; ++i) s += bytes({0317, 0});
  expect_refused(s, 1 << 20,
                 "the request's strings decode to more than 1048576 bytes "
                 "(FEATHERS_MAX_RIB_BYTES raises the limit)");
  // Strings defined from one another, each a copy.
  std::string d = bytes({0315, 0, 0241, 0x03, 0xe8}) + std::string(1000, 's');
  for (int i = 1; i < 2000; ++i) d += bytes({0316, i >> 8, i & 0xff, 0317, 0});
  expect_refused(d, 1 << 20, "the defined strings hold more than 1048576 bytes");
}

TEST(GzipRib, ReadsTransparently) {
  for (RibFormat f : {RibFormat::kAscii, RibFormat::kBinary}) {
    const std::string plain = sample(f);
    std::string packed;
    gzip_compress(plain, packed);
    ASSERT_GE(packed.size(), 2u);
    EXPECT_EQ(std::uint8_t(packed[0]), 0x1f);
    EXPECT_EQ(std::uint8_t(packed[1]), 0x8b);
    expect_same(read_all(plain), read_all(packed), rib_format_name(f));
    // Two members concatenated read as one stream.
    std::string two = packed + packed;
    EXPECT_EQ(read_all(two).size(), 2 * read_all(plain).size());
    // Deterministic: no time in the header.
    std::string again;
    gzip_compress(plain, again);
    EXPECT_EQ(packed, again);
  }
}

TEST(GzipRib, MalformedStreamsAreRefused) {
  const std::string plain = sample(RibFormat::kBinary);
  std::string packed;
  gzip_compress(plain, packed);
  std::string error;
  read_all(packed.substr(0, packed.size() / 2), &error);
  EXPECT_EQ(error.rfind("x.rib:byte ", 0), 0u) << error;
  expect_refused(packed.substr(0, packed.size() / 2), 0, "gzip: truncated");
  expect_refused(packed + "junk", 0, "gzip: bytes after the end of the compressed stream");
  std::string bad = packed;
  bad[12] = char(bad[12] ^ 0x55);
  expect_refused(bad, 0, "gzip: ");
  expect_refused(bytes({0x1f, 0x8b}), 0, "gzip: truncated");
}

TEST(GzipRib, ABombIsRefused) {
  // 64 MiB of spaces compress to some 64 kB; the limit is 1 MiB.
  std::string packed;
  gzip_compress(std::string(std::size_t(64) << 20, ' '), packed);
  EXPECT_LT(packed.size(), std::size_t(1) << 17);
  expect_refused(packed, 1 << 20,
                 "gzip: inflates to more than 1048576 bytes (FEATHERS_MAX_RIB_BYTES raises the limit)");
  // From the environment too.
  ::setenv("FEATHERS_MAX_RIB_BYTES", "1000", 1);
  expect_refused(packed, 0, "inflates to more than 1000 bytes");
  ::unsetenv("FEATHERS_MAX_RIB_BYTES");
}

void rename_folder(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
}

// The example bird, frames 1 and 2.
struct Written {
  fs::path dir;
  std::vector<fs::path> files;  ///< the .rib files, sorted by name
};

class ExampleBird : public ::testing::Test {
 protected:
  static fs::path root() {
    static const fs::path r = [] {
      std::string t = (fs::temp_directory_path() / "feathers-binrib-XXXXXX").string();
      return fs::path(::mkdtemp(t.data()));
    }();
    return r;
  }
  static void TearDownTestSuite() { fs::remove_all(root()); }

  static const Written& written(RibFormat format, RibCompression compression) {
    static std::map<std::pair<int, int>, Written> done;
    const auto key = std::make_pair(int(format), int(compression));
    auto it = done.find(key);
    if (it != done.end()) return it->second;
    Written w;
    // Folders of names of one length: payloads name pattern files in them
    // with the length of the name.
    w.dir = root() / ("f" + std::to_string(int(format)) + "c" + std::to_string(int(compression)));
    fs::create_directories(w.dir);
    const Groom groom = read_groom(std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json");
    RibgenOptions o;
    o.out_dir = w.dir.string();
    o.archive_searchpath = w.dir.string();
    o.rib_format = format;
    o.rib_compression = compression;
    Generator gen(groom, o);
    if (gen.simulated()) gen.simulate(1, 2);
    gen.write_frame(1);
    gen.write_frame(2);
    for (const auto& e : fs::directory_iterator(w.dir))
      if (e.path().extension() == ".rib") w.files.push_back(e.path().filename());
    std::sort(w.files.begin(), w.files.end());
    return done.emplace(key, std::move(w)).first->second;
  }

  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

TEST_F(ExampleBird, EveryFileReadsBackTheSameInEveryEncoding) {
  const Written& ascii = written(RibFormat::kAscii, RibCompression::kNone);
  ASSERT_GT(ascii.files.size(), 2u);
  std::size_t ascii_bytes = 0;
  for (const auto& f : ascii.files) ascii_bytes += fs::file_size(ascii.dir / f);
  for (auto [format, compression] :
       {std::pair{RibFormat::kBinary, RibCompression::kNone},
        std::pair{RibFormat::kAscii, RibCompression::kGzip},
        std::pair{RibFormat::kBinary, RibCompression::kGzip}}) {
    const Written& other = written(format, compression);
    const std::string what = std::string(rib_format_name(format)) + "+" + rib_compression_name(compression);
    ASSERT_EQ(other.files, ascii.files) << what;
    std::size_t other_bytes = 0;
    for (const auto& f : ascii.files) {
      const std::string a = read(ascii.dir / f), b = read(other.dir / f);
      other_bytes += b.size();
      if (compression == RibCompression::kGzip) {
        EXPECT_EQ(std::uint8_t(b.at(0)), 0x1f) << f;
      } else {
        EXPECT_EQ(b.find_first_of(std::string(1, char(0246))) != std::string::npos, true) << f;
      }
      // Names of files in the output folder (search paths, pattern files in
      // payloads) differ by the folder alone.
      std::vector<RibRequest> rb = read_all(b);
      for (RibRequest& r : rb)
        for (RibValue& v : r.args) {
          rename_folder(v.text, other.dir.string(), ascii.dir.string());
          for (std::string& t : v.strings) rename_folder(t, other.dir.string(), ascii.dir.string());
        }
      expect_same(read_all(a), rb, what + " " + f.string());
    }
    // Binary smaller than ASCII; gzip at most 40% of it.
    if (compression == RibCompression::kNone)
      EXPECT_LT(other_bytes, ascii_bytes) << what;
    else
      EXPECT_LE(double(other_bytes), 0.4 * double(ascii_bytes)) << what;
    std::printf("%s: %zu bytes (ASCII %zu, %.1f%%)\n", what.c_str(), other_bytes, ascii_bytes,
                100.0 * double(other_bytes) / double(ascii_bytes));
  }
}

}  // namespace
