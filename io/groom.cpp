#include "feathers/io/groom.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <glm/geometric.hpp>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "feathers/core/input_limits.h"
#include "feathers/io/frame_range.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string child(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string item(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string format_number(double d) {
  if (d == std::floor(d) && std::fabs(d) < 1e12) return std::to_string(static_cast<long long>(d));
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, d);
  return std::string(buf, r.ptr);
}

const char* type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer";
    case json::value_t::number_float:
      return "a number";
    default:
      return "an unexpected value";
  }
}

/// The values a number may take: [lo, hi], either end open or infinite.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;

  static Range any() { return {}; }
  static Range at_least(double lo) { return {lo, kInf, false, false}; }
  static Range above(double lo) { return {lo, kInf, true, false}; }
  static Range within(double lo, double hi) { return {lo, hi, false, false}; }

  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string describe() const {
    if (!std::isfinite(lo) && !std::isfinite(hi)) return "within +-4e18";
    if (std::isfinite(lo) && std::isfinite(hi))
      return std::string("in ") + (lo_open ? "(" : "[") + format_number(lo) + ", " +
             format_number(hi) + (hi_open ? ")" : "]");
    if (std::isfinite(lo)) return (lo_open ? "> " : ">= ") + format_number(lo);
    return (hi_open ? "< " : "<= ") + format_number(hi);
  }
};

/// Levenshtein distance, for suggesting the key meant.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

using Keys = std::initializer_list<std::string_view>;

