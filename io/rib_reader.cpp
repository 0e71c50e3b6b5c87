#include "feathers/io/rib_reader.h"

#include "feathers/core/input_limits.h"
#include "feathers/core/numbers.h"

#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
bool is_name_start(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; }
bool is_name_char(char c) { return is_name_start(c) || (c >= '0' && c <= '9'); }
bool is_number_start(char c) { return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.'; }
bool is_binary(char c) { return static_cast<unsigned char>(c) >= 0200; }

std::string octal(unsigned c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0%03o", c);
  return buf;
}

/// The shortest text that reads back as exactly v.
std::string double_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, std::size_t(r.ptr - buf));
}

// The binary encoding's tokens (RISpec 3.2, appendix C).
constexpr unsigned kFixedLast = 0217;
constexpr unsigned kShortString = 0220, kShortStringLast = 0237;
constexpr unsigned kLongString = 0240, kLongStringLast = 0243;
constexpr unsigned kFloat = 0244, kDouble = 0245, kRequest = 0246;
constexpr unsigned kFloatArray = 0310, kFloatArrayLast = 0313;
constexpr unsigned kDefineRequest = 0314;
constexpr unsigned kDefineString = 0315, kDefineStringLast = 0316;
constexpr unsigned kStringRef = 0317, kStringRefLast = 0320;
}  // namespace

RibReader::RibReader(std::string_view text, std::string name) : text_(text), name_(std::move(name)) {}

bool RibReader::fail(const std::string& what) {
  error_ = name_ + ":" + std::to_string(line_) + ": " + what;
  return false;
}

bool RibReader::fail_at(std::size_t offset, const std::string& what) {
  error_ = name_ + ":byte " + std::to_string(offset) + ": " + what;
  return false;
}

bool RibReader::inflate() {
  if (prepared_) return true;
  prepared_ = true;
  if (max_bytes_ == 0) {
    try {
      max_bytes_ = limit_from_env("FEATHERS_MAX_RIB_BYTES", kMaxRibBytes);
    } catch (const InputError& e) {
      error_ = name_ + ": " + e.what();
      return false;
    }
  }
  if (text_.size() < 2 || static_cast<unsigned char>(text_[0]) != 0x1f ||
      static_cast<unsigned char>(text_[1]) != 0x8b)
    return true;
  compressed_ = true;
  z_stream zs;
  std::memset(&zs, 0, sizeof zs);
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) {
    error_ = name_ + ": gzip: cannot start inflating";
    return false;
  }
  const auto* in = reinterpret_cast<const Bytef*>(text_.data());
  std::size_t in_pos = 0;
  std::size_t produced = 0;
  constexpr std::size_t kStep = std::size_t(1) << 30;  // what zlib's counters take at once
  auto gz_fail = [&](const std::string& what) {
    inflateEnd(&zs);
    inflated_.clear();
    return fail_at(in_pos, "gzip: " + what);
  };
  while (true) {
    if (produced == inflated_.size()) {
      const std::size_t grown = std::max<std::size_t>(std::size_t(1) << 16, inflated_.size() * 2);
      inflated_.resize(std::min(grown, max_bytes_ + 1));
    }
    zs.next_in = const_cast<Bytef*>(in + in_pos);
    zs.avail_in = uInt(std::min(text_.size() - in_pos, kStep));
    zs.next_out = reinterpret_cast<Bytef*>(inflated_.data() + produced);
    zs.avail_out = uInt(std::min(inflated_.size() - produced, kStep));
    const uInt avail_in = zs.avail_in, avail_out = zs.avail_out;
    const int r = ::inflate(&zs, Z_NO_FLUSH);
    in_pos += avail_in - zs.avail_in;
    produced += avail_out - zs.avail_out;
    if (produced > max_bytes_)
      return gz_fail("inflates to more than " + std::to_string(max_bytes_) +
                     " bytes (FEATHERS_MAX_RIB_BYTES raises the limit)");
    if (r == Z_STREAM_END) {
      // Another member may follow (gzip files concatenate); nothing else may.
      if (in_pos == text_.size()) break;
      if (text_.size() - in_pos >= 2 && in[in_pos] == 0x1f && in[in_pos + 1] == 0x8b) {
        inflateReset(&zs);
        continue;
      }
      return gz_fail("bytes after the end of the compressed stream");
    }
    if (r == Z_MEM_ERROR) return gz_fail("out of memory");
    if (r != Z_OK && r != Z_BUF_ERROR) return gz_fail(zs.msg ? zs.msg : "corrupt data");
    if (in_pos == text_.size() && zs.avail_out > 0)
      return gz_fail("truncated (the data ends before the stream does)");
    if (avail_in == zs.avail_in && avail_out == zs.avail_out) return gz_fail("corrupt data");
  }
  inflateEnd(&zs);
  inflated_.resize(produced);
  text_ = inflated_;
  return true;
}

