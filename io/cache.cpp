#include "feathers/io/cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "feathers/core/input_limits.h"
#include "feathers/core/numbers.h"
#include "feathers/io/output_file.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "glm::vec3 must be three packed floats");
static_assert(std::numeric_limits<float>::is_iec559, "PC2 stores IEEE-754 floats");

std::string errno_text(int e) {
  return std::error_code(e, std::generic_category()).message();
}

/// "1 vertex", "4 vertices".
std::string count(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// Closes a file descriptor when it goes out of scope.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset(int fd) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }

 private:
  int fd_;
};

/// Reads exactly size bytes at offset. 0, -1 at the end of the file, or errno.
int pread_fully(int fd, char* data, std::size_t size, std::uint64_t offset) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(fd, data + done, size - done, off_t(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return -1;
    done += std::size_t(n);
  }
  return 0;
}

bool file_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode);
}

// ---------------------------------------------------------------------------
// Numbers

enum class NumberStatus { kOk, kMalformed, kNonFinite };

/// A float as std::from_chars reads it, plus a leading '+'. Values too small
/// for a float read as zero; too large ones are not finite.
NumberStatus parse_float(std::string_view t, float& v) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return NumberStatus::kMalformed;
  const char* end = t.data() + t.size();
  auto r = std::from_chars(t.data(), end, v);
  if (r.ec == std::errc::result_out_of_range && r.ptr == end) {
    double d = 0.0;
    const auto rd = std::from_chars(t.data(), end, d);
    if (rd.ec == std::errc()) {
      v = float(d);  // underflows to a denormal or zero; overflows to infinity
    } else {
      const std::size_t e = t.find_first_of("eE");
      const bool tiny = e != std::string_view::npos && e + 1 < t.size() && t[e + 1] == '-';
      if (!tiny) return NumberStatus::kNonFinite;
      v = t.front() == '-' ? -0.0f : 0.0f;
    }
  } else if (r.ec != std::errc() || r.ptr != end) {
    return NumberStatus::kMalformed;
  }
  return std::isfinite(v) ? NumberStatus::kOk : NumberStatus::kNonFinite;
}