/// Reads values out of the parsed document; every error names the file and
/// the key path.
class Reader {
 public:
  Reader(std::string file, std::string folder)
      : file_(std::move(file)), folder_(std::move(folder)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file_ + ": " + (key.empty() ? std::string() : key + ": ") + what);
  }
  [[noreturn]] void expected(const std::string& key, const std::string& what, const json& j) const {
    fail(key, "expected " + what + ", got " + type_name(j));
  }

  /// Checks that j is an object with no key outside `allowed`.
  const json& object(const json& j, const std::string& key, Keys allowed) const {
    if (!j.is_object()) expected(key, "an object", j);
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (std::find(allowed.begin(), allowed.end(), it.key()) != allowed.end()) continue;
      std::string what = "unknown key";
      std::string_view best;
      std::size_t best_distance = 3;
      for (std::string_view k : allowed) {
        const std::size_t d = edit_distance(it.key(), k);
        if (d < best_distance && d < k.size()) best = k, best_distance = d;
      }
      if (!best.empty()) what += " (did you mean \"" + std::string(best) + "\"?)";
      fail(child(key, it.key()), what);
    }
    return j;
  }

  const json& array(const json& j, const std::string& key) const {
    if (!j.is_array()) expected(key, "an array", j);
    return j;
  }

  double number(const json& j, const std::string& key, const Range& range) const {
    if (!j.is_number()) expected(key, "a number", j);
    const double v = j.get<double>();
    if (!range.contains(v)) fail(key, "must be " + range.describe() + ", got " + j.dump());
    return v;
  }

  float real(const json& j, const std::string& key, const Range& range = Range::any()) const {
    const double v = number(j, key, range);
    const float f = float(v);
    if (!std::isfinite(f)) fail(key, j.dump() + " is too large");
    return f;
  }

  long long integer(const json& j, const std::string& key, const Range& range) const {
    if (!j.is_number()) expected(key, "an integer", j);
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > std::uint64_t(1) << 62)
      fail(key, "must be " + range.describe() + ", got " + j.dump());
    double d = 0.0;
    long long v = 0;
    if (j.is_number_float()) {
      d = j.get<double>();
      if (d != std::floor(d)) fail(key, "expected an integer, got " + j.dump());
      if (!range.contains(d) || std::fabs(d) > 4.0e18)
        fail(key, "must be " + range.describe() + ", got " + j.dump());
      v = static_cast<long long>(d);
    } else {
      v = j.get<long long>();
      if (!range.contains(double(v)))
        fail(key, "must be " + range.describe() + ", got " + j.dump());
    }
    return v;
  }

  int int32(const json& j, const std::string& key, long long lo, long long hi) const {
    return int(integer(j, key, Range::within(double(lo), double(hi))));
  }

  std::uint64_t uint64(const json& j, const std::string& key) const {
    if (!j.is_number()) expected(key, "an integer", j);
    if (j.is_number_unsigned()) return j.get<std::uint64_t>();
    if (j.is_number_integer()) {
      if (j.get<long long>() < 0) fail(key, "must be >= 0, got " + j.dump());
      return std::uint64_t(j.get<long long>());
    }
    const double d = j.get<double>();
    if (d != std::floor(d)) fail(key, "expected an integer, got " + j.dump());
    if (d < 0.0 || d >= 18446744073709551616.0) fail(key, "must be in [0, 2^64), got " + j.dump());
    return std::uint64_t(d);
  }

  bool boolean(const json& j, const std::string& key) const {
    if (!j.is_boolean()) expected(key, "true or false", j);
    return j.get<bool>();
  }

  std::string string(const json& j, const std::string& key, bool allow_empty = false) const {
    if (!j.is_string()) expected(key, "a string", j);
    std::string s = j.get<std::string>();
    if (!allow_empty && s.empty()) fail(key, "must not be empty");
    return s;
  }

  /// A name used in output file names.
  std::string file_name(const json& j, const std::string& key) const {
    std::string s = string(j, key);
    if (s.find('/') != std::string::npos || s.find('\0') != std::string::npos)
      fail(key, "\"" + s + "\" must be a file name, without '/'");
    return s;
  }

  /// An array of exactly N numbers.
  template <std::size_t N>
  std::array<float, N> numbers(const json& j, const std::string& key, const char* shape,
                               const Range& range = Range::any()) const {
    if (!j.is_array() || j.size() != N) {
      if (j.is_array())
        fail(key,
             std::string("expected ") + shape + ", got " + std::to_string(j.size()) + " entries");
      expected(key, shape, j);
    }
    std::array<float, N> v{};
    for (std::size_t i = 0; i < N; ++i) v[i] = real(j[i], item(key, i), range);
    return v;
  }

  glm::vec3 vec3(const json& j, const std::string& key) const {
    const auto v = numbers<3>(j, key, "[x, y, z]");
    return {v[0], v[1], v[2]};
  }

  glm::vec3 rgb(const json& j, const std::string& key) const {
    const auto v = numbers<3>(j, key, "[r, g, b]", Range::within(0.0, 1e6));
    return {v[0], v[1], v[2]};
  }

  /// A path from the groom, relative to its folder unless absolute.
  std::string resolve(const std::string& p) const {
    if (fs::path(p).is_absolute() || folder_ == ".") return p;
    return (fs::path(folder_) / p).string();
  }

  /// The map a groom path names, loaded once however many keys name it.
  std::shared_ptr<const TextureMap> map(const json& j, const std::string& key) {
    const std::string path = resolve(string(j, key));
    std::error_code ec;
    const fs::path canonical = fs::weakly_canonical(path, ec);
    const std::string id = ec ? path : canonical.string();
    auto it = maps_.find(id);
    if (it != maps_.end()) return it->second;
    try {
      auto m = std::make_shared<const TextureMap>(TextureMap::load(path));
      maps_.emplace(id, m);
      return m;
    } catch (const InputError& e) {
      fail(key, e.what());
    }
  }

  /// A number, or a map object {"map", "channel", "scale", "offset"}.
  Attribute attribute(const json& j, const std::string& key, float constant, const Range& range) {
    Attribute a;
    a.constant = constant;
    if (j.is_number()) {
      a.constant = real(j, key, range);
      return a;
    }
    if (!j.is_object()) expected(key, "a number or a map object", j);
    object(j, key, {"map", "channel", "scale", "offset"});
    a.map = map_of(j, key);
    if (auto it = j.find("channel"); it != j.end()) {
      const std::string c = string(*it, child(key, "channel"), true);
      static const char* const kChannels[] = {"r", "g", "b", "a"};
      const auto* p = std::find(std::begin(kChannels), std::end(kChannels), c);
      if (p == std::end(kChannels))
        fail(child(key, "channel"), "expected \"r\", \"g\", \"b\" or \"a\", got " + it->dump());
      a.channel = int(p - std::begin(kChannels));
    }
    if (auto it = j.find("scale"); it != j.end()) a.scale = real(*it, child(key, "scale"));
    if (auto it = j.find("offset"); it != j.end()) a.offset = real(*it, child(key, "offset"));
    return a;
  }

  /// [r, g, b], or a map object {"map", "scale"}.
  ColorAttribute color(const json& j, const std::string& key) {
    ColorAttribute c;
    if (j.is_array()) {
      c.constant = rgb(j, key);
      return c;
    }
    if (!j.is_object()) expected(key, "[r, g, b] or a map object", j);
    object(j, key, {"map", "scale"});
    c.map = map_of(j, key);
    if (auto it = j.find("scale"); it != j.end()) c.scale = real(*it, child(key, "scale"));
    return c;
  }

 private:
  std::shared_ptr<const TextureMap> map_of(const json& j, const std::string& key) {
    auto it = j.find("map");
    if (it == j.end()) fail(child(key, "map"), "missing: a map object names its OpenEXR file");
    return map(*it, child(key, "map"));
  }

  std::string file_;
  std::string folder_;
  std::map<std::string, std::shared_ptr<const TextureMap>> maps_;
};

/// Calls f(value, key path) when obj has the key.
template <class F>
void optional(const json& obj, const std::string& path, const char* key, F&& f) {
  if (auto it = obj.find(key); it != obj.end()) f(*it, child(path, key));
}

/// Whether an OBJ sequence pattern has a frame number placeholder.
bool has_frame_placeholder(const std::string& s) {
  if (s.find('#') != std::string::npos) return true;
  for (std::size_t i = s.find('%'); i != std::string::npos; i = s.find('%', i + 1)) {
    std::size_t j = i + 1;
    while (j < s.size() && s[j] >= '0' && s[j] <= '9') ++j;
    if (j < s.size() && s[j] == 'd') return true;
  }
  return false;
}