bool RibReader::take(std::size_t at, std::size_t n, const char* what) {
  const std::size_t left = text_.size() - pos_;
  if (n <= left) return true;
  return fail_at(at, std::string("truncated ") + what + " (" + std::to_string(n) +
                         " bytes needed, " + std::to_string(left) + " left)");
}

std::uint64_t RibReader::unsigned_be(std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v = (v << 8) | static_cast<unsigned char>(text_[pos_++]);
  return v;
}

bool RibReader::count_bytes(std::size_t n) {
  request_bytes_ += n;
  if (request_bytes_ <= max_bytes_) return true;
  return fail_at(pos_, "the request's strings decode to more than " + std::to_string(max_bytes_) +
                           " bytes (FEATHERS_MAX_RIB_BYTES raises the limit)");
}

bool RibReader::read_definition_string(std::size_t at, std::string& out) {
  while (pos_ < text_.size() && is_space(text_[pos_]) && text_[pos_] != '\n') ++pos_;
  if (pos_ < text_.size() && text_[pos_] == '"') return read_string(out);
  if (pos_ < text_.size()) {
    const auto c = static_cast<unsigned char>(text_[pos_]);
    if ((c >= kShortString && c <= kLongStringLast) || c == kStringRef || c == kStringRefLast) {
      Token t;
      RibValue unused;
      if (!read_binary(t, unused)) return false;
      out = std::move(t.text);
      return true;
    }
  }
  return fail_at(at, "expected a string after the definition's code");
}

bool RibReader::read_binary(Token& t, RibValue& array) {
  const std::size_t at = pos_;
  const auto c = static_cast<unsigned char>(text_[pos_++]);
  t = Token{};
  t.offset = at;
  if (c <= kFixedLast) {  // 0200 + 4d + w: w+1 bytes, signed, d of them after the point
    const std::size_t w = (c & 3u) + 1, d = (c - 0200u) >> 2;
    if (!take(at, w, "integer")) return false;
    const std::uint64_t u = unsigned_be(w);
    const std::uint64_t sign = std::uint64_t(1) << (8 * w - 1);
    const std::int64_t v = std::int64_t(u ^ sign) - std::int64_t(sign);
    t.kind = Token::Kind::kNumber;
    if (d == 0) {
      t.number = double(v);
      append_int(t.text, v);
    } else {
      t.number = double(v) / double(std::uint64_t(1) << (8 * d));
      t.text = double_text(t.number);
    }
    return true;
  }
  if (c <= kLongStringLast) {
    std::size_t n = c - kShortString;
    if (c >= kLongString) {
      const std::size_t l = c - kLongString + 1;
      if (!take(at, l, "string length")) return false;
      n = std::size_t(unsigned_be(l));
    }
    if (!take(at, n, "string")) return false;
    t.kind = Token::Kind::kString;
    t.text.assign(text_.substr(pos_, n));
    pos_ += n;
    return true;
  }
  if (c == kFloat) {
    if (!take(at, 4, "float")) return false;
    const auto bits = std::uint32_t(unsigned_be(4));
    float f;
    std::memcpy(&f, &bits, sizeof f);
    t.kind = Token::Kind::kNumber;
    t.number = f;
    append_float(t.text, f);
    return true;
  }
  if (c == kDouble) {
    if (!take(at, 8, "double")) return false;
    const std::uint64_t bits = unsigned_be(8);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    t.kind = Token::Kind::kNumber;
    t.number = v;
    t.text = double_text(v);
    return true;
  }
  if (c == kRequest) {
    if (!take(at, 1, "request code")) return false;
    const auto code = static_cast<unsigned char>(text_[pos_++]);
    if (request_codes_[code].empty())
      return fail_at(at, "request code " + std::to_string(code) + " is used before it is defined (0314)");
    t.kind = Token::Kind::kRequest;
    t.text = request_codes_[code];
    return true;
  }
  if (c >= kFloatArray && c <= kFloatArrayLast) return read_float_array(at, c, t, array);
  if (c == kDefineRequest || (c >= kDefineString && c <= kDefineStringLast))
    return read_definition(at, c);  // kNone
  if (c == kStringRef || c == kStringRefLast) {
    const std::size_t w = c - kStringRef + 1;
    if (!take(at, w, "string token")) return false;
    const auto token = std::uint32_t(unsigned_be(w));
    const auto it = defined_strings_.find(token);
    if (it == defined_strings_.end())
      return fail_at(at, "string token " + std::to_string(token) + " is used before it is defined (0315)");
    if (!count_bytes(it->second.size())) return false;
    t.kind = Token::Kind::kString;
    t.text = it->second;
    return true;
  }
  return fail_at(at, "reserved byte " + octal(c));
}

