// Animation caches: OBJ reading and writing, frame patterns, OBJ sequences,
// PC2 point caches, and the mesh queries vertex_normals and
// triangle_u_tangent.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/geometric.hpp>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "feathers/io/cache.h"
#include "feathers/io/mesh.h"

namespace feathers {
namespace {

// ---------------------------------------------------------------------------
// Helpers

/// A fresh folder under the system's temporary folder, removed afterwards.
class CacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (std::filesystem::temp_directory_path() / "feathers_cache_XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  std::string write(const std::string& name, const std::string& text) const {
    const std::string p = path(name);
    std::ofstream out(p, std::ios::binary);
    out << text;
    EXPECT_TRUE(out.good()) << p;
    return p;
  }

  std::string dir_;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The message of the InputError f throws; a test failure when it throws none.
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

/// A grid of (nx - 1) x (ny - 1) quads in the z = 0 plane, P = (x, y, 0),
/// uv = (x / (nx - 1), y / (ny - 1)); triangles optionally instead of quads.
Mesh grid(int nx, int ny, bool triangles = false) {
  Mesh m;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.points.emplace_back(float(i), float(j), 0.0f);
      m.uvs.emplace_back(float(i) / float(nx - 1), float(j) / float(ny - 1));
    }
  auto id = [nx](int i, int j) { return j * nx + i; };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (triangles) {
        for (int v : {a, b, c, a, c, d}) m.polygon_vertices.push_back(v);
        m.polygon_sizes.push_back(3);
        m.polygon_sizes.push_back(3);
      } else {
        for (int v : {a, b, c, d}) m.polygon_vertices.push_back(v);
        m.polygon_sizes.push_back(4);
      }
    }
  m.polygon_uvs = m.polygon_vertices;
  std::size_t offset = 0;
  for (std::size_t f = 0; f < m.polygon_sizes.size(); ++f) {
    const int* v = m.polygon_vertices.data() + offset;
    for (int k = 1; k + 1 < m.polygon_sizes[f]; ++k) {
      m.triangles.emplace_back(v[0], v[k], v[k + 1]);
      m.triangle_uvs.emplace_back(v[0], v[k], v[k + 1]);
      m.triangle_polygon.push_back(int(f));
    }
    offset += std::size_t(m.polygon_sizes[f]);
  }
  return m;
}

/// Triangles only (polygon arrays filled as triangles), no uvs.
Mesh triangle_mesh(std::vector<glm::vec3> points, const std::vector<glm::ivec3>& triangles) {
  Mesh m;
  m.points = std::move(points);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    m.triangles.push_back(triangles[t]);
    m.triangle_polygon.push_back(int(t));
    m.polygon_sizes.push_back(3);
    for (int k = 0; k < 3; ++k) m.polygon_vertices.push_back(triangles[t][k]);
  }
  return m;
}

std::vector<glm::vec3> moved(const std::vector<glm::vec3>& points, int frame) {
  std::vector<glm::vec3> out = points;
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] += glm::vec3(0.1f * float(frame), std::sin(float(i + std::size_t(frame))), 0.3f);
  return out;
}

void expect_near(const glm::vec3& a, const glm::vec3& b, float tol = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tol) << "(" << a.x << ", " << a.y << ", " << a.z << ") vs (" << b.x << ", "
                             << b.y << ", " << b.z << ")";
  EXPECT_NEAR(a.y, b.y, tol) << "(" << a.x << ", " << a.y << ", " << a.z << ") vs (" << b.x << ", "
                             << b.y << ", " << b.z << ")";
  EXPECT_NEAR(a.z, b.z, tol) << "(" << a.x << ", " << a.y << ", " << a.z << ") vs (" << b.x << ", "
                             << b.y << ", " << b.z << ")";
}

bool same_bits(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof a[0]) == 0;
}

// ---------------------------------------------------------------------------
// read_obj and write_obj

TEST_F(CacheTest, ObjRoundTripIsExact) {
  Mesh m = grid(4, 3);
  // A triangle and a pentagon besides the quads.
  m.points.emplace_back(9.0f, 9.0f, 9.0f);
  m.uvs.emplace_back(0.5f, 0.5f);
  for (int v : {0, 1, 12}) m.polygon_vertices.push_back(v), m.polygon_uvs.push_back(v);
  m.polygon_sizes.push_back(3);
  for (int v : {1, 2, 6, 5, 12}) m.polygon_vertices.push_back(v), m.polygon_uvs.push_back(v);
  m.polygon_sizes.push_back(5);
  // Awkward values: shortest round-trip printing must read back bit for bit.
  std::vector<glm::vec3> points = m.points;
  points[0] = glm::vec3(0.1f, -1e-7f, 3.4028235e38f);
  points[1] = glm::vec3(1.0f / 3.0f, 1e-40f, -0.0f);
  points[2] = glm::vec3(123456.789f, -2.5f, 7.0f);
  m.uvs[3] = glm::vec2(0.7f, 1.0f / 7.0f);
  m.points = points;

  const std::string p = path("round.obj");
  write_obj(p, m, points);
  const Mesh r = read_obj(p);
  EXPECT_TRUE(same_bits(r.points, points));
  ASSERT_EQ(r.uvs.size(), m.uvs.size());
  for (std::size_t i = 0; i < m.uvs.size(); ++i) {
    EXPECT_EQ(r.uvs[i].x, m.uvs[i].x);
    EXPECT_EQ(r.uvs[i].y, m.uvs[i].y);
  }
  EXPECT_EQ(std::signbit(r.points[1].z), true);
  EXPECT_EQ(r.polygon_sizes, m.polygon_sizes);
  EXPECT_EQ(r.polygon_vertices, m.polygon_vertices);
  EXPECT_EQ(r.polygon_uvs, m.polygon_uvs);
  // 6 quads, a triangle and a pentagon: 12 + 1 + 3 triangles.
  ASSERT_EQ(r.triangles.size(), 16u);
  EXPECT_EQ(r.triangle_uvs.size(), 16u);
  EXPECT_EQ(r.triangle_polygon.size(), 16u);
  EXPECT_EQ(r.triangles[12], glm::ivec3(0, 1, 12));
  EXPECT_EQ(r.triangle_polygon[12], 6);
  EXPECT_EQ(r.triangles[15], glm::ivec3(1, 5, 12));
  EXPECT_EQ(r.triangle_polygon[15], 7);
  // No temporary file is left beside it.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(CacheTest, ObjRoundTripWithoutUvs) {
  Mesh m = grid(3, 3);
  m.uvs.clear();
  m.polygon_uvs.clear();
  m.triangle_uvs.clear();
  const std::string p = path("plain.obj");
  write_obj(p, m, m.points);
  const std::string text = read_bytes(p);
  EXPECT_EQ(text.find("vt"), std::string::npos);
  EXPECT_EQ(text.find('/'), std::string::npos);
  EXPECT_NE(text.find("\nf 1 2 5 4\n"), std::string::npos) << text;
  const Mesh r = read_obj(p);
  EXPECT_FALSE(r.has_uvs());
  EXPECT_TRUE(r.polygon_uvs.empty());
  EXPECT_TRUE(r.triangle_uvs.empty());
  EXPECT_TRUE(same_bits(r.points, m.points));
  EXPECT_EQ(r.polygon_vertices, m.polygon_vertices);
  EXPECT_EQ(r.triangles.size(), 8u);
}