/// Parses the text, refusing an object that repeats a key (the JSON library
/// would keep the last silently).
json parse(const std::string& file, const std::string& text) {
  struct Level {
    bool array = false;
    std::string path;
    std::set<std::string> keys;
    std::string key;
    std::size_t index = 0;
  };
  std::vector<Level> stack;
  auto next_path = [&stack]() -> std::string {
    if (stack.empty()) return {};
    Level& top = stack.back();
    return top.array ? item(top.path, top.index++) : child(top.path, top.key);
  };
  const json::parser_callback_t callback = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        Level level;
        level.array = event == json::parse_event_t::array_start;
        level.path = next_path();
        stack.push_back(std::move(level));
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
      case json::parse_event_t::key: {
        Level& top = stack.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second)
          throw InputError(file + ": " + child(top.path, top.key) +
                           ": duplicate key (a key may appear once in an object)");
        break;
      }
      case json::parse_event_t::value:
        next_path();
        break;
    }
    return true;
  };
  try {
    return json::parse(text, callback, true, false);
  } catch (const json::exception& e) {
    std::string what = e.what();
    // Drop the library's "[json.exception.parse_error.101] " tag.
    if (!what.empty() && what[0] == '[') {
      const std::size_t end = what.find("] ");
      if (end != std::string::npos) what.erase(0, end + 2);
    }
    std::string where;
    if (const auto* p = dynamic_cast<const json::parse_error*>(&e))
      where = " (byte " + std::to_string(p->byte) + ")";
    throw InputError(file + ": invalid JSON" + where + ": " + what);
  }
}

void read_cache(Reader& r, const json& top, Groom& g) {
  auto it = top.find("cache");
  if (it == top.end()) r.fail("cache", "missing: the groom needs an animation cache");
  const json& c = r.object(*it, "cache", {"obj_sequence", "rest", "pc2"});
  const bool seq = c.contains("obj_sequence"), rest = c.contains("rest"), pc2 = c.contains("pc2");
  if (seq && (rest || pc2)) r.fail("cache", "give either obj_sequence, or rest and pc2, not both");
  if (!seq && !rest && !pc2) r.fail("cache", "needs obj_sequence, or rest and pc2");
  if (seq) {
    const std::string pattern = r.string(c["obj_sequence"], "cache.obj_sequence");
    if (!has_frame_placeholder(pattern))
      r.fail("cache.obj_sequence",
             "\"" + pattern + "\" has no frame number placeholder (#### or %04d)");
    g.obj_sequence = r.resolve(pattern);
    // The whole path is a pattern: a '#' or '%' in the folder put in front
    // of it would be taken for the frame number.
    const std::string added = g.obj_sequence.substr(0, g.obj_sequence.size() - pattern.size());
    if (added.find_first_of("#%") != std::string::npos)
      r.fail("cache.obj_sequence", "the groom's folder \"" + added +
                                       "\" has a '#' or '%', which the pattern would take for "
                                       "the frame number");
    return;
  }
  if (!rest) r.fail("cache.rest", "missing: a pc2 cache needs its rest OBJ");
  if (!pc2) r.fail("cache.pc2", "missing: a rest OBJ needs its pc2 cache");
  g.rest_obj = r.resolve(r.string(c["rest"], "cache.rest"));
  g.pc2 = r.resolve(r.string(c["pc2"], "cache.pc2"));
}

void read_camera(Reader& r, const json& j, const std::string& key, Groom& g) {
  r.object(j, key, {"position", "look_at", "up", "fov"});
  optional(j, key, "position",
           [&](const json& v, const std::string& k) { g.camera_position = r.vec3(v, k); });
  optional(j, key, "look_at",
           [&](const json& v, const std::string& k) { g.camera_look_at = r.vec3(v, k); });
  optional(j, key, "up", [&](const json& v, const std::string& k) { g.camera_up = r.vec3(v, k); });
  optional(j, key, "fov", [&](const json& v, const std::string& k) {
    g.fov = r.real(v, k, Range{0.0, 180.0, true, true});
  });
  const glm::vec3 view = g.camera_look_at - g.camera_position;
  if (glm::length(view) <= 0.0f) r.fail(child(key, "look_at"), "the same point as the position");
  const float s = glm::length(glm::cross(view, g.camera_up));
  if (!(s > 1e-6f * glm::length(view) * glm::length(g.camera_up)))
    r.fail(child(key, "up"), "zero or parallel to the view direction");
}