/// A float array (0310-0313): its length, then that many IEEE floats.
bool RibReader::read_float_array(std::size_t at, unsigned char c, Token& t, RibValue& array) {
  const std::size_t l = c - kFloatArray + 1;
  if (!take(at, l, "float array length")) return false;
  const std::uint64_t n = unsigned_be(l);
  if (n > (text_.size() - pos_) / 4)
    return fail_at(at, "truncated float array (" + std::to_string(n) + " floats, " +
                           std::to_string(text_.size() - pos_) + " bytes left)");
  t.kind = Token::Kind::kFloatArray;
  array = RibValue{};
  array.kind = RibValue::Kind::kNumberArray;
  array.numbers.reserve(std::size_t(n));
  array.numbers_text.reserve(std::size_t(n));
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto bits = std::uint32_t(unsigned_be(4));
    float f;
    std::memcpy(&f, &bits, sizeof f);
    array.numbers.push_back(f);
    std::string text;
    append_float(text, f);
    array.numbers_text.push_back(std::move(text));
  }
  return true;
}

/// A request's or a string's definition (0314, 0315-0316), which yields no
/// token: the name a request code stands for, or the string a token does.
bool RibReader::read_definition(std::size_t at, unsigned char c) {
  if (c == kDefineRequest) {
    if (!take(at, 1, "request definition")) return false;
    const auto code = static_cast<unsigned char>(text_[pos_++]);
    std::string name;
    if (!read_definition_string(at, name)) return false;
    if (name.empty() || !is_name_start(name[0]) ||
        !std::all_of(name.begin(), name.end(), is_name_char))
      return fail_at(at, "request code " + std::to_string(code) + " defined as '" +
                             name.substr(0, 40) + "', which is not a request name");
    request_codes_[code] = std::move(name);
    return true;  // kNone
  }
  if (c >= kDefineString && c <= kDefineStringLast) {
    const std::size_t w = c - kDefineString + 1;
    if (!take(at, w, "string definition")) return false;
    const auto token = std::uint32_t(unsigned_be(w));
    std::string s;
    if (!read_definition_string(at, s)) return false;
    auto& slot = defined_strings_[token];
    defined_bytes_ = defined_bytes_ - slot.size() + s.size();
    if (defined_bytes_ > max_bytes_)
      return fail_at(at, "the defined strings hold more than " + std::to_string(max_bytes_) +
                             " bytes (FEATHERS_MAX_RIB_BYTES raises the limit)");
    slot = std::move(s);
    return true;  // kNone
  }
  return fail_at(at, "reserved byte " + octal(c));
}

void RibReader::skip_space_and_comments(std::vector<RibComment>* comments) {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (c == '\n') {
      ++line_;
      ++pos_;
    } else if (is_space(c)) {
      ++pos_;
    } else if (c == '#') {
      const std::size_t start = pos_ + 1;
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      if (comments) {
        std::string_view body = text_.substr(start, pos_ - start);
        if (!body.empty() && body.back() == '\r') body.remove_suffix(1);
        comments->push_back(RibComment{std::string(body), line_});
      }
    } else {
      return;
    }
  }
}