bool parse_int(const char* b, const char* e, long long& v) {
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

// ---------------------------------------------------------------------------
// OBJ

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// The statements of OBJ text, word by word. Blanks separate words; a
/// backslash at the end of a line continues the statement on the next; '#'
/// starts a comment that runs to the end of the line.
class Words {
 public:
  Words(std::string_view text, int line)
      : p_(text.data()), end_(text.data() + text.size()), line_(line) {}

  bool at_end() const { return p_ == end_; }
  /// The line the cursor is on, from 1.
  int line() const { return line_; }

  /// The next word of the current statement; false at its end.
  bool next(std::string_view& w) {
    while (p_ < end_ && (is_blank(*p_) || (*p_ == '\\' && continuation()))) ++p_;
    if (p_ == end_ || *p_ == '\n' || *p_ == '#') return false;
    const char* start = p_;
    while (p_ < end_ && !is_blank(*p_) && *p_ != '\n' && !(*p_ == '\\' && continues_here())) ++p_;
    w = std::string_view(start, std::size_t(p_ - start));
    return true;
  }

  /// Moves past the rest of the current statement, comments and continued
  /// lines included.
  void end_statement() {
    if (p_ < end_ && *p_ == '\n') {  // the usual case: every word was read
      ++p_;
      ++line_;
      return;
    }
    while (p_ < end_) {
      const auto* nl = static_cast<const char*>(std::memchr(p_, '\n', std::size_t(end_ - p_)));
      const char* last = nl ? nl : end_;
      if (last > p_ && last[-1] == '\r') --last;
      const bool continued =
          nl && last > p_ && last[-1] == '\\' && !std::memchr(p_, '#', std::size_t(last - p_));
      p_ = nl ? nl + 1 : end_;
      if (nl) ++line_;
      if (!continued) return;
    }
  }

 private:
  /// Whether the backslash at p_ ends its line.
  bool continues_here() const {
    const char* q = p_ + 1;
    if (q < end_ && *q == '\r') ++q;
    return q == end_ || *q == '\n';
  }
  /// At a backslash: when it ends the line, moves onto the next line's last
  /// character before it (the caller steps past it) and counts the line.
  bool continuation() {
    if (!continues_here()) return false;
    if (p_ + 1 < end_ && p_[1] == '\r') ++p_;
    if (p_ + 1 < end_) {
      ++p_;  // the newline
      ++line_;
    }
    return true;
  }

  const char* p_;
  const char* end_;
  int line_;
};

class ObjParser {
 public:
  ObjParser(const std::string& path, Mesh& mesh)
      : path_(path),
        mesh_(mesh),
        max_face_vertices_(limit_from_env("FEATHERS_MAX_FACE_VERTICES", kMaxFaceVertices)) {}

  /// Parses whole statements; the next call goes on where this one ended.
  void parse(std::string_view text) {
    Words words(text, line_);
    while (!words.at_end()) {
      const int line = words.line();
      std::string_view key;
      if (words.next(key)) {
        if (key == "v") {
          vertex(words, line);
        } else if (key == "vt") {
          texture_coordinate(words, line);
        } else if (key == "f") {
          face(words, line);
        }
        // Everything else (vn, g, o, s, usemtl, mtllib, l, p, ...) is ignored.
      }
      words.end_statement();
    }
    line_ = words.line();
  }

 private:
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(path_ + ":" + std::to_string(line) + ": " + what);
  }

  float number(std::string_view w, int line) const {
    float v = 0.0f;
    switch (parse_float(w, v)) {
      case NumberStatus::kOk:
        return v;
      case NumberStatus::kMalformed:
        fail(line, "malformed number '" + std::string(w) + "'");
      case NumberStatus::kNonFinite:
        fail(line, "non-finite number '" + std::string(w) + "'");
    }
    return v;
  }

  void vertex(Words& words, int line) {
    glm::vec3 p;
    std::string_view w;
    for (int k = 0; k < 3; ++k) {
      if (!words.next(w))
        fail(line, "vertex " + std::to_string(mesh_.points.size()) + " has " + std::to_string(k) +
                       " coordinates, 3 needed");
      p[k] = number(w, line);
    }
    // An optional w or vertex colour: numbers, otherwise unused.
    float unused;
    while (words.next(w))
      if (parse_float(w, unused) == NumberStatus::kMalformed)
        fail(line, "malformed number '" + std::string(w) + "'");
    mesh_.points.push_back(p);
  }

  void texture_coordinate(Words& words, int line) {
    glm::vec2 uv(0.0f);
    std::string_view w;
    if (!words.next(w)) fail(line, "texture coordinate without values");
    uv.x = number(w, line);
    if (words.next(w)) {
      uv.y = number(w, line);
      float unused;
      while (words.next(w))
        if (parse_float(w, unused) == NumberStatus::kMalformed)
          fail(line, "malformed number '" + std::string(w) + "'");
    }
    mesh_.uvs.push_back(uv);
  }

  /// A 0-based index from an OBJ index: positive from the start (checked
  /// against the final count once the file is read), negative from the
  /// current end.
  int index(long long raw, std::size_t n, const char* what, const char* one, const char* many,
            int line) const {
    if (raw > 0 && raw <= INT_MAX) return int(raw - 1);
    if (raw < 0 && -raw <= (long long)n) return int((long long)n + raw);
    fail(line, std::string(what) + " index " + std::to_string(raw) + " is out of range (" +
                   count(n, one, many) + ")");
  }

  void face(Words& words, int line) {
    std::string_view w;
    int corners = 0;
    bool corner_uvs = false;
    while (words.next(w)) {
      const char* b = w.data();
      const char* e = b + w.size();
      const char* s1 = std::find(b, e, '/');
      long long v = 0, vt = 0, vn = 0;
      bool has_vt = false, ok = parse_int(b, s1, v);
      if (ok && s1 != e) {
        const char* s2 = std::find(s1 + 1, e, '/');
        if (s2 != s1 + 1) {
          has_vt = true;
          ok = parse_int(s1 + 1, s2, vt);
        }
        if (ok && s2 != e)
          ok = parse_int(s2 + 1, e, vn);
        else if (ok && !has_vt)
          ok = false;  // "1/" or "1//"
      }
      if (!ok) fail(line, "malformed face corner '" + std::string(w) + "'");
      if (std::size_t(corners) >= max_face_vertices_)
        fail(line, "face has more than " + std::to_string(max_face_vertices_) +
                       " vertices, the limit (raise it with FEATHERS_MAX_FACE_VERTICES)");
      if (corners == 0) {
        corner_uvs = has_vt;
      } else if (has_vt != corner_uvs) {
        fail(line, "face mixes corners with and without uvs");
      }
      mesh_.polygon_vertices.push_back(
          index(v, mesh_.points.size(), "face", "vertex", "vertices", line));
      if (has_vt) mesh_.polygon_uvs.push_back(index(vt, mesh_.uvs.size(), "uv", "uv", "uvs", line));
      ++corners;
    }
    if (corners < 3) {
      fail(line,
           "face has " + count(std::size_t(corners), "vertex", "vertices") + ", at least 3 needed");
    }
    if (polygon_lines_.empty()) {
      faces_have_uvs_ = corner_uvs;
    } else if (corner_uvs != faces_have_uvs_) {
      fail(line, std::string(corner_uvs ? "face has uvs but" : "face has no uvs but") +
                     " the first face (line " + std::to_string(polygon_lines_.front()) + ") " +
                     (corner_uvs ? "has none" : "has"));
    }
    mesh_.polygon_sizes.push_back(corners);
    polygon_lines_.push_back(line);
  }

 public:
  /// Checks the indices once every statement has been read.
  void finish() {
    // Positive indices may name vertices defined further down.
    const std::size_t nv = mesh_.points.size(), nuv = mesh_.uvs.size();
    std::size_t offset = 0;
    for (std::size_t f = 0; f < mesh_.polygon_sizes.size(); ++f) {
      const std::size_t n = std::size_t(mesh_.polygon_sizes[f]);
      for (std::size_t k = offset; k < offset + n; ++k) {
        if (std::size_t(mesh_.polygon_vertices[k]) >= nv)
          fail(polygon_lines_[f], "face index " + std::to_string(mesh_.polygon_vertices[k] + 1) +
                                      " is out of range (" + count(nv, "vertex", "vertices") + ")");
        if (faces_have_uvs_ && std::size_t(mesh_.polygon_uvs[k]) >= nuv)
          fail(polygon_lines_[f], "uv index " + std::to_string(mesh_.polygon_uvs[k] + 1) +
                                      " is out of range (" + count(nuv, "uv", "uvs") + ")");
      }
      offset += n;
    }
    if (!faces_have_uvs_) {
      mesh_.uvs.clear();  // texture coordinates no face uses
      mesh_.polygon_uvs.clear();
    }
  }

 private:
  const std::string& path_;
  Mesh& mesh_;
  std::size_t max_face_vertices_;
  int line_ = 1;
  bool faces_have_uvs_ = false;
  std::vector<int> polygon_lines_;
};