TEST_F(CacheTest, WriteObjWritesVAndVtCorners) {
  const Mesh m = grid(2, 2);
  const std::string p = path("one.obj");
  write_obj(p, m, m.points);
  EXPECT_EQ(read_bytes(p),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
            "vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
            "f 1/1 2/2 4/4 3/3\n");
}

TEST_F(CacheTest, WriteObjOfATriangleOnlyMesh) {
  Mesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  const std::string p = path("tri.obj");
  write_obj(p, m, m.points);
  EXPECT_EQ(read_bytes(p), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
}

TEST_F(CacheTest, WriteObjRefusesNonFinitePositions) {
  const Mesh m = grid(2, 2);
  std::vector<glm::vec3> points = m.points;
  points[2].y = std::numeric_limits<float>::infinity();
  EXPECT_THROW(write_obj(path("bad.obj"), m, points), std::invalid_argument);
  EXPECT_THROW(write_obj(path("bad.obj"), m, {}), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(path("bad.obj")));
}

TEST_F(CacheTest, QuadsAndPolygonsAreFannedIntoTriangles) {
  const std::string p = write("fan.obj",
                              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                              "f 1 2 3 4\n"
                              "f 1 4 5\n"
                              "f 5 1 2 3 4\n");
  const Mesh m = read_obj(p);
  EXPECT_EQ(m.polygon_sizes, (std::vector<int>{4, 3, 5}));
  EXPECT_EQ(m.polygon_vertices, (std::vector<int>{0, 1, 2, 3, 0, 3, 4, 4, 0, 1, 2, 3}));
  const std::vector<glm::ivec3> expected = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4},
                                            {4, 0, 1}, {4, 1, 2}, {4, 2, 3}};
  EXPECT_EQ(m.triangles, expected);
  EXPECT_EQ(m.triangle_polygon, (std::vector<int>{0, 0, 1, 2, 2, 2}));
  EXPECT_FALSE(m.has_uvs());
  EXPECT_TRUE(m.triangle_uvs.empty());
}

TEST_F(CacheTest, NegativeIndicesCountBackFromTheCurrentEnd) {
  const std::string p = write("neg.obj",
                              "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                              "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                              "f -4/-4 -3/-3 -2/-2 -1/-1\n"
                              "v 5 5 5\n"
                              "vt 0.5 0.5\n"
                              "f -1/-1 -5/-5 -4/-4\n");
  const Mesh m = read_obj(p);
  EXPECT_EQ(m.polygon_vertices, (std::vector<int>{0, 1, 2, 3, 4, 0, 1}));
  EXPECT_EQ(m.polygon_uvs, (std::vector<int>{0, 1, 2, 3, 4, 0, 1}));
  EXPECT_EQ(m.triangles.back(), glm::ivec3(4, 0, 1));
  EXPECT_EQ(m.triangle_uvs.back(), glm::ivec3(4, 0, 1));
}