bool RibReader::read_string(std::string& out) {
  ++pos_;  // opening quote
  const int start_line = line_;
  out.clear();
  while (pos_ < text_.size()) {
    const char c = text_[pos_++];
    if (c == '"') return true;
    if (c == '\n') ++line_;
    if (c != '\\') {
      out.push_back(c);
      continue;
    }
    if (pos_ >= text_.size()) break;
    const char e = text_[pos_++];
    switch (e) {
      case 'n': out.push_back('\n'); break;
      case 'r': out.push_back('\r'); break;
      case 't': out.push_back('\t'); break;
      case 'b': out.push_back('\b'); break;
      case 'f': out.push_back('\f'); break;
      case '\\': out.push_back('\\'); break;
      case '"': out.push_back('"'); break;
      case '\n': ++line_; break;  // line continuation
      case '\r':
        if (pos_ < text_.size() && text_[pos_] == '\n') {
          ++pos_;
          ++line_;
        }
        break;
      default:
        if (e >= '0' && e <= '7') {
          int v = e - '0';
          for (int k = 0; k < 2 && pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '7';
               ++k)
            v = v * 8 + (text_[pos_++] - '0');
          out.push_back(char(v & 0xff));
        } else {
          out.push_back(e);  // an unknown escape stands for the character itself
        }
    }
  }
  line_ = start_line;
  return fail("unterminated string");
}

bool RibReader::read_number(double& v, std::string& text) {
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '[' &&
         text_[pos_] != ']' && text_[pos_] != '"' && text_[pos_] != '#' && !is_binary(text_[pos_]))
    ++pos_;
  text.assign(text_.substr(start, pos_ - start));
  std::string_view t = text;
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
    return fail("malformed number '" + text + "'");
  return true;
}

bool RibReader::read_array(RibValue& v) {
  ++pos_;  // '['
  const int start_line = line_;
  bool have_kind = false;
  while (true) {
    skip_space_and_comments(nullptr);
    if (pos_ >= text_.size()) {
      line_ = start_line;
      return fail("unterminated array");
    }
    const char c = text_[pos_];
    if (c == ']') {
      ++pos_;
      if (!have_kind) v.kind = RibValue::Kind::kNumberArray;
      return true;
    }
    if (is_binary(c)) {  // an encoded value between ASCII brackets
      Token t;
      RibValue unused;
      if (!read_binary(t, unused)) return false;
      if (t.kind == Token::Kind::kNone) continue;
      const bool number = t.kind == Token::Kind::kNumber;
      if (!number && t.kind != Token::Kind::kString)
        return fail_at(t.offset, t.kind == Token::Kind::kRequest
                                     ? "request " + t.text + " inside an array"
                                     : std::string("a float array inside an array"));
      const RibValue::Kind kind = number ? RibValue::Kind::kNumberArray : RibValue::Kind::kStringArray;
      if (have_kind && v.kind != kind) return fail_at(t.offset, "array mixes numbers and strings");
      v.kind = kind;
      have_kind = true;
      if (number) {
        v.numbers.push_back(t.number);
        v.numbers_text.push_back(std::move(t.text));
      } else {
        v.strings.push_back(std::move(t.text));
      }
      continue;
    }
    if (c == '"') {
      if (have_kind && v.kind != RibValue::Kind::kStringArray)
        return fail("array mixes numbers and strings");
      v.kind = RibValue::Kind::kStringArray;
      have_kind = true;
      std::string s;
      if (!read_string(s)) return false;
      v.strings.push_back(std::move(s));
    } else if (is_number_start(c)) {
      if (have_kind && v.kind != RibValue::Kind::kNumberArray)
        return fail("array mixes numbers and strings");
      v.kind = RibValue::Kind::kNumberArray;
      have_kind = true;
      double d = 0;
      std::string t;
      if (!read_number(d, t)) return false;
      v.numbers.push_back(d);
      v.numbers_text.push_back(std::move(t));
    } else {
      return fail(std::string("unexpected '") + c + "' in an array");
    }
  }
}