void fan_triangles(Mesh& mesh) {
  std::size_t count = 0;
  for (const int n : mesh.polygon_sizes) count += std::size_t(n - 2);
  mesh.triangles.clear();
  mesh.triangle_uvs.clear();
  mesh.triangle_polygon.clear();
  mesh.triangles.reserve(count);
  mesh.triangle_polygon.reserve(count);
  const bool uvs = !mesh.polygon_uvs.empty();
  if (uvs) mesh.triangle_uvs.reserve(count);
  std::size_t offset = 0;
  for (std::size_t f = 0; f < mesh.polygon_sizes.size(); ++f) {
    const std::size_t n = std::size_t(mesh.polygon_sizes[f]);
    const int* v = mesh.polygon_vertices.data() + offset;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      mesh.triangles.emplace_back(v[0], v[k], v[k + 1]);
      mesh.triangle_polygon.push_back(int(f));
      if (uvs) {
        const int* t = mesh.polygon_uvs.data() + offset;
        mesh.triangle_uvs.emplace_back(t[0], t[k], t[k + 1]);
      }
    }
    offset += n;
  }
}

[[noreturn]] void fail_read(const std::string& path, int e) {
  throw InputError(path + ": cannot read: " + errno_text(e));
}

/// The end of the last complete statement in data[0, size): just past a
/// newline that no backslash continues; 0 when there is none.
std::size_t statement_boundary(const char* data, std::size_t size) {
  for (std::size_t i = size; i > 0; --i) {
    if (data[i - 1] != '\n') continue;
    std::size_t j = i - 1;
    if (j > 0 && data[j - 1] == '\r') --j;
    if (j == 0 || data[j - 1] != '\\') return i;
  }
  return 0;
}