/// `display`: the image file's name, or {"file", "driver", "mode",
/// "quantize", "gamma"}.
void read_display(Reader& r, const json& j, const std::string& key, DisplaySettings& d) {
  if (j.is_string()) {
    d.file = r.string(j, key);
    return;
  }
  if (!j.is_object()) r.expected(key, "a file name or a display object", j);
  r.object(j, key, {"file", "driver", "mode", "quantize", "gamma"});
  using K = const std::string&;
  optional(j, key, "file", [&](const json& v, K k) { d.file = r.string(v, k); });
  optional(j, key, "driver", [&](const json& v, K k) { d.driver = r.string(v, k); });
  optional(j, key, "mode", [&](const json& v, K k) {
    // RISpec 3.2's display modes (RiDisplay).
    static const char* const kModes[] = {"rgb", "rgba", "rgbz", "rgbaz", "a", "z", "az"};
    d.mode = r.string(v, k, true);
    if (std::find(std::begin(kModes), std::end(kModes), d.mode) == std::end(kModes))
      r.fail(k, "expected \"rgb\", \"rgba\", \"rgbz\", \"rgbaz\", \"a\", \"z\" or \"az\", got " +
                    v.dump());
  });
  optional(j, key, "quantize", [&](const json& v, K k) {
    const std::string what = "expected 8, 16 or \"float\", got ";
    if (v.is_string()) {
      if (v.get<std::string>() != "float") r.fail(k, what + v.dump());
      d.quantize = DisplaySettings::Quantize::kFloat;
      return;
    }
    if (!v.is_number()) r.fail(k, what + type_name(v));
    const double bits = v.get<double>();
    if (bits == 8.0)
      d.quantize = DisplaySettings::Quantize::k8Bit;
    else if (bits == 16.0)
      d.quantize = DisplaySettings::Quantize::k16Bit;
    else
      r.fail(k, what + v.dump());
  });
  optional(j, key, "gamma", [&](const json& v, K k) { d.gamma = r.real(v, k, Range::above(0.0)); });
}

Light read_light(Reader& r, const json& j, const std::string& key) {
  r.object(j, key, {"type", "name", "from", "to", "color", "intensity", "cone_angle", "cone_delta",
                    "beam_distribution", "shadow"});
  Light l;
  optional(j, key, "type", [&](const json& v, const std::string& k) {
    l.type = r.string(v, k, true);
    if (l.type != "distant" && l.type != "spot" && l.type != "point" && l.type != "ambient")
      r.fail(k, "expected \"distant\", \"spot\", \"point\" or \"ambient\", got " + v.dump());
  });
  optional(j, key, "name", [&](const json& v, const std::string& k) { l.name = r.file_name(v, k); });
  optional(j, key, "cone_angle", [&](const json& v, const std::string& k) {
    l.cone_angle = r.real(v, k, Range{0.0, 90.0, true, true});
  });
  optional(j, key, "cone_delta", [&](const json& v, const std::string& k) {
    l.cone_delta = r.real(v, k, Range::within(0.0, 90.0));
  });
  optional(j, key, "beam_distribution", [&](const json& v, const std::string& k) {
    l.beam_distribution = r.real(v, k, Range::at_least(0.0));
  });
  optional(j, key, "shadow", [&](const json& v, const std::string& k) { l.shadow = r.boolean(v, k); });
  if (l.cone_delta > l.cone_angle)
    r.fail(child(key, "cone_delta"), "larger than cone_angle");
  optional(j, key, "from", [&](const json& v, const std::string& k) { l.from = r.vec3(v, k); });
  optional(j, key, "to", [&](const json& v, const std::string& k) { l.to = r.vec3(v, k); });
  optional(j, key, "color", [&](const json& v, const std::string& k) { l.color = r.rgb(v, k); });
  optional(j, key, "intensity", [&](const json& v, const std::string& k) {
    l.intensity = r.real(v, k, Range::at_least(0.0));
  });
  if ((l.type == "distant" || l.type == "spot") && l.from == l.to)
    r.fail(child(key, "to"), "the same point as from: a " + l.type + " light needs a direction");
  return l;
}

void read_vane(Reader& r, const json& j, const std::string& key, VaneShape& vane) {
  r.object(j, key, {"t", "length", "angle", "curl", "lift", "side_scale"});
  if (auto it = j.find("t"); it != j.end()) {
    const std::string k = child(key, "t");
    r.array(*it, k);
    if (it->size() < 2 || it->size() > std::size_t(Limits::kMaxControlBarbs))
      r.fail(k, "expected 2 to " + std::to_string(Limits::kMaxControlBarbs) + " entries, got " +
                    std::to_string(it->size()));
    vane.count = int(it->size());
    vane.t.fill(0.0f);
    for (std::size_t i = 0; i < it->size(); ++i) {
      vane.t[i] = r.real((*it)[i], item(k, i), Range::within(0.0, 1.0));
      if (i > 0 && !(vane.t[i] > vane.t[i - 1]))
        r.fail(item(k, i), "not strictly increasing: " + (*it)[i].dump() + " does not follow " +
                               (*it)[i - 1].dump());
    }
  }
  const std::size_t n = std::size_t(vane.count);
  auto per_barb = [&](const char* name, std::array<float, Limits::kMaxControlBarbs>& out,
                      const Range& range) {
    const std::string k = child(key, name);
    auto it = j.find(name);
    if (it == j.end()) {
      if (n != 4)  // the defaults have four entries
        r.fail(k, "missing: t has " + std::to_string(n) + " entries, so " + name + " needs " +
                      std::to_string(n) + " too");
      return;
    }
    r.array(*it, k);
    if (it->size() != n)
      r.fail(k, "expected " + std::to_string(n) + " entries, one per t, got " +
                    std::to_string(it->size()));
    out.fill(0.0f);
    for (std::size_t i = 0; i < n; ++i) out[i] = r.real((*it)[i], item(k, i), range);
  };
  per_barb("length", vane.length, Range::at_least(0.0));
  per_barb("angle", vane.angle, Range::any());
  per_barb("curl", vane.curl, Range::any());
  per_barb("lift", vane.lift, Range::any());
  optional(j, key, "side_scale", [&](const json& v, const std::string& k) {
    vane.side_scale = r.numbers<2>(v, k, "[left, right]", Range::at_least(0.0));
  });
}

