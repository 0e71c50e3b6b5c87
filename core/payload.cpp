#include "feathers/core/payload.h"

#include "feathers/core/expand.h"
#include "feathers/core/numbers.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

void put(std::string& out, float v) {
  out.push_back(' ');
  append_float(out, v);
}

void put(std::string& out, const glm::vec3& v) {
  put(out, v.x);
  put(out, v.y);
  put(out, v.z);
}

void put(std::string& out, const Cubic3& c) {
  for (const auto& p : c) put(out, p);
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/// Appends the decimal digits from s[p] on to w (w = 10 w + digit, modulo
/// 2^64), eight at a time where it can; the position after the last digit.
/// The caller counts the digits and gives up on more than w can hold.
std::size_t digits_at(const char* s, std::size_t p, std::size_t n, std::uint64_t& w) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  constexpr std::uint64_t kHigh = 0xF0F0F0F0F0F0F0F0ull, kZeros = 0x3030303030303030ull;
  while (p + 8 <= n) {
    std::uint64_t chunk;
    std::memcpy(&chunk, s + p, 8);  // the first character in the lowest byte
    // Every byte 0x30 .. 0x39: its high nibble 3, and still 3 after adding 6.
    if ((chunk & kHigh) != kZeros || ((chunk + 0x0606060606060606ull) & kHigh) != kZeros) break;
    chunk -= kZeros;
    // Pairs: byte 2k holds 10 d(2k) + d(2k+1).
    chunk = chunk * 10 + (chunk >> 8);
    // Bytes 0, 2, 4, 6 hold the pairs p0 .. p3: 10^6 p0 + 10^4 p1 + 100 p2 + p3
    // lands in the high half of the sum (the low halves cannot carry).
    const std::uint64_t even = chunk & 0x000000FF000000FFull;
    const std::uint64_t odd = (chunk >> 16) & 0x000000FF000000FFull;
    const std::uint64_t eight =
        (even * (100 + (std::uint64_t(1000000) << 32)) + odd * (1 + (std::uint64_t(10000) << 32))) >>
        32;
    w = w * 100000000 + eight;
    p += 8;
  }
#endif
  while (p < n && unsigned(s[p]) - '0' < 10) {
    w = w * 10 + unsigned(s[p] - '0');
    ++p;
  }
  return p;
}

/// A cursor over the payload. Tokens are views into the text: nothing is
/// allocated per token.
class Reader {
 public:
  explicit Reader(std::string_view text) : text_(text) {}