/// Reads an OBJ file opened as fd, a buffer at a time; fan: also fill the
/// triangle arrays.
Mesh parse_obj(const std::string& path, int fd, bool fan) {
  Mesh mesh;
  ObjParser parser(path, mesh);
  std::size_t capacity = std::size_t(1) << 18;
  std::unique_ptr<char[]> buffer(new char[capacity]);
  std::size_t size = 0;
  bool end = false;
  while (!end) {
    if (size == capacity) {  // one statement longer than the buffer
      std::unique_ptr<char[]> bigger(new char[capacity * 2]);
      std::memcpy(bigger.get(), buffer.get(), size);
      buffer = std::move(bigger);
      capacity *= 2;
    }
    const ssize_t n = ::read(fd, buffer.get() + size, capacity - size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_read(path, errno);
    }
    end = n == 0;
    size += std::size_t(n);
    const std::size_t cut = end ? size : statement_boundary(buffer.get(), size);
    if (cut == 0) continue;
    parser.parse(std::string_view(buffer.get(), cut));
    std::memmove(buffer.get(), buffer.get() + cut, size - cut);
    size -= cut;
  }
  parser.finish();
  if (fan) fan_triangles(mesh);
  return mesh;
}

/// Opens a file for reading: its descriptor, or -errno.
int open_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  return fd >= 0 ? fd : -errno;
}

// ---------------------------------------------------------------------------
// OBJ sequences

class ObjSequence final : public AnimationCache {
 public:
  ObjSequence(const std::string& pattern, int rest_frame) : pattern_(pattern) {
    const std::string rest_path = frame_path(pattern, rest_frame);
    const Fd fd(open_file(rest_path));
    if (fd.get() == -ENOENT)
      throw InputError(rest_path + ": the rest frame " + std::to_string(rest_frame) +
                       " is missing");
    if (fd.get() < 0) fail_read(rest_path, -fd.get());
    rest_ = parse_obj(rest_path, fd.get(), true);
    // The contiguous run of existing frames around the rest frame.
    constexpr int kMaxProbe = 100000;
    first_ = last_ = rest_frame;
    for (int k = 0;
         k < kMaxProbe && first_ > INT_MIN && file_exists(frame_path(pattern, first_ - 1)); ++k)
      --first_;
    for (int k = 0; k < kMaxProbe && last_ < INT_MAX && file_exists(frame_path(pattern, last_ + 1));
         ++k)
      ++last_;
  }

  std::vector<glm::vec3> positions(int frame) const override {
    const std::string path = frame_path(pattern_, frame);
    const std::string at = path + ": frame " + std::to_string(frame);
    const Fd fd(open_file(path));
    if (fd.get() == -ENOENT) throw InputError(at + " is missing");
    if (fd.get() < 0) fail_read(path, -fd.get());
    Mesh m;
    try {
      m = parse_obj(path, fd.get(), false);
    } catch (const InputError& error) {
      throw InputError(std::string(error.what()) + " (frame " + std::to_string(frame) + ")");
    }
    if (m.points.size() != rest_.points.size())
      throw InputError(at + " has " + count(m.points.size(), "vertex", "vertices") +
                       ", the rest frame " + std::to_string(rest_.points.size()));
    if (m.polygon_sizes.size() != rest_.polygon_sizes.size())
      throw InputError(at + " has " + count(m.polygon_sizes.size(), "face", "faces") +
                       ", the rest frame " + std::to_string(rest_.polygon_sizes.size()));
    std::size_t offset = 0;
    for (std::size_t f = 0; f < m.polygon_sizes.size(); ++f) {
      const std::size_t n = std::size_t(m.polygon_sizes[f]);
      if (m.polygon_sizes[f] != rest_.polygon_sizes[f] ||
          !std::equal(m.polygon_vertices.begin() + std::ptrdiff_t(offset),
                      m.polygon_vertices.begin() + std::ptrdiff_t(offset + n),
                      rest_.polygon_vertices.begin() + std::ptrdiff_t(offset)))
        throw InputError(at + ": face " + std::to_string(f) +
                         " has other vertices than in the rest frame");
      offset += n;
    }
    return std::move(m.points);
  }

  int first_frame() const override { return first_; }
  int last_frame() const override { return last_; }