/// `[root, tip]` of attributes.
void read_widths(Reader& r, const json& j, const std::string& key, Attribute& root,
                 Attribute& tip) {
  if (!j.is_array() || j.size() != 2) {
    if (j.is_array())
      r.fail(key, "expected [root, tip], got " + std::to_string(j.size()) + " entries");
    r.expected(key, "[root, tip]", j);
  }
  const Range range = Range::within(0.0, 1000.0);
  root = r.attribute(j[0], item(key, 0), root.constant, range);
  tip = r.attribute(j[1], item(key, 1), tip.constant, range);
}

/// systems[i].shading: the parameters of Surface "feather" (shaders/feather.sl)
/// that the groom sets, kept in the order of the shader's parameter list.
void read_shading(Reader& r, const json& j, const std::string& key, FeatherSystem& s) {
  r.object(j, key,
           {"Ka", "Kd", "Ks", "roughness", "fibrediffuse", "specularcolor", "rootcolor", "tipcolor",
            "tipfadestart", "tipfadeend", "specbandstart", "specbandend", "specbandfade",
            "texture"});
  struct Float {
    const char* name;
    Range range;
  };
  const Float floats[] = {{"Ka", Range::at_least(0.0)},
                          {"Kd", Range::at_least(0.0)},
                          {"Ks", Range::at_least(0.0)},
                          {"roughness", Range{0.0, 1e6, true, false}},
                          {"fibrediffuse", Range::within(0.0, 1.0)}};
  for (const Float& f : floats)
    optional(j, key, f.name, [&](const json& v, const std::string& k) {
      s.shading.push_back({"float", f.name, {r.real(v, k, f.range)}, {}});
    });
  for (const char* name : {"specularcolor", "rootcolor", "tipcolor"})
    optional(j, key, name, [&](const json& v, const std::string& k) {
      const glm::vec3 c = r.rgb(v, k);
      s.shading.push_back({"color", name, {c.x, c.y, c.z}, {}});
    });
  for (const char* name :
       {"tipfadestart", "tipfadeend", "specbandstart", "specbandend", "specbandfade"})
    optional(j, key, name, [&](const json& v, const std::string& k) {
      s.shading.push_back({"float", name, {r.real(v, k, Range::within(0.0, 1.0))}, {}});
    });
  // Passed to the renderer as written: it finds the texture on its own
  // texture search path.
  optional(j, key, "texture", [&](const json& v, const std::string& k) {
    s.shading.push_back({"string", "texturename", {}, r.string(v, k)});
  });
}

FeatherSystem read_system(Reader& r, const json& j, const std::string& key, std::size_t index) {
  r.object(
      j, key,
      {"name",       "seed",         "region", "density", "spacing",   "follicles", "max_follicles",
       "length",     "inclination",  "polar",  "roll",    "curvature", "stiffness", "barbs",
       "barb_width", "rachis_width", "color",  "vane",    "ribbons",   "lod",       "pattern",
       "pattern_variations", "shading", "layer"});
  FeatherSystem s;
  s.name = "system" + std::to_string(index);
  using K = const std::string&;
  optional(j, key, "name", [&](const json& v, K k) { s.name = r.file_name(v, k); });
  optional(j, key, "seed", [&](const json& v, K k) { s.seed = r.uint64(v, k); });
  optional(j, key, "region", [&](const json& v, K k) {
    if (!v.is_string()) r.expected(k, "a string (an OpenEXR file)", v);
    s.region = r.map(v, k);
  });
  auto attr = [&](const char* name, Attribute& a, const Range& range) {
    optional(j, key, name, [&](const json& v, K k) { a = r.attribute(v, k, a.constant, range); });
  };
  attr("density", s.density, Range::within(0.0, 1.0));
  optional(j, key, "spacing",
           [&](const json& v, K k) { s.spacing_factor = r.real(v, k, Range::above(0.0)); });
  optional(j, key, "follicles", [&](const json& v, K k) {
    r.array(v, k);
    s.follicles.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto uv = r.numbers<2>(v[i], item(k, i), "[u, v]");
      s.follicles.emplace_back(uv[0], uv[1]);
    }
  });
  optional(j, key, "max_follicles", [&](const json& v, K k) {
    s.max_follicles = r.int32(v, k, 1, std::numeric_limits<int>::max());
  });
  attr("length", s.length, Range{0.0, 1e15, true, false});  // Limits::kMaxMagnitude
  attr("inclination", s.inclination, Range::within(-90.0, 90.0));
  attr("polar", s.polar, Range::any());
  attr("roll", s.roll, Range::any());
  attr("curvature", s.curvature, Range::within(-360.0, 360.0));
  attr("stiffness", s.stiffness, Range::within(0.0, 1.0));
  attr("layer", s.layer, Range::within(-1e6, 1e6));
  attr("barbs", s.barbs, Range::within(0.0, double(Limits::kMaxBarbsPerSide)));
  optional(j, key, "barb_width",
           [&](const json& v, K k) { read_widths(r, v, k, s.barb_width_root, s.barb_width_tip); });
  optional(j, key, "rachis_width", [&](const json& v, K k) {
    read_widths(r, v, k, s.rachis_width_root, s.rachis_width_tip);
  });
  optional(j, key, "color", [&](const json& v, K k) { s.color = r.color(v, k); });
  optional(j, key, "vane", [&](const json& v, K k) { read_vane(r, v, k, s.vane); });
  optional(j, key, "ribbons", [&](const json& v, K k) { s.ribbons = r.boolean(v, k); });
  optional(j, key, "lod", [&](const json& v, K k) { s.lod = r.real(v, k, Range::above(0.0)); });
  optional(j, key, "pattern", [&](const json& v, K k) { s.pattern = r.string(v, k, true); });
  optional(j, key, "pattern_variations",
           [&](const json& v, K k) { s.pattern_variations = r.int32(v, k, 1, 64); });
  optional(j, key, "shading", [&](const json& v, K k) { read_shading(r, v, k, s); });
  return s;
}