  std::string_view next() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    start_ = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start_, pos_ - start_);
  }

  bool at_end() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
    start_ = pos_;
    return pos_ == text_.size();
  }

  /// The `n` bytes after the single white-space byte that ends the last
  /// token, which must be followed by white space or the end; false (nothing
  /// consumed) otherwise.
  bool raw(std::size_t n, std::string_view& out) {
    if (pos_ >= text_.size() || !is_space(text_[pos_]) || text_.size() - pos_ - 1 < n) return false;
    const std::size_t begin = pos_ + 1;
    if (begin + n < text_.size() && !is_space(text_[begin + n])) return false;
    start_ = begin;
    pos_ = begin + n;
    out = text_.substr(begin, n);
    return true;
  }

  /// The next token as a float, when it is a plain decimal number (digits,
  /// an optional fraction and exponent) that the exact fast path below
  /// reads as std::from_chars would, and within `limit` in magnitude. False,
  /// with nothing consumed, for anything else: the caller then reads the
  /// token with std::from_chars, which also explains what is wrong.
  ///
  /// The fast path (Clinger's): the decimal significand w, at most 19
  /// digits, and the power of ten e; when w <= 2^53 and |e| <= 22 both are
  /// exact doubles and w * 10^e (or w / 10^-e) is the correctly rounded
  /// double of the exact value. Rounding that double to float gives the
  /// float nearest the exact value unless the double lies exactly halfway
  /// between two floats (then the exact value may lie on either side), so
  /// that case, and any result outside the normal floats, goes to
  /// std::from_chars.
  bool fast_float(float& v, float limit) {
    std::size_t p = pos_;
    const std::size_t n = text_.size();
    const char* s = text_.data();
    while (p < n && is_space(s[p])) ++p;
    const std::size_t begin = p;
    const bool negative = p < n && s[p] == '-';
    if (negative) ++p;
    // The significand w: the digits after any leading zeros, integer part
    // then fraction; exponent counts the fraction's digits.
    std::uint64_t w = 0;
    int exponent = 0;
    const std::size_t lead = p;
    while (p < n && s[p] == '0') ++p;
    std::size_t first = p;  // the first significant digit, once there is one
    p = digits_at(s, p, n, w);
    bool any = p > lead;
    if (p < n && s[p] == '.') {
      const std::size_t fraction = ++p;
      if (w == 0) {
        while (p < n && s[p] == '0') ++p;
        first = p;
      }
      p = digits_at(s, p, n, w);
      any = any || p > fraction;
      exponent = -int(p - fraction);
      if (p - first - (first < fraction ? 1 : 0) > 19) return false;
    } else if (p - first > 19) {
      return false;
    }
    if (!any) return false;
    if (p < n && (s[p] == 'e' || s[p] == 'E')) {
      ++p;
      const bool down = p < n && s[p] == '-';
      if (p < n && (s[p] == '-' || s[p] == '+')) ++p;
      int e = 0, count = 0;
      while (p < n && unsigned(s[p]) - '0' < 10 && count < 4) {
        e = e * 10 + (s[p++] - '0');
        ++count;
      }
      if (count == 0 || count == 4) return false;
      exponent += down ? -e : e;
    }
    if (p < n && !is_space(s[p])) return false;
    float f = 0.0f;
    if (w != 0) {
      static constexpr double kTens[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                           1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                           1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
      if (w > (std::uint64_t(1) << 53) || exponent < -22 || exponent > 22) return false;
      const double d = exponent < 0 ? double(w) / kTens[-exponent] : double(w) * kTens[exponent];
      std::uint64_t bits;
      std::memcpy(&bits, &d, sizeof bits);
      // Halfway between two floats: the 29 bits below a float's last are 1000...0.
      if ((bits & ((std::uint64_t(1) << 29) - 1)) == (std::uint64_t(1) << 28)) return false;
      if (!(d >= double(std::numeric_limits<float>::min()) && d <= double(limit))) return false;
      f = float(d);
    }
    v = negative ? -f : f;
    start_ = begin;
    pos_ = p;
    return true;
  }

  std::size_t token_offset() const { return start_; }
  std::size_t position() const { return pos_; }
  std::size_t size() const { return text_.size(); }
  std::size_t remaining() const { return text_.size() - pos_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t start_ = 0;
};

/// Where the parser is, for messages; formatted only on error.
struct Context {
  long feather = -1;  ///< index in the payload
  std::uint64_t id = 0;
  bool have_id = false;
  int sample = -1;
  const char* field = "";
};

class Decoder {
 public:
  explicit Decoder(std::string_view text) : in_(text) {}

  DecodeResult run() {
    DecodeResult r;
    try {
      r.ok = parse(r.set);
    } catch (const std::bad_alloc&) {
      fail("out of memory");
      r.ok = false;
    }
    if (!r.ok) {
      r.set = FeatherSet{};
      r.offset = error_offset_;
      r.error = error_;
    }
    return r;
  }

 private:
  bool fail(const std::string& what) { return fail_at(in_.token_offset(), what); }

  bool fail_at(std::size_t offset, const std::string& what) {
    if (!error_.empty()) return false;
    error_offset_ = offset;
    std::string e = "byte " + std::to_string(error_offset_);
    if (ctx_.feather >= 0) {
      e += ", feather " + std::to_string(ctx_.feather);
      if (ctx_.have_id) e += " (id " + std::to_string(ctx_.id) + ")";
    }
    if (ctx_.sample >= 0) e += ", motion sample " + std::to_string(ctx_.sample);
    if (*ctx_.field) e += std::string(", ") + ctx_.field;
    error_ = e + ": " + what;
    return false;
  }

  static std::string shown(std::string_view tok) {
    if (tok.empty()) return "the end of the payload";
    std::string s = "'";
    for (char c : tok.substr(0, 24)) s.push_back((c >= 32 && c < 127) ? c : '?');
    if (tok.size() > 24) s += "...";
    return s + "'";
  }

  bool read_float(float& v, const char* field) {
    ctx_.field = field;
    if (in_.fast_float(v, Limits::kMaxMagnitude)) return true;
    const std::string_view tok = in_.next();
    const char* b = tok.data();
    const char* e = b + tok.size();
    const auto r = std::from_chars(b, e, v);
    if (tok.empty() || r.ec != std::errc() || r.ptr != e) {
      if (r.ec == std::errc::result_out_of_range && r.ptr == e)
        return fail("number " + shown(tok) + " is out of single-precision range");
      return fail("expected a number, found " + shown(tok));
    }
    if (!std::isfinite(v) || std::fabs(v) > Limits::kMaxMagnitude)
      return fail("number " + shown(tok) + " is not finite or exceeds 1e15 in magnitude");
    static_assert(Limits::kMaxMagnitude == 1e15f, "the message above names the limit");
    return true;
  }

  template <class Int>
  bool read_int(Int& v, Int lo, Int hi, const char* field) {
    ctx_.field = field;
    const std::string_view tok = in_.next();
    const char* b = tok.data();
    const char* e = b + tok.size();
    const auto r = std::from_chars(b, e, v);
    if (tok.empty() || r.ec == std::errc::invalid_argument || r.ptr != e)
      return fail("expected an integer, found " + shown(tok));
    if (r.ec == std::errc::result_out_of_range || v < lo || v > hi)
      return fail("integer " + shown(tok) + " is outside " + std::to_string(lo) + " .. " +
                  std::to_string(hi));
    return true;
  }

  bool expect(std::string_view word, const char* field) {
    ctx_.field = field;
    const std::string_view tok = in_.next();
    if (tok != word)
      return fail("expected '" + std::string(word) + "', found " + shown(tok));
    return true;
  }

  bool read_vec(glm::vec3& v, const char* field) {
    return read_float(v.x, field) && read_float(v.y, field) && read_float(v.z, field);
  }

  bool read_cubic(Cubic3& c, const char* field) {
    for (auto& p : c)
      if (!read_vec(p, field)) return false;
    return true;
  }

  bool read_non_negative(float& v, const char* field) {
    if (!read_float(v, field)) return false;
    if (v < 0.0f) return fail("must be >= 0");
    return true;
  }

  bool parse_params(ControlParams& p, const char* count_field, const char* t_field) {
    if (!read_int(p.count, 2, Limits::kMaxControlBarbs, count_field)) return false;
    for (int k = 0; k < p.count; ++k) {
      if (!read_float(p.t[k], t_field)) return false;
      if (p.t[k] < 0.0f || p.t[k] > 1.0f) return fail("rachis parameter must be in [0, 1]");
      if (k > 0 && !(p.t[k] > p.t[k - 1]))
        return fail("rachis parameters must be strictly increasing");
    }
    return true;
  }

  /// The pattern list of a version-2 payload: count, then per path its byte
  /// length and the bytes themselves.
  bool parse_patterns(FeatherSet& set) {
    int count = 0;
    if (!read_int(count, 0, Limits::kMaxPatternsPerPayload, "pattern file count")) return false;
    // Each path takes at least 3 bytes ("1 x"); never reserve beyond the text.
    if (std::size_t(count) > in_.remaining() / 3 + 1)
      return fail("the payload is too short for " + std::to_string(count) + " pattern files");
    set.patterns.reserve(std::size_t(count));
    for (int i = 0; i < count; ++i) {
      std::size_t length = 0;
      if (!read_int(length, std::size_t(1), std::size_t(Limits::kMaxPatternPathLength),
                    "pattern file path length"))
        return false;
      std::string_view path;
      if (!in_.raw(length, path))
        return fail_at(std::min(in_.position() + 1, in_.size()),
                       "expected one space and a pattern file path of " +
                           std::to_string(length) + " bytes, followed by white space or the end");
      ctx_.field = "pattern file path";
      const std::string why = validate_pattern_path(path);
      if (!why.empty()) return fail("pattern file " + std::to_string(i) + ": " + why);
      set.patterns.emplace_back(path);
    }
    return true;
  }

  bool parse_feather(Feather& f, int samples, int version, int patterns) {
    if (!expect("F", "feather marker")) return false;
    if (!read_int(f.id, std::uint64_t(0), ~std::uint64_t(0), "id")) return false;
    ctx_.id = f.id;
    ctx_.have_id = true;
    if (!read_non_negative(f.barb_density, "barb density") ||
        !read_non_negative(f.barb_width_root, "barb root width") ||
        !read_non_negative(f.barb_width_tip, "barb tip width") ||
        !read_non_negative(f.rachis_width_root, "rachis root width") ||
        !read_non_negative(f.rachis_width_tip, "rachis tip width") ||
        !read_non_negative(f.color.r, "colour") || !read_non_negative(f.color.g, "colour") ||
        !read_non_negative(f.color.b, "colour"))
      return false;
    f.pattern = -1;
    if (version >= 2 && !read_int(f.pattern, std::int32_t(-1), std::int32_t(patterns - 1),
                                  "pattern index"))
      return false;
    if (!parse_params(f.params[kLeft], "left control barb count", "left control barb parameter") ||
        !parse_params(f.params[kRight], "right control barb count",
                      "right control barb parameter"))
      return false;
    // Poses are stored as they are read, so that memory grows with the text
    // actually parsed, never with the counts it claims.
    f.poses.clear();
    for (int i = 0; i < samples; ++i) {
      ctx_.sample = samples > 1 ? i : -1;
      FeatherPose pose;
      if (!expect("P", "pose marker") || !read_cubic(pose.rachis, "rachis CVs") ||
          !read_vec(pose.skin_normal, "skin normal"))
        return false;
      for (int s = 0; s < 2; ++s)
        for (int k = 0; k < f.params[s].count; ++k)
          if (!read_cubic(pose.barbs[s][k], s == kLeft ? "left control barb CVs"
                                                       : "right control barb CVs"))
            return false;
      f.poses.push_back(pose);
    }
    ctx_.sample = -1;
    ctx_.field = "";
    const std::string e = validate(f, samples);
    if (!e.empty()) return fail(e);
    return true;
  }

  bool parse(FeatherSet& set) {
    ctx_.field = "format version (a payload starts with FD1 or FD2)";
    const std::string_view magic = in_.next();
    int version = 0;
    if (magic == kPayloadMagicV1)
      version = 1;
    else if (magic == kPayloadMagic)
      version = 2;
    else
      return fail("expected 'FD1' or 'FD2', found " + shown(magic));
    int feathers = 0, samples = 0;
    if (!read_int(feathers, 1, Limits::kMaxFeathersPerPayload, "feather count")) return false;
    const std::size_t feathers_offset = in_.token_offset();
    if (!read_int(samples, 1, Limits::kMaxMotionSamples, "motion sample count")) return false;
    set.times.assign(std::size_t(samples), 0.0f);
    for (int i = 0; i < samples; ++i) {
      if (!read_float(set.times[std::size_t(i)], "motion sample time")) return false;
      if (i > 0 && set.times[std::size_t(i)] < set.times[std::size_t(i) - 1])
        return fail("motion sample times must not decrease");
    }
    int ribbons = 0;
    if (!read_int(ribbons, 0, 1, "ribbons flag") || !read_float(set.lod, "lod")) return false;
    if (!(set.lod > 0.0f)) return fail("lod must be > 0");
    set.ribbons = ribbons != 0;
    if (version >= 2 && !parse_patterns(set)) return false;
    // Each feather takes at least 30 bytes ("F 0 0 0 0 0 0 0 0 0 2 0 1 2 0 1 P" and its CVs
    // are far more); never reserve more than the text could hold.
    const std::size_t room = in_.remaining() / 30 + 1;
    if (std::size_t(feathers) > room) {
      ctx_.field = "feather count";
      return fail_at(feathers_offset,
                     "the payload is too short for " + std::to_string(feathers) + " feathers");
    }
    set.feathers.resize(std::size_t(feathers));
    long long barb_samples = 0;
    for (int i = 0; i < feathers; ++i) {
      ctx_ = Context{};
      ctx_.feather = i;
      Feather& f = set.feathers[std::size_t(i)];
      if (!parse_feather(f, samples, version, int(set.patterns.size()))) return false;
      barb_samples += (full_barb_count(f, kLeft) + full_barb_count(f, kRight)) * (long long)samples;
      if (barb_samples > Limits::kMaxBarbSamplesPerPayload)
        return fail("the payload would grow more than " +
                    std::to_string(Limits::kMaxBarbSamplesPerPayload) +
                    " barbs (counting each motion sample)");
    }
    ctx_ = Context{};
    if (!in_.at_end()) {
      const std::string_view extra = in_.next();
      return fail("unexpected text after the last feather: " + shown(extra));
    }
    return true;
  }

  Reader in_;
  Context ctx_;
  std::string error_;
  std::size_t error_offset_ = 0;
};

}  // namespace