 private:
  std::string pattern_;
  int first_ = 0, last_ = 0;
};

// ---------------------------------------------------------------------------
// PC2

constexpr std::size_t kPc2Header = 32;
constexpr char kPc2Magic[12] = {'P', 'O', 'I', 'N', 'T', 'C', 'A', 'C', 'H', 'E', '2', '\0'};

std::uint32_t load_u32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}
std::int32_t load_i32(const unsigned char* p) {
  const std::uint32_t u = load_u32(p);
  std::int32_t i;
  std::memcpy(&i, &u, 4);
  return i;
}
float load_f32(const unsigned char* p) {
  const std::uint32_t u = load_u32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void store_u32(std::string& out, std::uint32_t u) {
  const char b[4] = {char(u & 0xff), char((u >> 8) & 0xff), char((u >> 16) & 0xff),
                     char((u >> 24) & 0xff)};
  out.append(b, 4);
}
void store_f32(std::string& out, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  store_u32(out, u);
}

bool host_is_little_endian() {
  const std::uint32_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

class Pc2Cache final : public AnimationCache {
 public:
  Pc2Cache(const std::string& rest_obj, const std::string& pc2) : path_(pc2), fd_(-1) {
    rest_ = read_obj(rest_obj);

    fd_.reset(::open(pc2.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd_.get() < 0) fail_read(pc2, errno);
    struct stat st {};
    if (::fstat(fd_.get(), &st) != 0) fail_read(pc2, errno);
    if (S_ISDIR(st.st_mode)) fail_read(pc2, EISDIR);
    const std::uint64_t size = std::uint64_t(st.st_size);
    if (size < kPc2Header)
      fail("truncated header (" + std::to_string(size) + " bytes, " + std::to_string(kPc2Header) +
           " needed)");
    unsigned char h[kPc2Header];
    if (const int e = pread_fully(fd_.get(), reinterpret_cast<char*>(h), kPc2Header, 0))
      fail(e < 0 ? "truncated header" : "cannot read: " + errno_text(e));
    if (std::memcmp(h, kPc2Magic, sizeof kPc2Magic) != 0)
      fail("not a PC2 file (no POINTCACHE2 signature)");
    const std::int32_t version = load_i32(h + 12);
    const std::int32_t points = load_i32(h + 16);
    start_ = load_f32(h + 20);
    rate_ = load_f32(h + 24);
    const std::int32_t samples = load_i32(h + 28);
    if (version != 1) fail("version " + std::to_string(version) + ", only version 1 is read");
    if (points < 0 || std::size_t(points) != rest_.points.size())
      fail(std::to_string(points) + " points, but the rest OBJ " + rest_obj + " has " +
           count(rest_.points.size(), "vertex", "vertices"));
    if (!std::isfinite(start_)) fail("the start frame is not finite");
    if (!(rate_ > 0.0f) || !std::isfinite(rate_)) {
      std::string r;
      append_float(r, rate_);
      fail("sample rate " + r + ", must be > 0");
    }
    if (samples <= 0) fail(std::to_string(samples) + " samples, at least 1 needed");
    points_ = std::size_t(points);
    samples_ = samples;
    const std::uint64_t expected =
        kPc2Header + std::uint64_t(samples) * std::uint64_t(points) * 12u;
    if (size != expected)
      fail(std::to_string(size) + " bytes, " + std::to_string(expected) + " expected for " +
           std::to_string(samples) + " samples of " + std::to_string(points) + " points" +
           (size < expected ? " (truncated)" : ""));

    // The frames are the integer ones that fall on a sample.
    int s = 0;
    while (s < samples_ && !integer_frame(s, first_)) ++s;
    if (s == samples_) {
      std::string a, b;
      append_float(a, start_);
      append_float(b, rate_);
      fail("no sample falls on an integer frame (start frame " + a + ", sample rate " + b + ")");
    }
    s = samples_ - 1;
    while (!integer_frame(s, last_)) --s;
  }

  std::vector<glm::vec3> positions(int frame) const override {
    const double real = (double(frame) - double(start_)) / double(rate_);
    const double sample = std::round(real);
    const std::string at = path_ + ": frame " + std::to_string(frame);
    if (frame < first_ || frame > last_ || sample < 0.0 || sample >= double(samples_))
      throw InputError(at + " is outside the cache (frames " + std::to_string(first_) + " to " +
                       std::to_string(last_) + ")");
    if (std::abs(real - sample) > tolerance(sample)) {
      std::string a, b;
      append_float(a, start_);
      append_float(b, rate_);
      throw InputError(at + " falls between samples (start frame " + a + ", sample rate " + b +
                       ")");
    }
    std::vector<glm::vec3> out(points_);
    const std::size_t bytes = points_ * 12;
    char* data = reinterpret_cast<char*>(out.data());
    const std::uint64_t offset = kPc2Header + std::uint64_t(sample) * bytes;
    if (const int e = pread_fully(fd_.get(), data, bytes, offset))
      throw InputError(at + ": " +
                       (e < 0 ? std::string("the file is shorter than its header says")
                              : "cannot read: " + errno_text(e)));
    if (!host_is_little_endian()) {
      for (std::size_t i = 0; i < bytes; i += 4) {
        const float f = load_f32(reinterpret_cast<const unsigned char*>(data + i));
        std::memcpy(data + i, &f, 4);
      }
    }
    for (std::size_t i = 0; i < points_; ++i) {
      const glm::vec3& p = out[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        std::string v = "(";
        for (int k = 0; k < 3; ++k) {
          if (k) v += ", ";
          append_float(v, p[k]);
        }
        throw InputError(at + ": vertex " + std::to_string(i) + " has a non-finite position " + v +
                         ")");
      }
    }
    return out;
  }

  int first_frame() const override { return first_; }
  int last_frame() const override { return last_; }

 private:
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_ + ": " + what); }

  /// How far from an integer a sample number may be: float start frames and
  /// rates such as 1/3 are not exact.
  static double tolerance(double sample) { return 1e-4 + 1e-6 * std::abs(sample); }

  bool integer_frame(int sample, int& frame) const {
    const double f = double(start_) + double(sample) * double(rate_);
    const double r = std::round(f);
    if (r < double(INT_MIN) || r > double(INT_MAX)) return false;
    if (std::abs((r - double(start_)) / double(rate_) - double(sample)) > tolerance(sample))
      return false;
    frame = int(r);
    return true;
  }

  std::string path_;
  Fd fd_;
  float start_ = 0.0f, rate_ = 1.0f;
  std::size_t points_ = 0;
  int samples_ = 0;
  int first_ = 0, last_ = 0;
};

void write_or_throw(const std::string& path, const std::string& data) {
  std::string error;
  if (!write_file_atomically(path, data, error)) throw std::runtime_error(error);
}

}  // namespace