std::string read_text(const std::string& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path + ": no such file");
  if (fs::is_directory(status)) throw InputError(path + ": is a folder, not a groom file");
  // The JSON tree takes many times the file's size: refuse before reading.
  const std::size_t most = limit_from_env("FEATHERS_MAX_GROOM_BYTES", kMaxGroomBytes);
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > most)
    throw InputError(path + ": " + std::to_string(size) + " bytes, more than the limit of " +
                     std::to_string(most) +
                     " for a groom (raise it with FEATHERS_MAX_GROOM_BYTES)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path + ": cannot read");
  return text;
}

using K = const std::string&;

/// The frame's keys: rest frame, frames, name, header, format, samples,
/// shading rate, display and camera.
void read_frame_keys(Reader& r, const json& top, Groom& g) {
  optional(top, "", "rest_frame",
           [&](const json& v, K k) { g.rest_frame = r.int32(v, k, -1000000000, 1000000000); });
  optional(top, "", "frames", [&](const json& v, K k) {
    g.frames = r.string(v, k);
    try {
      parse_frame_range(g.frames);
    } catch (const InputError& e) {
      r.fail(k, e.what());
    }
  });
  optional(top, "", "name", [&](const json& v, K k) { g.name = r.file_name(v, k); });
  optional(top, "", "header", [&](const json& v, K k) {
    g.header = r.resolve(r.string(v, k));
    std::error_code ec;
    const auto status = fs::status(g.header, ec);
    if (!fs::exists(status)) r.fail(k, g.header + ": no such file");
    if (fs::is_directory(status)) r.fail(k, g.header + ": is a folder, not a RIB file");
  });
  optional(top, "", "format", [&](const json& v, K k) {
    if (!v.is_array() || v.size() < 2 || v.size() > 3) {
      if (v.is_array())
        r.fail(k, "expected [width, height] or [width, height, pixel_aspect], got " +
                      std::to_string(v.size()) + " entries");
      r.expected(k, "[width, height] or [width, height, pixel_aspect]", v);
    }
    g.width = r.int32(v[0], item(k, 0), 1, 65536);
    g.height = r.int32(v[1], item(k, 1), 1, 65536);
    if (v.size() == 3) g.pixel_aspect = r.real(v[2], item(k, 2), Range::above(0.0));
  });
  optional(top, "", "pixel_samples",
           [&](const json& v, K k) { g.pixel_samples = r.int32(v, k, 1, 256); });
  optional(top, "", "shading_rate",
           [&](const json& v, K k) { g.shading_rate = r.real(v, k, Range::above(0.0)); });
  optional(top, "", "display", [&](const json& v, K k) { read_display(r, v, k, g.display); });
  optional(top, "", "camera", [&](const json& v, K k) { read_camera(r, v, k, g); });
}

/// The lights (a distant light and an ambient one when there are none).
void read_lights(Reader& r, const json& top, Groom& g) {
  if (auto it = top.find("lights"); it != top.end()) {
    r.array(*it, "lights");
    for (std::size_t i = 0; i < it->size(); ++i) {
      g.lights.push_back(read_light(r, (*it)[i], item("lights", i)));
      if (g.lights.back().name.empty()) g.lights.back().name = "light" + std::to_string(i);
      for (std::size_t k = 0; k + 1 < g.lights.size(); ++k)
        if (g.lights[k].name == g.lights.back().name)
          r.fail(child(item("lights", i), "name"),
                 "\"" + g.lights.back().name + "\" is also the name of " + item("lights", k));
    }
  } else {
    Light ambient;
    ambient.type = "ambient";
    ambient.intensity = 0.2f;
    ambient.name = "light1";
    g.lights = {Light{}, ambient};
    g.lights[0].name = "light0";
  }
}

