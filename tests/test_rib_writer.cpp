// The RIB writer: string escapes, shortest round-trip floats independent of
// the locale, indentation, header and comments.
#include "feathers/core/rib_writer.h"

#include "feathers/core/numbers.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <unistd.h>
#include <limits>
#include <random>
#include <string>

namespace feathers {
namespace {

std::string rib_string(std::string_view s) {
  std::string out;
  append_rib_string(out, s);
  return out;
}

TEST(RibString, PlainTextIsQuoted) {
  EXPECT_EQ(rib_string(""), "\"\"");
  EXPECT_EQ(rib_string("feather_detail"), "\"feather_detail\"");
  EXPECT_EQ(rib_string("a b ~ {} [] # 0 9 Z"), "\"a b ~ {} [] # 0 9 Z\"");
}

TEST(RibString, EscapesQuoteBackslashNewlineReturnTab) {
  EXPECT_EQ(rib_string("say \"hi\""), "\"say \\\"hi\\\"\"");
  EXPECT_EQ(rib_string("C:\\dir\\"), "\"C:\\\\dir\\\\\"");
  EXPECT_EQ(rib_string("a\nb"), "\"a\\nb\"");
  EXPECT_EQ(rib_string("a\rb"), "\"a\\rb\"");
  EXPECT_EQ(rib_string("a\tb"), "\"a\\tb\"");
}

TEST(RibString, ControlAndHighBytesAsThreeDigitOctal) {
  EXPECT_EQ(rib_string(std::string_view("\0", 1)), "\"\\000\"");
  EXPECT_EQ(rib_string("\x01"), "\"\\001\"");
  EXPECT_EQ(rib_string("\x07"), "\"\\007\"");
  EXPECT_EQ(rib_string("\x08"), "\"\\010\"");
  EXPECT_EQ(rib_string("\x0b\x0c"), "\"\\013\\014\"");
  EXPECT_EQ(rib_string("\x1b[0m"), "\"\\033[0m\"");
  EXPECT_EQ(rib_string("\x1f"), "\"\\037\"");
  EXPECT_EQ(rib_string("\x7f"), "\"\\177\"");
  EXPECT_EQ(rib_string("\x80"), "\"\\200\"");
  EXPECT_EQ(rib_string("\xff"), "\"\\377\"");
  EXPECT_EQ(rib_string("caf\xc3\xa9"), "\"caf\\303\\251\"");
}

/// Reads a RIB string literal back, per the escapes above.
std::string unescape(const std::string& lit) {
  std::string out;
  EXPECT_GE(lit.size(), 2u);
  EXPECT_EQ(lit.front(), '"');
  EXPECT_EQ(lit.back(), '"');
  for (std::size_t i = 1; i + 1 < lit.size(); ++i) {
    const char c = lit[i];
    EXPECT_NE(c, '"') << "unescaped quote in " << lit;
    if (c != '\\') {
      EXPECT_TRUE(c >= 32 && c < 127) << "raw byte " << int(static_cast<unsigned char>(c));
      out.push_back(c);
      continue;
    }
    const char e = lit[++i];
    switch (e) {
      case 'n': out.push_back('\n'); break;
      case 'r': out.push_back('\r'); break;
      case 't': out.push_back('\t'); break;
      case '"': out.push_back('"'); break;
      case '\\': out.push_back('\\'); break;
      default: {
        EXPECT_TRUE(e >= '0' && e <= '3') << lit;
        EXPECT_TRUE(lit[i + 1] >= '0' && lit[i + 1] <= '7') << lit;
        EXPECT_TRUE(lit[i + 2] >= '0' && lit[i + 2] <= '7') << lit;
        out.push_back(char((e - '0') * 64 + (lit[i + 1] - '0') * 8 + (lit[i + 2] - '0')));
        i += 2;
      }
    }
  }
  return out;
}

TEST(RibString, EveryByteRoundTrips) {
  std::string all;
  for (int c = 0; c < 256; ++c) all.push_back(char(c));
  EXPECT_EQ(unescape(rib_string(all)), all);
  std::mt19937 rng(501);
  for (int n = 0; n < 500; ++n) {
    std::string s(std::size_t(test::uniform_int(rng, 0, 40)), '\0');
    for (char& c : s) c = char(test::uniform_int(rng, 0, 255));
    ASSERT_EQ(unescape(rib_string(s)), s);
  }
}

TEST(RibString, AppendsWithoutTouchingWhatIsThere) {
  std::string out = "Surface ";
  append_rib_string(out, "x\"y");
  EXPECT_EQ(out, "Surface \"x\\\"y\"");
}

std::string num(float v) {
  std::string out;
  {
    RibWriter w(out);
    w.request("X").num(v);
  }
  EXPECT_EQ(out.rfind("X ", 0), 0u);
  EXPECT_EQ(out.back(), '\n');
  return out.substr(2, out.size() - 3);
}

/// Significant decimal digits of a formatted number.
int digits(const std::string& s) {
  std::string m = s.substr(0, s.find_first_of("eE"));
  std::string d;
  for (char c : m)
    if (c >= '0' && c <= '9') d.push_back(c);
  const std::size_t a = d.find_first_not_of('0');
  if (a == std::string::npos) return 1;
  d = d.substr(a);
  const std::size_t b = d.find_last_not_of('0');
  return int(b + 1);
}

TEST(RibFloats, ShortestRoundTrip) {
  std::mt19937 rng(502);
  std::vector<float> values = {0.0f, 1.0f, -1.0f, 0.1f, 0.5f, 1.0f / 3.0f, 100.0f, 1e-7f,
                               123456.789f, 16777216.0f, std::numeric_limits<float>::max(),
                               std::numeric_limits<float>::min(),
                               std::numeric_limits<float>::denorm_min(), -2.5e-30f};
  for (int n = 0; n < 5000; ++n) {
    std::uint32_t u = std::uint32_t(rng());
    float v;
    std::memcpy(&v, &u, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
    values.push_back(test::uniform(rng, -1000.0f, 1000.0f));
  }
  for (float v : values) {
    const std::string s = num(v);
    const float back = std::strtof(s.c_str(), nullptr);
    std::uint32_t a, b;
    std::memcpy(&a, &v, 4);
    std::memcpy(&b, &back, 4);
    ASSERT_EQ(a, b) << s;
    // Shortest: no spelling with fewer significant digits reads back as v,
    // except that an integer in fixed notation is spelled out in full
    // (then no scientific spelling is shorter).
    int least = 1;
    char sci[64];
    for (;; ++least) {
      std::snprintf(sci, sizeof sci, "%.*e", least - 1, double(v));
      if (std::strtof(sci, nullptr) == v) break;
    }
    if (s.find_first_of(".e") == std::string::npos && digits(s) > least)
      ASSERT_LE(s.size(), std::strlen(sci)) << s << " is longer than " << sci;
    else
      ASSERT_EQ(digits(s), least) << s << " is not the shortest; " << sci << " reads back";
  }
}

TEST(RibFloats, KnownSpellings) {
  EXPECT_EQ(num(0.0f), "0");
  EXPECT_EQ(num(1.0f), "1");
  EXPECT_EQ(num(-2.5f), "-2.5");
  EXPECT_EQ(num(0.1f), "0.1");
  EXPECT_EQ(num(100.0f), "100");
  EXPECT_EQ(num(1e-7f), "1e-07");
  std::string out;
  {
    RibWriter w(out);
    w.request("X").num(42).num(-7);
  }
  EXPECT_EQ(out, "X 42 -7\n");
}

/// Builds a German (decimal comma) locale in a private folder with
/// localedef, from the glibc locale sources of Debian's "locales" package,
/// and selects it; returns false when that fails.
bool select_decimal_comma_locale(const std::string& dir) {
  const std::string cmd = "localedef -i de_DE -f UTF-8 '" + dir + "/de_DE.UTF-8' >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return false;
  ::setenv("LOCPATH", dir.c_str(), 1);
  return std::setlocale(LC_ALL, "de_DE.UTF-8") != nullptr;
}

TEST(RibFloats, LocaleIndependent) {
  char dir[] = "/tmp/feathers-locale-XXXXXX";
  ASSERT_NE(::mkdtemp(dir), nullptr);
  ASSERT_TRUE(select_decimal_comma_locale(dir))
      << "cannot build a de_DE locale with localedef (apt-get install -y locales)";
  // The locale really is in force: the C library now writes a comma.
  char printed[32];
  std::snprintf(printed, sizeof printed, "%.2f", 0.5);
  const std::string c_library = printed;
  std::string out;
  {
    RibWriter w(out);
    const float v[] = {1.5f, -0.25f};
    w.request("X").num(3.75f).floats(v, 2);
  }
  std::string direct;
  append_float(direct, 0.5f);
  std::setlocale(LC_ALL, "C");
  ::unsetenv("LOCPATH");
  std::system(("rm -rf '" + std::string(dir) + "'").c_str());
  EXPECT_EQ(c_library, "0,50");
  EXPECT_EQ(out, "X 3.75 [1.5 -0.25]\n");
  EXPECT_EQ(direct, "0.5");
}

TEST(RibWriter, RequestsArrays) {
  std::string out;
  {
    RibWriter w(out);
    const float f[] = {0.0f, 1.5f, -2.0f};
    const int i[] = {4, 7, 10};
    const char* const s[] = {"a", "b\"c", nullptr};
    w.request("Curves").str("cubic").ints(i, 3).str("nonperiodic").str("P").floats(f, 3);
    w.request("Empty").floats(f, 0).ints(i, 0);
    w.request("Names").strings(s, 3);
    w.request("Raw").raw("[1 2 3]");
  }
  EXPECT_EQ(out,
            "Curves \"cubic\" [4 7 10] \"nonperiodic\" \"P\" [0 1.5 -2]\n"
            "Empty [] []\n"
            "Names [\"a\" \"b\\\"c\" \"\"]\n"
            "Raw [1 2 3]\n");
}

TEST(RibWriter, IndentsBeginEndNesting) {
  std::string out;
  {
    RibWriter w(out);
    w.request("WorldBegin");
    EXPECT_EQ(w.depth(), 1);
    w.request("AttributeBegin");
    const float times[] = {0.0f, 1.0f};
    w.request("MotionBegin").floats(times, 2);
    EXPECT_EQ(w.depth(), 3);
    w.request("Curves").str("linear");
    w.request("MotionEnd");
    w.comment("inside");
    w.request("AttributeEnd");
    EXPECT_EQ(w.depth(), 1);
    w.request("WorldEnd");
    EXPECT_EQ(w.depth(), 0);
  }
  EXPECT_EQ(out,
            "WorldBegin\n"
            "  AttributeBegin\n"
            "    MotionBegin [0 1]\n"
            "      Curves \"linear\"\n"
            "    MotionEnd\n"
            "    # inside\n"
            "  AttributeEnd\n"
            "WorldEnd\n");
}

TEST(RibWriter, UnbalancedEndDoesNotIndentNegatively) {
  std::string out;
  {
    RibWriter w(out);
    w.request("AttributeEnd");
    EXPECT_EQ(w.depth(), 0);
    w.request("Sphere").num(1.0f);
  }
  EXPECT_EQ(out, "AttributeEnd\nSphere 1\n");
}

TEST(RibWriter, Header) {
  std::string out;
  {
    RibWriter w(out);
    w.header();
    w.request("Display").str("out.exr").str("openexr").str("rgba");
  }
  EXPECT_EQ(out, "##RenderMan RIB\nversion 3.04\nDisplay \"out.exr\" \"openexr\" \"rgba\"\n");
}

TEST(RibWriter, HeaderEndsAnOpenRequest) {
  std::string out;
  RibWriter w(out);
  w.request("Option");
  w.header();
  EXPECT_EQ(out, "Option\n##RenderMan RIB\nversion 3.04\n");
}

TEST(RibWriter, CommentsOneLineEach) {
  std::string out;
  {
    RibWriter w(out);
    w.comment("one line");
    w.request("AttributeBegin");
    w.comment("first\nsecond\nthird");
    w.request("AttributeEnd");
  }
  EXPECT_EQ(out,
            "# one line\n"
            "AttributeBegin\n"
            "  # first\n"
            "  # second\n"
            "  # third\n"
            "AttributeEnd\n");
}

TEST(RibWriter, CommentAfterOpenRequestStartsANewLine) {
  std::string out;
  RibWriter w(out);
  w.request("Sphere").num(1.0f);
  w.comment("c");
  EXPECT_EQ(out, "Sphere 1\n# c\n");
}

TEST(RibWriter, FinishAndDestructor) {
  std::string out;
  {
    RibWriter w(out);
    w.request("A");
    EXPECT_EQ(out, "A");
    w.finish();
    w.finish();
    EXPECT_EQ(out, "A\n");
    w.request("B");
  }
  EXPECT_EQ(out, "A\nB\n");
  // Appends to what is there.
  std::string more = "# before\n";
  { RibWriter(more).request("C"); }
  EXPECT_EQ(more, "# before\nC\n");
}

TEST(RibWriter, Deterministic) {
  std::mt19937 rng(503);
  std::vector<float> v(200);
  for (float& x : v) x = test::uniform(rng, -1e6f, 1e6f);
  auto write = [&] {
    std::string out;
    RibWriter w(out);
    w.request("Curves").floats(v.data(), v.size());
    w.finish();
    return out;
  };
  EXPECT_EQ(write(), write());
}

}  // namespace
}  // namespace feathers