// ---------------------------------------------------------------------------

Mesh read_obj(const std::string& path) {
  const Fd fd(open_file(path));
  if (fd.get() < 0) fail_read(path, -fd.get());
  return parse_obj(path, fd.get(), true);
}

std::string frame_path(const std::string& pattern, int frame) {
  // Both forms follow printf's %0Nd: the width counts the sign of a
  // negative frame (#### and %04d of -12 are both -012).
  auto number = [frame](std::string& out, std::size_t width, bool zeros) {
    char digits[16];
    const auto r = std::to_chars(digits, digits + sizeof digits, frame);
    const std::size_t n = std::size_t(r.ptr - digits);
    const bool negative = frame < 0;
    if (n < width && zeros) {
      if (negative) out += '-';
      out.append(width - n, '0');
      out.append(digits + (negative ? 1 : 0), r.ptr);
    } else {
      if (n < width) out.append(width - n, ' ');
      out.append(digits, r.ptr);
    }
  };
  std::string out;
  out.reserve(pattern.size() + 8);
  bool found = false;
  for (std::size_t i = 0; i < pattern.size();) {
    const char c = pattern[i];
    if (c == '#') {
      std::size_t j = i;
      while (j < pattern.size() && pattern[j] == '#') ++j;
      number(out, j - i, true);
      found = true;
      i = j;
      continue;
    }
    if (c == '%') {
      if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
        out += '%';
        i += 2;
        continue;
      }
      std::size_t j = i + 1;
      const bool zeros = j < pattern.size() && pattern[j] == '0';
      if (zeros) ++j;
      std::size_t width = 0;
      const std::size_t digits_start = j;
      while (j < pattern.size() && pattern[j] >= '0' && pattern[j] <= '9' && j - digits_start < 3)
        width = width * 10 + std::size_t(pattern[j++] - '0');
      if (j < pattern.size() && pattern[j] == 'd') {
        number(out, width, zeros);
        found = true;
        i = j + 1;
        continue;
      }
    }
    out += c;
    ++i;
  }
  if (!found) throw InputError(pattern + ": the file pattern has no frame number (#### or %04d)");
  return out;
}