TEST_F(CacheTest, AllCornerForms) {
  const std::string head =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\n";
  {
    const Mesh m = read_obj(write("vvn.obj", head + "f 1//1 2//2 3//3\n"));
    EXPECT_EQ(m.polygon_vertices, (std::vector<int>{0, 1, 2}));
    EXPECT_FALSE(m.has_uvs());  // vt lines no face uses are dropped
    EXPECT_TRUE(m.polygon_uvs.empty());
  }
  {
    const Mesh m = read_obj(write("vvtvn.obj", head + "f 1/3/1 2/1/2 3/2/3\n"));
    EXPECT_EQ(m.polygon_vertices, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(m.polygon_uvs, (std::vector<int>{2, 0, 1}));
    EXPECT_EQ(m.triangle_uvs, (std::vector<glm::ivec3>{{2, 0, 1}}));
    EXPECT_TRUE(m.has_uvs());
  }
  {
    const Mesh m = read_obj(write("vvt.obj", head + "f 1/1 2/2 3/3\n"));
    EXPECT_EQ(m.polygon_uvs, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(m.uvs[1], glm::vec2(1.0f, 0.0f));
  }
}

TEST_F(CacheTest, OtherStatementsCommentsAndLineEndingsAreIgnored) {
  const std::string p = write("misc.obj",
                              "# a comment\r\n"
                              "mtllib bird.mtl\r\n"
                              "o bird\r\n"
                              "g body\r\n"
                              "s 1\r\n"
                              "usemtl skin\r\n"
                              "  v  0 0 0\r\n"
                              "\tv 1 0 0 1.0\r\n"        // w
                              "v 0 1 0 0.5 0.5 0.5\r\n"  // a vertex colour
                              "v +2 \\\r\n 3e0 -4.5e-1 # continued\r\n"
                              "vt 0.25\r\n"  // v defaults to 0
                              "vt 0 1 0\r\n"
                              "vn 0 0 1\r\n"
                              "vp 0.5\r\n"
                              "l 1 2\r\n"
                              "p 3\r\n"
                              "\r\n"
                              "f 1/1 2/1 3/2 # a trailing comment\r\n"
                              "f 1/1 4/2 2/1");  // no final newline
  const Mesh m = read_obj(p);
  ASSERT_EQ(m.points.size(), 4u);
  EXPECT_EQ(m.points[3], glm::vec3(2.0f, 3.0f, -0.45f));
  EXPECT_EQ(m.uvs, (std::vector<glm::vec2>{{0.25f, 0.0f}, {0.0f, 1.0f}}));
  EXPECT_EQ(m.polygon_sizes, (std::vector<int>{3, 3}));
  EXPECT_EQ(m.polygon_vertices, (std::vector<int>{0, 1, 2, 0, 3, 1}));
  // The line count goes on past a continued line.
  EXPECT_EQ(error_of([&] {
              read_obj(write("lines.obj", "v 0 0 \\\n0\nv 1 0 0\nv 0 1 0\nf 1 2 3\r\nf 1 2 9\n"));
            }),
            path("lines.obj") + ":6: face index 9 is out of range (3 vertices)");
}

TEST_F(CacheTest, StatementsLongerThanTheReadBufferAndContinuedLines) {
  // About 1.5 MB of continued vertex lines and one face line of 400 kB.
  const int n = 60000;
  std::string continued, plain;
  for (int i = 0; i < n; ++i) {
    const std::string x = std::to_string(i), y = std::to_string(i % 7);
    continued += "v " + x + " \\\n" + y + " \\\r\n  0.5\n";
    plain += "v " + x + " " + y + " 0.5\n";
  }
  std::string face = "f";
  for (int i = 1; i <= n; ++i) face += " " + std::to_string(i);
  face += "\n";
  const Mesh a = read_obj(write("continued.obj", continued + face));
  const Mesh b = read_obj(write("plain.obj", plain + face));
  ASSERT_EQ(a.points.size(), std::size_t(n));
  EXPECT_TRUE(same_bits(a.points, b.points));
  EXPECT_EQ(a.points[12345], glm::vec3(12345.0f, float(12345 % 7), 0.5f));
  EXPECT_EQ(a.polygon_sizes, (std::vector<int>{n}));
  EXPECT_EQ(a.triangles.size(), std::size_t(n - 2));
  EXPECT_EQ(a.triangles.back(), glm::ivec3(0, n - 2, n - 1));
  // Line numbers count every continued line.
  EXPECT_EQ(error_of([&] { read_obj(write("bad.obj", continued + face + "f 1 2 x\n")); }),
            path("bad.obj") + ":" + std::to_string(3 * n + 2) + ": malformed face corner 'x'");
}

TEST_F(CacheTest, EmptyFileIsAnEmptyMesh) {
  const Mesh m = read_obj(write("empty.obj", ""));
  EXPECT_TRUE(m.points.empty());
  EXPECT_TRUE(m.triangles.empty());
}

// ---------------------------------------------------------------------------
// read_obj errors

class ObjErrorTest : public CacheTest {
 protected:
  /// The error of reading text as m.obj.
  std::string error(const std::string& text) {
    const std::string p = write("m.obj", text);
    return error_of([&] { read_obj(p); });
  }
  std::string at(int line, const std::string& what) const {
    return path("m.obj") + ":" + std::to_string(line) + ": " + what;
  }
  const std::string quad_ = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  const std::string quad_uv_ = quad_ + "vt 0 0\nvt 1 0\nvt 1 1\n";
};

TEST_F(ObjErrorTest, FaceIndexOutOfRange) {
  EXPECT_EQ(error(quad_ + "f 1 2 5\n"), at(5, "face index 5 is out of range (4 vertices)"));
  EXPECT_EQ(error(quad_ + "f 1 2 0\n"), at(5, "face index 0 is out of range (4 vertices)"));
  EXPECT_EQ(error(quad_ + "f 1 -5 2\n"), at(5, "face index -5 is out of range (4 vertices)"));
  EXPECT_EQ(error(quad_ + "f 1 2 3\nf 1 2 99999999999\n"),
            at(6, "face index 99999999999 is out of range (4 vertices)"));
  // Vertices defined later count for positive indices, not for negative ones.
  EXPECT_NO_THROW(read_obj(write("fwd.obj", "f 1 2 3\n" + quad_)));
  EXPECT_EQ(error("v 0 0 0\nf -1 -2 -3\n" + quad_),
            at(2, "face index -2 is out of range (1 vertex)"));
}

TEST_F(ObjErrorTest, UvIndexOutOfRange) {
  EXPECT_EQ(error(quad_uv_ + "f 1/1 2/2 3/4\n"), at(8, "uv index 4 is out of range (3 uvs)"));
  EXPECT_EQ(error(quad_uv_ + "f 1/1 2/-4 3/3\n"), at(8, "uv index -4 is out of range (3 uvs)"));
  EXPECT_EQ(error(quad_ + "f 1/1 2/1 3/1\n"), at(5, "uv index 1 is out of range (0 uvs)"));
}

TEST_F(ObjErrorTest, NonFiniteAndMalformedNumbers) {
  EXPECT_EQ(error("v 0 0 0\nv 1 nan 0\n"), at(2, "non-finite number 'nan'"));
  EXPECT_EQ(error("v 0 0 inf\n"), at(1, "non-finite number 'inf'"));
  EXPECT_EQ(error("v 0 0 -infinity\n"), at(1, "non-finite number '-infinity'"));
  EXPECT_EQ(error("v 0 1e39 0\n"), at(1, "non-finite number '1e39'"));
  EXPECT_EQ(error("v 0 1e999 0\n"), at(1, "non-finite number '1e999'"));
  EXPECT_EQ(error("v 0 0 0\nvt 0.5 nan\n"), at(2, "non-finite number 'nan'"));
  EXPECT_EQ(error("v 0 1.5x 0\n"), at(1, "malformed number '1.5x'"));
  EXPECT_EQ(error("v 0 1,5 0\n"), at(1, "malformed number '1,5'"));
  EXPECT_EQ(error("v 0 0 0 abc\n"), at(1, "malformed number 'abc'"));
  EXPECT_EQ(error("v 0 0\n"), at(1, "vertex 0 has 2 coordinates, 3 needed"));
  EXPECT_EQ(error("v 0 0 0\nv\n"), at(2, "vertex 1 has 0 coordinates, 3 needed"));
  EXPECT_EQ(error("vt\n"), at(1, "texture coordinate without values"));
  // Too small for a float is zero, not an error.
  const Mesh m = read_obj(write("tiny.obj", "v 1e-50 -1e-999 1e-40\n"));
  EXPECT_EQ(m.points[0].x, 0.0f);
  EXPECT_EQ(m.points[0].y, 0.0f);
  EXPECT_TRUE(std::signbit(m.points[0].y));
  EXPECT_GT(m.points[0].z, 0.0f);
}

TEST_F(ObjErrorTest, MalformedCorners) {
  EXPECT_EQ(error(quad_ + "f 1 2 x\n"), at(5, "malformed face corner 'x'"));
  EXPECT_EQ(error(quad_ + "f 1 2 3/\n"), at(5, "malformed face corner '3/'"));
  EXPECT_EQ(error(quad_ + "f 1 2 3//\n"), at(5, "malformed face corner '3//'"));
  EXPECT_EQ(error(quad_ + "f 1 2 3/1/2/3\n"), at(5, "malformed face corner '3/1/2/3'"));
  EXPECT_EQ(error(quad_ + "f 1 2 1.5\n"), at(5, "malformed face corner '1.5'"));
}

TEST_F(ObjErrorTest, FacesWithFewerThanThreeVertices) {
  EXPECT_EQ(error(quad_ + "f 1 2\n"), at(5, "face has 2 vertices, at least 3 needed"));
  EXPECT_EQ(error(quad_ + "f 1\n"), at(5, "face has 1 vertex, at least 3 needed"));
  EXPECT_EQ(error(quad_ + "f\n"), at(5, "face has 0 vertices, at least 3 needed"));
  EXPECT_EQ(error(quad_ + "f # 1 2 3\n"), at(5, "face has 0 vertices, at least 3 needed"));
}

TEST_F(ObjErrorTest, FaceWithMoreVerticesThanTheLimitIsRefused) {
  // Two bytes of "f 1 1 1 ..." per corner would fan into a triangle each.
  const std::size_t limit = std::size_t(1) << 20;
  std::string face = "f";
  face.reserve(2 * limit + 8);
  for (std::size_t i = 0; i <= limit; ++i) face += " 1";
  EXPECT_EQ(error(quad_ + face + "\n"),
            at(5,
               "face has more than 1048576 vertices, the limit (raise it with "
               "FEATHERS_MAX_FACE_VERTICES)"));
}

TEST_F(ObjErrorTest, FaceVertexLimitFromTheEnvironment) {
  ASSERT_EQ(::setenv("FEATHERS_MAX_FACE_VERTICES", "3", 1), 0);
  const std::string refused = error(quad_ + "f 1 2 3 4\n");
  std::size_t accepted = 0;
  EXPECT_NO_THROW(accepted = read_obj(write("ok.obj", quad_ + "f 1 2 3\n")).triangles.size());
  ASSERT_EQ(::setenv("FEATHERS_MAX_FACE_VERTICES", "lots", 1), 0);
  const std::string bad = error(quad_ + "f 1 2 3\n");
  ASSERT_EQ(::unsetenv("FEATHERS_MAX_FACE_VERTICES"), 0);
  EXPECT_EQ(refused, at(5,
                        "face has more than 3 vertices, the limit (raise it with "
                        "FEATHERS_MAX_FACE_VERTICES)"));
  EXPECT_EQ(accepted, 1u);
  EXPECT_EQ(bad, "FEATHERS_MAX_FACE_VERTICES=lots: expected a positive integer");
}

TEST_F(ObjErrorTest, FacesMixingCornersWithAndWithoutUvs) {
  EXPECT_EQ(error(quad_uv_ + "f 1/1 2 3/3\n"), at(8, "face mixes corners with and without uvs"));
  EXPECT_EQ(error(quad_uv_ + "f 1//1 2/2 3/3\n"), at(8, "face mixes corners with and without uvs"));
  EXPECT_EQ(error(quad_uv_ + "f 1/1 2/2 3/3\nf 1 3 4\n"),
            at(9, "face has no uvs but the first face (line 8) has"));
  EXPECT_EQ(error(quad_uv_ + "f 1 2 3\n\nf 1/1 3/3 4/2\n"),
            at(10, "face has uvs but the first face (line 8) has none"));
}

TEST_F(ObjErrorTest, MissingOrUnreadableFile) {
  EXPECT_EQ(error_of([&] { read_obj(path("none.obj")); }),
            path("none.obj") + ": cannot read: No such file or directory");
  std::filesystem::create_directory(path("folder.obj"));
  EXPECT_EQ(error_of([&] { read_obj(path("folder.obj")); }),
            path("folder.obj") + ": cannot read: Is a directory");
}

// ---------------------------------------------------------------------------
// frame_path

TEST(FramePath, HashRunsArePaddedToTheirLength) {
  EXPECT_EQ(frame_path("bird.####.obj", 12), "bird.0012.obj");
  EXPECT_EQ(frame_path("bird.####.obj", 0), "bird.0000.obj");
  EXPECT_EQ(frame_path("bird.####.obj", 123456), "bird.123456.obj");
  EXPECT_EQ(frame_path("bird.#.obj", 12), "bird.12.obj");
  EXPECT_EQ(frame_path("bird_##", 7), "bird_07");
  EXPECT_EQ(frame_path("f####/bird.####.obj", 3), "f0003/bird.0003.obj");
}

TEST(FramePath, PrintfForms) {
  EXPECT_EQ(frame_path("bird.%04d.obj", 12), "bird.0012.obj");
  EXPECT_EQ(frame_path("bird.%d.obj", 12), "bird.12.obj");
  EXPECT_EQ(frame_path("bird.%d.obj", 0), "bird.0.obj");
  EXPECT_EQ(frame_path("bird.%06d.obj", 42), "bird.000042.obj");
  EXPECT_EQ(frame_path("bird.%3d.obj", 5), "bird.  5.obj");
  EXPECT_EQ(frame_path("100%%/bird.%02d.obj", 5), "100%/bird.05.obj");
}

TEST(FramePath, NegativeFramesCountTheSignInTheWidth) {
  EXPECT_EQ(frame_path("bird.%04d.obj", -12), "bird.-012.obj");
  EXPECT_EQ(frame_path("bird.####.obj", -12), "bird.-012.obj");
  EXPECT_EQ(frame_path("bird.%d.obj", -3), "bird.-3.obj");
  EXPECT_EQ(frame_path("bird.#.obj", -3), "bird.-3.obj");
  EXPECT_EQ(frame_path("bird.####.obj", -12345), "bird.-12345.obj");
  char expected[32];
  std::snprintf(expected, sizeof expected, "%04d", -7);
  EXPECT_EQ(frame_path("%04d", -7), expected);
}

TEST(FramePath, APatternWithoutFrameNumberIsAnError) {
  EXPECT_EQ(error_of([] { frame_path("bird.obj", 1); }),
            "bird.obj: the file pattern has no frame number (#### or %04d)");
  EXPECT_EQ(error_of([] { frame_path("bird.%s.obj", 1); }),
            "bird.%s.obj: the file pattern has no frame number (#### or %04d)");
  EXPECT_EQ(error_of([] { frame_path("bird.%%d.obj", 1); }),
            "bird.%%d.obj: the file pattern has no frame number (#### or %04d)");
}

// ---------------------------------------------------------------------------
// OBJ sequences

class ObjSequenceTest : public CacheTest {
 protected:
  void SetUp() override {
    CacheTest::SetUp();
    rest_ = grid(3, 2);
    pattern_ = path("bird.####.obj");
    for (int f = 1; f <= 3; ++f) {
      frames_.push_back(moved(rest_.points, f));
      write_obj(frame_path(pattern_, f), rest_, frames_.back());
    }
  }
  std::string frame_file(int f) const { return frame_path(pattern_, f); }

  Mesh rest_;
  std::string pattern_;
  std::vector<std::vector<glm::vec3>> frames_;
};

TEST_F(ObjSequenceTest, ReadsEveryFrame) {
  const auto cache = AnimationCache::obj_sequence(pattern_, 2);
  EXPECT_EQ(cache->first_frame(), 1);
  EXPECT_EQ(cache->last_frame(), 3);
  EXPECT_TRUE(same_bits(cache->rest().points, frames_[1]));
  EXPECT_EQ(cache->rest().polygon_vertices, rest_.polygon_vertices);
  EXPECT_EQ(cache->rest().triangles, rest_.triangles);
  EXPECT_EQ(cache->rest().triangle_uvs, rest_.triangle_uvs);
  EXPECT_EQ(cache->rest().uvs, rest_.uvs);
  for (int f = 1; f <= 3; ++f) EXPECT_TRUE(same_bits(cache->positions(f), frames_[f - 1])) << f;
  // The printf form names the same files.
  const auto printf_cache = AnimationCache::obj_sequence(path("bird.%04d.obj"), 1);
  EXPECT_EQ(printf_cache->first_frame(), 1);
  EXPECT_EQ(printf_cache->last_frame(), 3);
  EXPECT_TRUE(same_bits(printf_cache->positions(3), frames_[2]));
}

TEST_F(ObjSequenceTest, FrameRangeStopsAtTheFirstGap) {
  write_obj(frame_file(5), rest_, rest_.points);
  write_obj(frame_file(-1), rest_, rest_.points);
  const auto cache = AnimationCache::obj_sequence(pattern_, 3);
  EXPECT_EQ(cache->first_frame(), 1);
  EXPECT_EQ(cache->last_frame(), 3);
  write_obj(frame_file(0), rest_, rest_.points);
  write_obj(frame_file(4), rest_, rest_.points);
  const auto longer = AnimationCache::obj_sequence(pattern_, 3);
  EXPECT_EQ(longer->first_frame(), -1);
  EXPECT_EQ(longer->last_frame(), 5);
  EXPECT_TRUE(same_bits(longer->positions(-1), rest_.points));
}

TEST_F(ObjSequenceTest, MissingFrames) {
  const auto cache = AnimationCache::obj_sequence(pattern_, 1);
  EXPECT_EQ(error_of([&] { cache->positions(4); }), frame_file(4) + ": frame 4 is missing");
  std::filesystem::remove(frame_file(2));
  EXPECT_EQ(error_of([&] { cache->positions(2); }), frame_file(2) + ": frame 2 is missing");
  EXPECT_EQ(error_of([&] { AnimationCache::obj_sequence(pattern_, 7); }),
            frame_file(7) + ": the rest frame 7 is missing");
  EXPECT_EQ(error_of([&] { AnimationCache::obj_sequence(path("bird.obj"), 1); }),
            path("bird.obj") + ": the file pattern has no frame number (#### or %04d)");
}

TEST_F(ObjSequenceTest, ChangedVertexCount) {
  const auto cache = AnimationCache::obj_sequence(pattern_, 1);
  Mesh more = rest_;
  more.points.push_back(glm::vec3(7.0f));
  write_obj(frame_file(3), more, more.points);
  EXPECT_EQ(error_of([&] { cache->positions(3); }),
            frame_file(3) + ": frame 3 has 7 vertices, the rest frame 6");
}

TEST_F(ObjSequenceTest, ChangedTopology) {
  const auto cache = AnimationCache::obj_sequence(pattern_, 1);
  Mesh other = rest_;
  std::swap(other.polygon_vertices[5], other.polygon_vertices[6]);
  write_obj(frame_file(3), other, other.points);
  EXPECT_EQ(error_of([&] { cache->positions(3); }),
            frame_file(3) + ": frame 3: face 1 has other vertices than in the rest frame");

  Mesh fewer_faces = rest_;
  fewer_faces.polygon_sizes.pop_back();
  fewer_faces.polygon_vertices.resize(4);
  fewer_faces.polygon_uvs.resize(4);
  write_obj(frame_file(3), fewer_faces, fewer_faces.points);
  EXPECT_EQ(error_of([&] { cache->positions(3); }),
            frame_file(3) + ": frame 3 has 1 face, the rest frame 2");

  // Same corners split differently: a quad as two triangles.
  write(std::filesystem::path(frame_file(3)).filename().string(),
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nf 1 2 5\nf 1 5 4\n");
  EXPECT_EQ(error_of([&] { cache->positions(3); }),
            frame_file(3) + ": frame 3: face 0 has other vertices than in the rest frame");
}

TEST_F(ObjSequenceTest, NonFiniteVertexAndBadLines) {
  const auto cache = AnimationCache::obj_sequence(pattern_, 1);
  std::string text = read_bytes(frame_file(2));
  const std::size_t second_line = text.find('\n') + 1;
  text.replace(second_line, text.find(' ', second_line + 2) - second_line, "v nan");
  write(std::filesystem::path(frame_file(2)).filename().string(), text);
  EXPECT_EQ(error_of([&] { cache->positions(2); }),
            frame_file(2) + ":2: non-finite number 'nan' (frame 2)");
  write(std::filesystem::path(frame_file(3)).filename().string(),
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nf 1 2 9 4\nf 2 3 6 5\n");
  EXPECT_EQ(error_of([&] { cache->positions(3); }),
            frame_file(3) + ":7: face index 9 is out of range (6 vertices) (frame 3)");
}

// ---------------------------------------------------------------------------
// PC2

class Pc2Test : public CacheTest {
 protected:
  void SetUp() override {
    CacheTest::SetUp();
    rest_ = grid(2, 2);
    rest_path_ = path("bird.obj");
    write_obj(rest_path_, rest_, rest_.points);
    for (int s = 0; s < 3; ++s) frames_.push_back(moved(rest_.points, s));
    pc2_ = path("bird.pc2");
  }

  /// Writes the frames, then overwrites bytes at offset.
  void write_patched(std::size_t offset, const void* bytes, std::size_t n, float start = 1.0f,
                     float rate = 1.0f) {
    write_pc2(pc2_, frames_, start, rate);
    std::string data = read_bytes(pc2_);
    data.replace(offset, n, static_cast<const char*>(bytes), n);
    write("bird.pc2", data);
  }
  std::string open_error() {
    return error_of([&] { AnimationCache::pc2(rest_path_, pc2_); });
  }

  Mesh rest_;
  std::string rest_path_, pc2_;
  std::vector<std::vector<glm::vec3>> frames_;
};

std::uint32_t u32_at(const std::string& d, std::size_t o) {
  const auto* p = reinterpret_cast<const unsigned char*>(d.data() + o);
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}
float f32_at(const std::string& d, std::size_t o) {
  const std::uint32_t u = u32_at(d, o);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

TEST_F(Pc2Test, FileLayoutIsLittleEndianPc2) {
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  const std::string d = read_bytes(pc2_);
  ASSERT_EQ(d.size(), 32u + 3u * 4u * 12u);
  EXPECT_EQ(d.substr(0, 12), std::string("POINTCACHE2\0", 12));
  EXPECT_EQ(u32_at(d, 12), 1u);
  EXPECT_EQ(u32_at(d, 16), 4u);
  EXPECT_EQ(f32_at(d, 20), 1.0f);
  EXPECT_EQ(f32_at(d, 24), 1.0f);
  EXPECT_EQ(u32_at(d, 28), 3u);
  EXPECT_EQ(f32_at(d, 32 + 12 * 4 + 12 * 2 + 4), frames_[1][2].y);
}

TEST_F(Pc2Test, RoundTrip) {
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  const auto cache = AnimationCache::pc2(rest_path_, pc2_);
  EXPECT_EQ(cache->first_frame(), 1);
  EXPECT_EQ(cache->last_frame(), 3);
  EXPECT_TRUE(same_bits(cache->rest().points, rest_.points));
  EXPECT_EQ(cache->rest().triangles, rest_.triangles);
  for (int f = 1; f <= 3; ++f) EXPECT_TRUE(same_bits(cache->positions(f), frames_[f - 1])) << f;
}

TEST_F(Pc2Test, StartFrameAndSampleRate) {
  write_pc2(pc2_, frames_, 10.0f, 2.0f);  // frames 10, 12, 14
  auto cache = AnimationCache::pc2(rest_path_, pc2_);
  EXPECT_EQ(cache->first_frame(), 10);
  EXPECT_EQ(cache->last_frame(), 14);
  EXPECT_TRUE(same_bits(cache->positions(12), frames_[1]));
  EXPECT_TRUE(same_bits(cache->positions(14), frames_[2]));
  EXPECT_EQ(error_of([&] { cache->positions(11); }),
            pc2_ + ": frame 11 falls between samples (start frame 10, sample rate 2)");
  EXPECT_EQ(error_of([&] { cache->positions(16); }),
            pc2_ + ": frame 16 is outside the cache (frames 10 to 14)");

  write_pc2(pc2_, frames_, -1.0f, 0.5f);  // samples at -1, -0.5, 0
  cache = AnimationCache::pc2(rest_path_, pc2_);
  EXPECT_EQ(cache->first_frame(), -1);
  EXPECT_EQ(cache->last_frame(), 0);
  EXPECT_TRUE(same_bits(cache->positions(0), frames_[2]));
  EXPECT_TRUE(same_bits(cache->positions(-1), frames_[0]));

  write_pc2(pc2_, frames_, 0.5f, 0.5f);  // samples at 0.5, 1, 1.5
  cache = AnimationCache::pc2(rest_path_, pc2_);
  EXPECT_EQ(cache->first_frame(), 1);
  EXPECT_EQ(cache->last_frame(), 1);
  EXPECT_TRUE(same_bits(cache->positions(1), frames_[1]));

  std::vector<std::vector<glm::vec3>> many(31, rest_.points);
  many[30][0].x = 42.0f;
  write_pc2(pc2_, many, 1.0f, 1.0f / 3.0f);  // inexact rate: frames 1 to 11
  cache = AnimationCache::pc2(rest_path_, pc2_);
  EXPECT_EQ(cache->first_frame(), 1);
  EXPECT_EQ(cache->last_frame(), 11);
  EXPECT_EQ(cache->positions(11)[0].x, 42.0f);

  write_pc2(pc2_, frames_, 0.25f, 0.25f);  // 0.25, 0.5, 0.75: no integer frame
  EXPECT_EQ(open_error(),
            pc2_ + ": no sample falls on an integer frame (start frame 0.25, sample rate 0.25)");
}

TEST_F(Pc2Test, FrameOutsideTheCache) {
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  const auto cache = AnimationCache::pc2(rest_path_, pc2_);
  EXPECT_EQ(error_of([&] { cache->positions(99); }),
            pc2_ + ": frame 99 is outside the cache (frames 1 to 3)");
  EXPECT_EQ(error_of([&] { cache->positions(0); }),
            pc2_ + ": frame 0 is outside the cache (frames 1 to 3)");
  EXPECT_EQ(error_of([&] { cache->positions(std::numeric_limits<int>::min()); }),
            pc2_ + ": frame -2147483648 is outside the cache (frames 1 to 3)");
}

TEST_F(Pc2Test, BadMagicAndVersion) {
  write_patched(0, "POINTCACHE3", 11);
  EXPECT_EQ(open_error(), pc2_ + ": not a PC2 file (no POINTCACHE2 signature)");
  const std::uint32_t two = 2;  // tests run on little-endian machines
  write_patched(12, &two, 4);
  EXPECT_EQ(open_error(), pc2_ + ": version 2, only version 1 is read");
}

TEST_F(Pc2Test, WrongPointCount) {
  for (auto& f : frames_) f.pop_back();
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  EXPECT_EQ(open_error(), pc2_ + ": 3 points, but the rest OBJ " + rest_path_ + " has 4 vertices");
}

TEST_F(Pc2Test, TruncatedOrLongerFile) {
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  const std::string d = read_bytes(pc2_);
  write("bird.pc2", d.substr(0, d.size() - 1));
  EXPECT_EQ(open_error(), pc2_ + ": 175 bytes, 176 expected for 3 samples of 4 points (truncated)");
  write("bird.pc2", d + "x");
  EXPECT_EQ(open_error(), pc2_ + ": 177 bytes, 176 expected for 3 samples of 4 points");
  write("bird.pc2", d.substr(0, 20));
  EXPECT_EQ(open_error(), pc2_ + ": truncated header (20 bytes, 32 needed)");
  write("bird.pc2", "");
  EXPECT_EQ(open_error(), pc2_ + ": truncated header (0 bytes, 32 needed)");
}

TEST_F(Pc2Test, BadRateStartOrSamples) {
  const float zero = 0.0f, negative = -1.0f, nan = std::numeric_limits<float>::quiet_NaN();
  write_patched(24, &zero, 4);
  EXPECT_EQ(open_error(), pc2_ + ": sample rate 0, must be > 0");
  write_patched(24, &negative, 4);
  EXPECT_EQ(open_error(), pc2_ + ": sample rate -1, must be > 0");
  write_patched(20, &nan, 4);
  EXPECT_EQ(open_error(), pc2_ + ": the start frame is not finite");
  frames_.clear();
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  const std::uint32_t four = 4;
  write_patched(16, &four, 4);
  EXPECT_EQ(open_error(), pc2_ + ": 0 samples, at least 1 needed");
}

TEST_F(Pc2Test, AbsurdHeaderIsRefusedBeforeAnyAllocation) {
  // The most a header can claim (2^31 - 1 points and samples: 5 * 10^19
  // bytes) is refused from the header and the file's size alone.
  const std::int32_t most = std::numeric_limits<std::int32_t>::max();
  write_patched(16, &most, 4);
  EXPECT_EQ(open_error(),
            pc2_ + ": 2147483647 points, but the rest OBJ " + rest_path_ + " has 4 vertices");
  write_patched(28, &most, 4);
  EXPECT_EQ(open_error(), pc2_ +
                              ": 176 bytes, 103079215088 expected for 2147483647 samples of "
                              "4 points (truncated)");
}

TEST_F(Pc2Test, MissingFiles) {
  EXPECT_EQ(open_error(), pc2_ + ": cannot read: No such file or directory");
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  EXPECT_EQ(error_of([&] { AnimationCache::pc2(path("none.obj"), pc2_); }),
            path("none.obj") + ": cannot read: No such file or directory");
}

TEST_F(Pc2Test, NonFiniteValueNamesFrameAndVertex) {
  frames_[1][2].y = std::numeric_limits<float>::infinity();
  frames_[1][2].x = 0.5f;
  frames_[1][2].z = -2.0f;
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  const auto cache = AnimationCache::pc2(rest_path_, pc2_);
  EXPECT_NO_THROW(cache->positions(1));
  EXPECT_EQ(error_of([&] { cache->positions(2); }),
            pc2_ + ": frame 2: vertex 2 has a non-finite position (0.5, inf, -2)");
}

TEST_F(Pc2Test, FileShrunkAfterOpening) {
  write_pc2(pc2_, frames_, 1.0f, 1.0f);
  const auto cache = AnimationCache::pc2(rest_path_, pc2_);
  ASSERT_EQ(::truncate(pc2_.c_str(), 32 + 4 * 12 * 2 + 5), 0);
  EXPECT_NO_THROW(cache->positions(2));
  EXPECT_EQ(error_of([&] { cache->positions(3); }),
            pc2_ + ": frame 3: the file is shorter than its header says");
}

// ---------------------------------------------------------------------------
// Thread safety

template <class Check>
void from_four_threads(const AnimationCache& cache, int first, int last, Check check) {
  std::vector<std::vector<glm::vec3>> sequential;
  for (int f = first; f <= last; ++f) sequential.push_back(cache.positions(f));
  std::atomic<int> mismatches{0}, errors{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 8; ++round)
        for (int k = 0; k <= last - first; ++k) {
          const int f = first + (k * 7 + t * 3 + round) % (last - first + 1);
          try {
            if (!same_bits(cache.positions(f), sequential[std::size_t(f - first)])) ++mismatches;
          } catch (const std::exception&) {
            ++errors;
          }
        }
    });
  for (auto& t : threads) t.join();
  check(mismatches.load(), errors.load());
}

TEST_F(CacheTest, ConcurrentPositionsEqualSequentialOnes) {
  const Mesh m = grid(40, 30);
  std::vector<std::vector<glm::vec3>> frames;
  for (int f = 0; f < 12; ++f) {
    frames.push_back(moved(m.points, f));
    write_obj(frame_path(path("seq.%03d.obj"), f + 5), m, frames.back());
  }
  write_obj(path("rest.obj"), m, m.points);
  write_pc2(path("seq.pc2"), frames, 5.0f, 1.0f);

  const auto sequence = AnimationCache::obj_sequence(path("seq.%03d.obj"), 5);
  const auto pc2 = AnimationCache::pc2(path("rest.obj"), path("seq.pc2"));
  EXPECT_EQ(sequence->first_frame(), 5);
  EXPECT_EQ(sequence->last_frame(), 16);
  EXPECT_EQ(pc2->first_frame(), 5);
  EXPECT_EQ(pc2->last_frame(), 16);
  for (int f = 5; f <= 16; ++f)
    EXPECT_TRUE(same_bits(sequence->positions(f), pc2->positions(f))) << f;
  for (const AnimationCache* cache : {sequence.get(), pc2.get()})
    from_four_threads(*cache, 5, 16, [](int mismatches, int errors) {
      EXPECT_EQ(mismatches, 0);
      EXPECT_EQ(errors, 0);
    });
}

// ---------------------------------------------------------------------------
// vertex_normals

/// A plain reference: sum of face normals times areas, in double precision.
std::vector<glm::vec3> reference_normals(const Mesh& m, const std::vector<glm::vec3>& p) {
  std::vector<glm::dvec3> sum(p.size(), glm::dvec3(0.0));
  for (const auto& t : m.triangles) {
    const glm::dvec3 a(p[std::size_t(t.x)]), b(p[std::size_t(t.y)]), c(p[std::size_t(t.z)]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    for (int k = 0; k < 3; ++k) sum[std::size_t(t[k])] += n;
  }
  std::vector<glm::vec3> out;
  for (const auto& s : sum)
    out.push_back(glm::length(s) > 0 ? glm::vec3(glm::normalize(s)) : glm::vec3(0, 1, 0));
  return out;
}

TEST(VertexNormals, FlatGridIsPlusZ) {
  const Mesh m = grid(5, 4);
  const auto n = vertex_normals(m, m.points);
  ASSERT_EQ(n.size(), m.points.size());
  for (const auto& v : n) expect_near(v, glm::vec3(0, 0, 1), 1e-6f);
}

TEST(VertexNormals, OctahedronNormalsPointAtItsVertices) {
  const std::vector<glm::vec3> p = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                    {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  const Mesh m = triangle_mesh(
      p, {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}});
  const auto n = vertex_normals(m, p);
  for (std::size_t i = 0; i < p.size(); ++i) expect_near(n[i], p[i], 1e-6f);
}

TEST(VertexNormals, CubeCornersPointOutwards) {
  std::vector<glm::vec3> p;
  for (int i = 0; i < 8; ++i) p.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  // Six outward quads, fanned.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<glm::ivec3> tris;
  for (const auto& q : quads) {
    tris.emplace_back(q[0], q[1], q[2]);
    tris.emplace_back(q[0], q[2], q[3]);
  }
  const Mesh m = triangle_mesh(p, tris);
  const auto n = vertex_normals(m, p);
  const auto ref = reference_normals(m, p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    expect_near(n[i], ref[i], 1e-6f);
    EXPECT_NEAR(glm::length(n[i]), 1.0f, 1e-6f);
    // Each corner's normal is in the corner's octant.
    for (int k = 0; k < 3; ++k) EXPECT_GT(n[i][k] * p[i][k], 0.0f) << i;
  }
  // Translating and scaling the cube does not change its normals.
  std::vector<glm::vec3> q;
  for (const auto& v : p) q.push_back(v * 0.25f + glm::vec3(100, -50, 7));
  const auto nq = vertex_normals(m, q);
  for (std::size_t i = 0; i < p.size(); ++i) expect_near(nq[i], n[i], 1e-6f);
}

TEST(VertexNormals, SphereNormalsAreRadial) {
  // A latitude-longitude sphere with single-vertex poles.
  const int stacks = 24, slices = 32;
  std::vector<glm::vec3> p = {{0, 1, 0}};
  for (int i = 1; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const float th = 3.14159265f * float(i) / float(stacks);
      const float ph = 6.28318531f * float(j) / float(slices);
      p.emplace_back(std::sin(th) * std::cos(ph), std::cos(th), -std::sin(th) * std::sin(ph));
    }
  p.emplace_back(0, -1, 0);
  const int south = int(p.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * slices + (j % slices); };
  std::vector<glm::ivec3> tris;
  for (int j = 0; j < slices; ++j) {
    tris.emplace_back(0, ring(1, j), ring(1, j + 1));
    tris.emplace_back(south, ring(stacks - 1, j + 1), ring(stacks - 1, j));
    for (int i = 1; i + 1 < stacks; ++i) {
      tris.emplace_back(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      tris.emplace_back(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  const Mesh m = triangle_mesh(p, tris);
  std::vector<glm::vec3> scaled;
  for (const auto& v : p) scaled.push_back(v * 3.0f);
  const auto n = vertex_normals(m, scaled);
  const auto ref = reference_normals(m, scaled);
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GT(glm::dot(n[i], glm::normalize(p[i])), 0.998f) << i;
    expect_near(n[i], ref[i], 1e-5f);
  }
  expect_near(n[0], glm::vec3(0, 1, 0), 1e-6f);
  expect_near(n[std::size_t(south)], glm::vec3(0, -1, 0), 1e-6f);
}

TEST(VertexNormals, AreaWeighted) {
  // Vertex 0 is shared by a triangle of area 4.5 in z = 0 (normal +z) and
  // one of area 1.5 in x = 0 (normal +x).
  const std::vector<glm::vec3> p = {{0, 0, 0}, {3, 0, 0}, {0, 3, 0}, {0, 1, 0}, {0, 0, 3}};
  const Mesh m = triangle_mesh(p, {{0, 1, 2}, {0, 3, 4}});
  const auto n = vertex_normals(m, p);
  expect_near(n[0], glm::normalize(glm::vec3(1.5f, 0.0f, 4.5f)), 1e-6f);
  expect_near(n[1], glm::vec3(0, 0, 1), 1e-6f);
  expect_near(n[4], glm::vec3(1, 0, 0), 1e-6f);
}

TEST(VertexNormals, IsolatedAndDegenerateVerticesArePlusY) {
  const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {5, 5, 5},
                                    {2, 2, 2}, {2, 2, 2}, {2, 2, 2}};
  // Triangle 0 faces -y; vertex 3 is isolated; triangle 1 has no area.
  const Mesh m = triangle_mesh(p, {{0, 1, 2}, {4, 5, 6}});
  const auto n = vertex_normals(m, p);
  expect_near(n[0], glm::vec3(0, -1, 0), 1e-6f);
  EXPECT_EQ(n[3], glm::vec3(0, 1, 0));
  EXPECT_EQ(n[4], glm::vec3(0, 1, 0));
  // Two triangles facing away from each other cancel out.
  const std::vector<glm::vec3> q = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const auto nc = vertex_normals(triangle_mesh(q, {{0, 1, 2}, {0, 2, 1}}), q);
  for (const auto& v : nc) EXPECT_EQ(v, glm::vec3(0, 1, 0));
  // Tiny triangles still get their normal.
  const std::vector<glm::vec3> t = {{0, 0, 0}, {1e-20f, 0, 0}, {0, 1e-20f, 0}};
  expect_near(vertex_normals(triangle_mesh(t, {{0, 1, 2}}), t)[0], glm::vec3(0, 0, 1), 1e-6f);
}

// ---------------------------------------------------------------------------
// triangle_u_tangent

Mesh uv_triangle(const std::vector<glm::vec3>& p, const std::vector<glm::vec2>& uv) {
  Mesh m = triangle_mesh(p, {{0, 1, 2}});
  m.uvs = uv;
  m.polygon_uvs = {0, 1, 2};
  m.triangle_uvs = {{0, 1, 2}};
  return m;
}

TEST(TriangleUTangent, HandComputed) {
  // u grows along the second edge (z), v along the first (x): dP/du = (0, 0, 3).
  const std::vector<glm::vec3> p = {{0, 0, 0}, {2, 0, 0}, {0, 0, 3}};
  const Mesh m = uv_triangle(p, {{0, 0}, {0, 1}, {1, 0}});
  expect_near(triangle_u_tangent(m, p, 0), glm::vec3(0, 0, 1), 1e-6f);

  // P(u, v) = c + u a + v b: dP/du = a.
  const glm::vec3 a(1, 1, 0), b(0, 1, 1), c(3, -2, 5);
  const std::vector<glm::vec2> uv = {{0.1f, 0.2f}, {0.7f, 0.3f}, {0.2f, 0.9f}};
  std::vector<glm::vec3> q;
  for (const auto& t : uv) q.push_back(c + t.x * a + t.y * b);
  const Mesh skew = uv_triangle(q, uv);
  expect_near(triangle_u_tangent(skew, q, 0), glm::normalize(a), 1e-5f);

  // A mirrored map (u' = 1 - u) reverses the tangent.
  std::vector<glm::vec2> mirrored;
  for (const auto& t : uv) mirrored.emplace_back(1.0f - t.x, t.y);
  expect_near(triangle_u_tangent(uv_triangle(q, mirrored), q, 0), -glm::normalize(a), 1e-5f);
}

TEST(TriangleUTangent, StretchingAlongVKeepsTheUTangent) {
  const glm::vec3 a(1, 0.5f, 0), b(0, 0.2f, 1), c(0, 0, 0);
  const std::vector<glm::vec2> uv = {{0.3f, 0.1f}, {0.9f, 0.4f}, {0.4f, 0.8f}};
  std::vector<glm::vec3> p, stretched, stretched_u;
  for (const auto& t : uv) {
    p.push_back(c + t.x * a + t.y * b);
    stretched.push_back(c + t.x * a + t.y * 7.0f * b);
    stretched_u.push_back(c + t.x * 0.1f * a + t.y * b);
  }
  const Mesh m = uv_triangle(p, uv);
  const glm::vec3 t0 = triangle_u_tangent(m, p, 0);
  expect_near(t0, glm::normalize(a), 1e-5f);
  expect_near(triangle_u_tangent(m, stretched, 0), t0, 1e-5f);
  expect_near(triangle_u_tangent(m, stretched_u, 0), t0, 1e-5f);
  // The first edge alone would have turned.
  EXPECT_LT(glm::dot(glm::normalize(stretched[1] - stretched[0]), t0), 0.99f);

  // On a grid stretched along v (y), every triangle's u tangent stays +x.
  Mesh g = grid(4, 4);
  std::vector<glm::vec3> gp = g.points;
  for (auto& v : gp) v.y *= 5.0f;
  for (int t = 0; t < int(g.triangles.size()); ++t) {
    expect_near(triangle_u_tangent(g, g.points, t), glm::vec3(1, 0, 0), 1e-6f);
    expect_near(triangle_u_tangent(g, gp, t), glm::vec3(1, 0, 0), 1e-6f);
  }
}

TEST(TriangleUTangent, IsAUnitVectorInThePlane) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> d(-1.0f, 1.0f);
  for (int i = 0; i < 500; ++i) {
    std::vector<glm::vec3> p;
    std::vector<glm::vec2> uv;
    for (int k = 0; k < 3; ++k) {
      p.emplace_back(d(rng), d(rng), d(rng));
      uv.emplace_back(d(rng), d(rng));
    }
    const glm::vec3 cross = glm::cross(p[1] - p[0], p[2] - p[0]);
    if (glm::length(cross) < 1e-3f) continue;
    const Mesh m = uv_triangle(p, uv);
    const glm::vec3 t = triangle_u_tangent(m, p, 0);
    const glm::vec3 n = glm::normalize(cross);
    EXPECT_NEAR(glm::length(t), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(t, n), 0.0f, 1e-4f);
    // Moving along the tangent increases u: the tangent is dP/du's direction.
    const glm::vec2 d1 = uv[1] - uv[0], d2 = uv[2] - uv[0];
    const float det = d1.x * d2.y - d2.x * d1.y;
    if (std::abs(det) < 1e-3f) continue;
    const glm::vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const glm::vec3 dpdu = (e1 * d2.y - e2 * d1.y) / det;
    EXPECT_GT(glm::dot(t, dpdu), 0.0f);
  }
}

TEST(TriangleUTangent, FallsBackToTheFirstEdge) {
  const std::vector<glm::vec3> p = {{0, 0, 0}, {0, 2, 0}, {3, 0, 0}};
  // Without uvs.
  const Mesh plain = triangle_mesh(p, {{0, 1, 2}});
  expect_near(triangle_u_tangent(plain, p, 0), glm::vec3(0, 1, 0), 1e-6f);
  // Collinear or coincident uvs.
  expect_near(triangle_u_tangent(uv_triangle(p, {{0, 0}, {1, 1}, {2, 2}}), p, 0),
              glm::vec3(0, 1, 0), 1e-6f);
  expect_near(triangle_u_tangent(uv_triangle(p, {{0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f}}), p, 0),
              glm::vec3(0, 1, 0), 1e-6f);
  expect_near(triangle_u_tangent(uv_triangle(p, {{0, 0}, {1, 1}, {2, 2.000001f}}), p, 0),
              glm::vec3(0, 1, 0), 1e-6f);
  // Small but sound uvs are used: the threshold is relative to their scale.
  expect_near(triangle_u_tangent(uv_triangle(p, {{0, 0}, {0, 1e-6f}, {1e-6f, 0}}), p, 0),
              glm::vec3(1, 0, 0), 1e-6f);
  // A first edge of zero length: the second edge.
  const std::vector<glm::vec3> q = {{0, 0, 0}, {0, 0, 0}, {0, 0, 4}};
  expect_near(triangle_u_tangent(triangle_mesh(q, {{0, 1, 2}}), q, 0), glm::vec3(0, 0, 1), 1e-6f);
}

// ---------------------------------------------------------------------------
// Speed

TEST_F(CacheTest, ReadsA100kTriangleObjQuickly) {
  Mesh m = grid(225, 225, true);  // 224 x 224 x 2 = 100352 triangles
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  for (auto& p : m.points) p += glm::vec3(jitter(rng), jitter(rng), jitter(rng));
  const std::string p = path("big.obj");
  write_obj(p, m, m.points);
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh r = read_obj(p);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.triangles.size(), 100352u);
  EXPECT_TRUE(same_bits(r.points, m.points));
  std::printf("read_obj: %zu triangles, %zu bytes in %.1f ms\n", r.triangles.size(),
              std::size_t(std::filesystem::file_size(p)), seconds * 1e3);
  RecordProperty("read_obj_100k_ms", std::to_string(seconds * 1e3));
  EXPECT_LT(seconds, 2.0);  // a loose bound that also holds in sanitizer builds
}

}  // namespace
}  // namespace feathers