std::string encode_payload(const FeatherSet& set) {
  std::string out;
  out.reserve(64 + set.feathers.size() * std::size_t(set.samples()) * 1200);
  // Version 1 when nothing needs version 2, so that old readers still read
  // every payload without patterns.
  const bool v2 = !set.patterns.empty();
  out += v2 ? kPayloadMagic : kPayloadMagicV1;
  out.push_back(' ');
  append_int(out, std::int64_t(set.feathers.size()));
  out.push_back(' ');
  append_int(out, set.samples());
  for (float t : set.times) put(out, t);
  out += set.ribbons ? " 1" : " 0";
  put(out, set.lod);
  if (v2) {
    out.push_back(' ');
    append_int(out, std::int64_t(set.patterns.size()));
    for (const std::string& path : set.patterns) {
      out.push_back(' ');
      append_int(out, std::int64_t(path.size()));
      out.push_back(' ');
      out += path;
    }
  }
  for (const Feather& f : set.feathers) {
    out += " F ";
    append_uint(out, f.id);
    put(out, f.barb_density);
    put(out, f.barb_width_root);
    put(out, f.barb_width_tip);
    put(out, f.rachis_width_root);
    put(out, f.rachis_width_tip);
    put(out, f.color);
    if (v2) {
      out.push_back(' ');
      append_int(out, f.pattern);
    }
    for (int s = 0; s < 2; ++s) {
      out.push_back(' ');
      append_int(out, f.params[s].count);
      for (int k = 0; k < f.params[s].count; ++k) put(out, f.params[s].t[k]);
    }
    for (const FeatherPose& pose : f.poses) {
      out += " P";
      put(out, pose.rachis);
      put(out, pose.skin_normal);
      for (int s = 0; s < 2; ++s)
        for (int k = 0; k < f.params[s].count; ++k) put(out, pose.barbs[s][k]);
    }
  }
  return out;
}

DecodeResult decode_payload(std::string_view text) { return Decoder(text).run(); }

FEATHERS_NAMESPACE_END
}  // namespace feathers