/// The skin, the shading, the shadows, the grouping and the shutter.
void read_look(Reader& r, const json& top, Groom& g) {
  optional(top, "", "skin", [&](const json& v, K k) {
    r.object(v, k, {"render", "color", "surface"});
    optional(v, k, "render", [&](const json& x, K kk) { g.skin = r.boolean(x, kk); });
    optional(v, k, "color", [&](const json& x, K kk) { g.skin_color = r.rgb(x, kk); });
    optional(v, k, "surface", [&](const json& x, K kk) { g.skin_surface = r.string(x, kk); });
  });
  optional(top, "", "feather_surface",
           [&](const json& v, K k) { g.feather_surface = r.string(v, k); });
  optional(top, "", "shading", [&](const json& v, K k) {
    r.object(v, k, {"mode"});
    optional(v, k, "mode", [&](const json& x, K kk) {
      g.shading_mode = r.string(x, kk);
      if (g.shading_mode != "rsl" && g.shading_mode != "ris" && g.shading_mode != "none")
        r.fail(kk, "expected \"rsl\", \"ris\" or \"none\", got " + x.dump());
    });
  });
  optional(top, "", "shadows", [&](const json& v, K k) {
    r.object(v, k, {"enabled", "resolution", "deep"});
    optional(v, k, "enabled", [&](const json& x, K kk) { g.shadows.enabled = r.boolean(x, kk); });
    optional(v, k, "resolution",
             [&](const json& x, K kk) { g.shadows.resolution = r.int32(x, kk, 16, 16384); });
    optional(v, k, "deep", [&](const json& x, K kk) { g.shadows.deep = r.boolean(x, kk); });
  });
  optional(top, "", "group_size",
           [&](const json& v, K k) { g.group_size = r.int32(v, k, 1, 100000); });
  optional(top, "", "feathers_per_procedural",
           [&](const json& v, K k) { g.feathers_per_procedural = r.int32(v, k, 1, 1000); });
  optional(top, "", "shutter", [&](const json& v, K k) {
    const auto s = r.numbers<2>(v, k, "[open, close]", Range::within(-1.0, 1.0));
    if (!(s[1] >= s[0])) r.fail(k, "the shutter closes before it opens");
    g.shutter_open = s[0];
    g.shutter_close = s[1];
  });
}

/// solvers.dynamics: the simulation's settings and the preroll.
void read_dynamics(Reader& r, const json& x, K kk, SolverSettings& s) {
  DynamicsSettings& d = s.dynamics;
  r.object(x, kk, {"enabled", "particles", "substeps", "damping", "gravity", "wind",
                   "frame_rate", "seed", "preroll"});
  optional(x, kk, "preroll", [&](const json& y, K ky) { s.preroll = r.int32(y, ky, 0, 100000); });
  optional(x, kk, "enabled", [&](const json& y, K ky) { d.enabled = r.boolean(y, ky); });
  optional(x, kk, "particles",
           [&](const json& y, K ky) { d.particles = r.int32(y, ky, 2, kMaxDynamicsParticles); });
  optional(x, kk, "substeps",
           [&](const json& y, K ky) { d.substeps = r.int32(y, ky, 1, kMaxDynamicsSubsteps); });
  optional(x, kk, "damping",
           [&](const json& y, K ky) { d.damping = r.real(y, ky, Range::within(0.0, 1.0)); });
  optional(x, kk, "gravity", [&](const json& y, K ky) { d.gravity = r.vec3(y, ky); });
  optional(x, kk, "frame_rate",
           [&](const json& y, K ky) { d.frame_rate = r.real(y, ky, Range::above(0.0)); });
  optional(x, kk, "seed", [&](const json& y, K ky) {
    d.seed = std::uint64_t(r.int32(y, ky, 0, std::numeric_limits<int>::max()));
  });
  optional(x, kk, "wind", [&](const json& y, K ky) {
    r.object(y, ky, {"direction", "strength", "turbulence"});
    optional(y, ky, "direction",
             [&](const json& z, K kz) { d.wind_direction = r.vec3(z, kz); });
    optional(y, ky, "strength", [&](const json& z, K kz) {
      d.wind_strength = r.real(z, kz, Range::at_least(0.0));
    });
    optional(y, ky, "turbulence", [&](const json& z, K kz) {
      d.wind_turbulence = r.real(z, kz, Range::at_least(0.0));
    });
  });
}