bool RibReader::read(const RequestFn& on_request, const CommentFn& on_comment) {
  if (!inflate()) return false;
  RibRequest req;
  bool have = false;
  // Comments are delivered after the request before them is complete, so
  // that a copy keeps them in place.
  std::vector<RibComment> comments;
  auto flush = [&]() -> bool {
    if (have) {
      have = false;
      if (!on_request(req)) {
        if (error_.empty())
          error_ = name_ + ":" + std::to_string(req.line) + ": stopped at " + req.name;
        return false;
      }
    }
    if (on_comment)
      for (const RibComment& c : comments) on_comment(c);
    comments.clear();
    return true;
  };
  while (true) {
    skip_space_and_comments(&comments);
    if (pos_ >= text_.size()) break;
    const char c = text_[pos_];
    if (is_binary(c)) {
      Token t;
      RibValue v;
      if (!read_binary(t, v)) return false;
      switch (t.kind) {
        case Token::Kind::kNone: break;
        case Token::Kind::kRequest:
          if (!flush()) return false;
          req = RibRequest{};
          req.name = std::move(t.text);
          req.line = line_;
          req.offset = t.offset;
          request_bytes_ = 0;
          have = true;
          break;
        default:
          if (!have) return fail_at(t.offset, "expected a request, found a value");
          if (t.kind == Token::Kind::kNumber) {
            v.kind = RibValue::Kind::kNumber;
            v.number = t.number;
            v.text = std::move(t.text);
          } else if (t.kind == Token::Kind::kString) {
            v.kind = RibValue::Kind::kString;
            v.text = std::move(t.text);
          }
          req.args.push_back(std::move(v));
      }
      continue;
    }
    if (c >= 0 && c < 32 && !is_space(c))
      return fail("unexpected byte " + octal(static_cast<unsigned char>(c)));
    if (is_name_start(c)) {
      if (!flush()) return false;
      const std::size_t start = pos_;
      while (pos_ < text_.size() && is_name_char(text_[pos_])) ++pos_;
      req = RibRequest{};
      req.name.assign(text_.substr(start, pos_ - start));
      req.line = line_;
      req.offset = start;
      request_bytes_ = 0;
      have = true;
      continue;
    }
    if (!have) return fail(std::string("expected a request name, found '") + c + "'");
    RibValue v;
    if (c == '"') {
      v.kind = RibValue::Kind::kString;
      if (!read_string(v.text)) return false;
    } else if (c == '[') {
      if (!read_array(v)) return false;
    } else if (is_number_start(c)) {
      v.kind = RibValue::Kind::kNumber;
      if (!read_number(v.number, v.text)) return false;
    } else {
      return fail(std::string("unexpected '") + c + "'");
    }
    req.args.push_back(std::move(v));
  }
  return flush();
}

std::string expand_searchpath(const std::string& value, const std::string& def,
                              const std::string& previous) {
  std::string out;
  std::size_t start = 0;
  while (start <= value.size()) {
    std::size_t end = value.find(':', start);
    if (end == std::string::npos) end = value.size();
    const std::string item = value.substr(start, end - start);
    const std::string piece = item == "@" ? def : item == "&" ? previous : item;
    if (!piece.empty()) {
      if (!out.empty()) out.push_back(':');
      out += piece;
    }
    start = end + 1;
  }
  return out;
}

std::string find_archive(const std::string& name, const std::string& searchpath,
                         const std::string& including) {
  auto is_file = [](const std::string& path) {
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
  };
  if (name.empty()) return {};
  if (name[0] == '/') return is_file(name) ? name : std::string();
  const std::size_t slash = including.rfind('/');
  std::string dirs = searchpath;
  if (!dirs.empty()) dirs.push_back(':');
  dirs += ".:" + (slash == std::string::npos ? std::string(".") : including.substr(0, slash));
  std::size_t start = 0;
  while (start <= dirs.size()) {
    std::size_t end = dirs.find(':', start);
    if (end == std::string::npos) end = dirs.size();
    const std::string dir = dirs.substr(start, end - start);
    if (!dir.empty() && is_file(dir + "/" + name)) return dir + "/" + name;
    start = end + 1;
  }
  return {};
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