std::unique_ptr<AnimationCache> AnimationCache::obj_sequence(const std::string& pattern,
                                                             int rest_frame) {
  return std::make_unique<ObjSequence>(pattern, rest_frame);
}

std::unique_ptr<AnimationCache> AnimationCache::pc2(const std::string& rest_obj,
                                                    const std::string& pc2) {
  return std::make_unique<Pc2Cache>(rest_obj, pc2);
}

void write_obj(const std::string& path, const Mesh& mesh, const std::vector<glm::vec3>& points) {
  if (points.size() != mesh.points.size())
    throw std::invalid_argument(path + ": " + std::to_string(points.size()) +
                                " points for a mesh of " + std::to_string(mesh.points.size()) +
                                " vertices");
  std::string out;
  out.reserve(points.size() * 40 + mesh.uvs.size() * 28 + mesh.polygon_vertices.size() * 16 +
              mesh.triangles.size() * 24 + 64);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const glm::vec3& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument(path + ": vertex " + std::to_string(i) + " is not finite");
    out += "v ";
    append_float(out, p.x);
    out += ' ';
    append_float(out, p.y);
    out += ' ';
    append_float(out, p.z);
    out += '\n';
  }
  for (std::size_t i = 0; i < mesh.uvs.size(); ++i) {
    const glm::vec2& uv = mesh.uvs[i];
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
      throw std::invalid_argument(path + ": uv " + std::to_string(i) + " is not finite");
    out += "vt ";
    append_float(out, uv.x);
    out += ' ';
    append_float(out, uv.y);
    out += '\n';
  }
  auto corner = [&](int v, const int* uv) {
    out += ' ';
    append_int(out, std::int64_t(v) + 1);
    if (uv) {
      out += '/';
      append_int(out, std::int64_t(*uv) + 1);
    }
  };
  if (!mesh.polygon_sizes.empty()) {
    const bool uvs = mesh.has_uvs() && mesh.polygon_uvs.size() == mesh.polygon_vertices.size();
    std::size_t offset = 0;
    for (const int n : mesh.polygon_sizes) {
      out += 'f';
      for (std::size_t k = offset; k < offset + std::size_t(n); ++k)
        corner(mesh.polygon_vertices[k], uvs ? &mesh.polygon_uvs[k] : nullptr);
      out += '\n';
      offset += std::size_t(n);
    }
  } else {  // a mesh made of triangles only
    const bool uvs = mesh.has_uvs() && mesh.triangle_uvs.size() == mesh.triangles.size();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      out += 'f';
      for (int k = 0; k < 3; ++k)
        corner(mesh.triangles[t][k], uvs ? &mesh.triangle_uvs[t][k] : nullptr);
      out += '\n';
    }
  }
  write_or_throw(path, out);
}

void write_pc2(const std::string& path, const std::vector<std::vector<glm::vec3>>& frames,
               float start_frame, float sample_rate) {
  const std::size_t points = frames.empty() ? 0 : frames.front().size();
  if (points > std::size_t(INT32_MAX) || frames.size() > std::size_t(INT32_MAX))
    throw std::invalid_argument(path + ": too many points or samples for PC2");
  std::string out;
  out.reserve(kPc2Header + frames.size() * points * 12);
  out.append(kPc2Magic, sizeof kPc2Magic);
  store_u32(out, 1);
  store_u32(out, std::uint32_t(points));
  store_f32(out, start_frame);
  store_f32(out, sample_rate);
  store_u32(out, std::uint32_t(frames.size()));
  for (std::size_t s = 0; s < frames.size(); ++s) {
    if (frames[s].size() != points)
      throw std::invalid_argument(path + ": sample " + std::to_string(s) + " has " +
                                  std::to_string(frames[s].size()) + " points, sample 0 " +
                                  std::to_string(points));
    for (const glm::vec3& p : frames[s]) {
      store_f32(out, p.x);
      store_f32(out, p.y);
      store_f32(out, p.z);
    }
  }
  write_or_throw(path, out);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