/// "solvers": each solver's switch and settings.
void read_solvers(Reader& r, const json& v, K k, SolverSettings& s) {
  r.object(v, k, {"barbs", "interpenetration", "coherence", "slide", "dynamics"});
  optional(v, k, "barbs", [&](const json& x, K kk) {
    r.object(x, kk, {"enabled", "offset"});
    optional(x, kk, "enabled", [&](const json& y, K ky) { s.barbs = r.boolean(y, ky); });
    optional(x, kk, "offset",
             [&](const json& y, K ky) { s.skin_offset = r.real(y, ky, Range::within(0.0, 1.0)); });
  });
  optional(v, k, "interpenetration", [&](const json& x, K kk) {
    r.object(x, kk, {"enabled", "gap", "iterations", "sheet_barbs", "max_lift", "max_barb_turn"});
    optional(x, kk, "enabled",
             [&](const json& y, K ky) { s.interpenetration = r.boolean(y, ky); });
    optional(x, kk, "gap", [&](const json& y, K ky) {
      s.interpenetration_gap = r.real(y, ky, Range::within(0.0, 1e15));
    });
    optional(x, kk, "iterations", [&](const json& y, K ky) {
      s.interpenetration_iterations = r.int32(y, ky, 0, 1000);
    });
    optional(x, kk, "sheet_barbs", [&](const json& y, K ky) {
      s.interpenetration_sheet_barbs = r.int32(y, ky, 2, kMaxSheetBarbs);
    });
    optional(x, kk, "max_lift", [&](const json& y, K ky) {
      s.interpenetration_max_lift = r.real(y, ky, Range::within(0.0, 1e6));
    });
    optional(x, kk, "max_barb_turn", [&](const json& y, K ky) {
      s.interpenetration_max_barb_turn = r.real(y, ky, Range::within(0.0, 180.0));
    });
  });
  optional(v, k, "coherence", [&](const json& x, K kk) {
    r.object(x, kk, {"enabled", "max_turn"});
    optional(x, kk, "enabled", [&](const json& y, K ky) { s.coherence = r.boolean(y, ky); });
    optional(x, kk, "max_turn",
             [&](const json& y, K ky) { s.max_turn = r.real(y, ky, Range::within(0.0, 180.0)); });
  });
  optional(v, k, "slide", [&](const json& x, K kk) {
    r.object(x, kk, {"enabled"});
    optional(x, kk, "enabled", [&](const json& y, K ky) { s.slide = r.boolean(y, ky); });
  });
  optional(v, k, "dynamics", [&](const json& x, K kk) { read_dynamics(r, x, kk, s); });
}

/// The feather systems: at least one, each named once.
void read_systems(Reader& r, const json& top, Groom& g) {
  auto it = top.find("systems");
  if (it == top.end()) r.fail("systems", "missing: the groom needs at least one feather system");
  r.array(*it, "systems");
  if (it->empty()) r.fail("systems", "empty: the groom needs at least one feather system");
  for (std::size_t i = 0; i < it->size(); ++i) {
    const std::string key = item("systems", i);
    g.systems.push_back(read_system(r, (*it)[i], key, i));
    g.systems.back().bare = g.bare;
    for (std::size_t k = 0; k + 1 < g.systems.size(); ++k)
      if (g.systems[k].name == g.systems.back().name)
        r.fail(child(key, "name"),
               "\"" + g.systems.back().name + "\" is also the name of " + item("systems", k));
  }
}

}  // namespace

Groom read_groom(const std::string& path) {
  std::string folder = fs::path(path).parent_path().string();
  if (folder.empty()) folder = ".";
  return parse_groom(read_text(path), path, folder);
}

Groom parse_groom(const std::string& text, const std::string& path, const std::string& folder) {
  Groom g;
  g.path = path;
  g.folder = folder.empty() ? "." : folder;
  const json doc = parse(path, text);
  Reader r(path, g.folder);
  if (!doc.is_object())
    r.fail("", "expected a JSON object at the top level, got " + std::string(type_name(doc)));

  // The version first: a newer groom may have keys this reader does not know.
  optional(doc, "", "version", [&](const json& v, const std::string& k) {
    const long long version = r.integer(v, k, Range::any());
    if (version != 1) r.fail(k, "groom version " + v.dump() + " is not supported (only 1 is read)");
  });
  const json& top =
      r.object(doc, "",
               {"version", "cache", "rest_frame", "frames", "name", "header", "format",
                "pixel_samples", "shading_rate", "display", "camera", "lights", "skin",
                "feather_surface", "group_size", "feathers_per_procedural", "shutter",
                "motion_samples", "solvers", "systems", "shading", "shadows", "bare", "renderer"});
  read_cache(r, top, g);
  read_frame_keys(r, top, g);
  read_lights(r, top, g);
  read_look(r, top, g);
  optional(top, "", "solvers", [&](const json& v, K k) { read_solvers(r, v, k, g.solvers); });
  optional(top, "", "motion_samples", [&](const json& v, K k) {
    g.motion_samples = r.int32(v, k, 1, Limits::kMaxMotionSamples);
  });

  optional(top, "", "bare", [&](const json& v, K k) {
    if (!v.is_string()) r.expected(k, "a string (an OpenEXR file)", v);
    g.bare = r.map(v, k);
  });
  optional(top, "", "renderer", [&](const json& v, K k) {
    if (!parse_renderer_family(r.string(v, k), g.renderer))
      r.fail(k, "expected \"any\", \"prman\", \"3delight\" or \"aqsis\", got " + v.dump());
  });

  read_systems(r, top, g);
  return g;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
