#include "feathers/core/rib_writer.h"

#include "feathers/core/numbers.h"

#include <cstring>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {
bool plain(unsigned char c) { return c >= 32 && c < 127 && c != '"' && c != '\\'; }
}  // namespace

void append_rib_string(std::string& out, std::string_view s) {
  out.push_back('"');
  std::size_t i = 0;
  while (i < s.size()) {
    // Runs that need no escape (all of a payload) are copied whole.
    std::size_t j = i;
    while (j < s.size() && plain(static_cast<unsigned char>(s[j]))) ++j;
    out.append(s.data() + i, j - i);
    if (j == s.size()) break;
    const char ch = s[j];
    i = j + 1;
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:  // any other byte outside printable ASCII
        out.push_back('\\');
        out.push_back(char('0' + ((c >> 6) & 7)));
        out.push_back(char('0' + ((c >> 3) & 7)));
        out.push_back(char('0' + (c & 7)));
    }
  }
  out.push_back('"');
}

namespace {
bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}
}  // namespace

const char* rib_format_name(RibFormat format) {
  return format == RibFormat::kBinary ? "binary" : "ascii";
}

namespace {
// The binary encoding's tokens (RISpec 3.2, appendix C).
constexpr unsigned kInt = 0200;          // + w: w+1 bytes, signed, MSB first
constexpr unsigned kShortString = 0220;  // + length (0..15)
constexpr unsigned kLongString = 0240;   // + l: l+1 bytes of length
constexpr unsigned kFloat = 0244;
constexpr unsigned kRequest = 0246;      // code
constexpr unsigned kFloatArray = 0310;   // + l: l+1 bytes of count
constexpr unsigned kDefineRequest = 0314;  // code, string
constexpr unsigned kDefineString = 0315;   // + w: token of w+1 bytes, string
constexpr unsigned kStringRef = 0317;      // + w: token of w+1 bytes
/// Strings longer than this are never given a token (payloads, paths).
constexpr std::size_t kMaxTokenString = 256;
/// Strings remembered as met once, at most.
constexpr std::size_t kMaxSeen = std::size_t(1) << 16;
constexpr std::size_t kMaxTokens = std::size_t(1) << 16;
constexpr std::size_t kMaxRequestCodes = 256;

void put_be(std::string& out, std::uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out.push_back(char((v >> (8 * i)) & 0xff));
}
int bytes_for(std::uint64_t n) {
  int b = 1;
  while (b < 4 && (n >> (8 * b)) != 0) ++b;
  return b;
}
}  // namespace

void RibWriter::put_length(unsigned token, std::size_t n) {
  const int b = bytes_for(n);
  out_.push_back(char(token + unsigned(b - 1)));
  put_be(out_, n, b);
}

void RibWriter::put_plain_string(std::string_view s) {
  if (s.size() < 16)
    out_.push_back(char(kShortString + s.size()));
  else
    put_length(kLongString, s.size());
  out_ += s;
}

void RibWriter::put_string(std::string_view s) {
  if (s.size() > kMaxTokenString) return put_plain_string(s);
  std::string key(s);
  auto put_ref = [&](unsigned token) {
    const int w = token < 256 ? 1 : 2;
    out_.push_back(char(kStringRef + unsigned(w - 1)));
    put_be(out_, token, w);
  };
  if (const auto it = strings_.find(key); it != strings_.end()) return put_ref(it->second);
  if (seen_.count(key) && strings_.size() < kMaxTokens) {
    const auto token = unsigned(strings_.size());
    const int w = token < 256 ? 1 : 2;
    out_.push_back(char(kDefineString + unsigned(w - 1)));
    put_be(out_, token, w);
    put_plain_string(s);
    strings_.emplace(std::move(key), token);
    return put_ref(token);
  }
  if (seen_.size() < kMaxSeen) seen_.insert(std::move(key));
  put_plain_string(s);
}

void RibWriter::put_int(std::int64_t v) {
  int b = 4;
  if (v >= -128 && v < 128)
    b = 1;
  else if (v >= -32768 && v < 32768)
    b = 2;
  else if (v >= -(1 << 23) && v < (1 << 23))
    b = 3;
  out_.push_back(char(kInt + unsigned(b - 1)));
  put_be(out_, std::uint64_t(v), b);
}

void RibWriter::put_float(float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_be(out_, bits, 4);
}

void RibWriter::forget_definitions() {
  requests_.clear();
  strings_.clear();
}

RibWriter& RibWriter::header() {
  finish();
  out_ += "##RenderMan RIB\nversion 3.04\n";
  return *this;
}

RibWriter& RibWriter::comment(std::string_view text) {
  finish();
  std::size_t start = 0;
  while (true) {
    const std::size_t nl = text.find('\n', start);
    if (format_ == RibFormat::kAscii) out_.append(std::size_t(depth_) * 2, ' ');
    out_ += "# ";
    out_ += text.substr(start, nl == std::string_view::npos ? text.npos : nl - start);
    out_.push_back('\n');
    if (nl == std::string_view::npos) break;
    start = nl + 1;
  }
  return *this;
}

RibWriter& RibWriter::request(std::string_view name) {
  finish();
  if (ends_with(name, "End") && depth_ > 0) --depth_;
  if (format_ == RibFormat::kAscii) {
    out_.append(std::size_t(depth_) * 2, ' ');
    out_ += name;
    open_ = true;
  } else {
    put_request(name);
  }
  if (ends_with(name, "Begin")) ++depth_;
  return *this;
}

void RibWriter::put_request(std::string_view name) {
  std::string key(name);
  auto it = requests_.find(key);
  if (it == requests_.end()) {
    if (requests_.size() >= kMaxRequestCodes) {  // codes used up: the name as text
      out_ += name;
      out_.push_back('\n');
      return;
    }
    const auto code = unsigned(requests_.size());
    out_.push_back(char(kDefineRequest));
    out_.push_back(char(code));
    put_plain_string(name);
    it = requests_.emplace(std::move(key), code).first;
  }
  out_.push_back(char(kRequest));
  out_.push_back(char(it->second));
}

void RibWriter::sep() { out_.push_back(' '); }

RibWriter& RibWriter::str(std::string_view s) {
  if (format_ == RibFormat::kBinary) {
    put_string(s);
    return *this;
  }
  sep();
  append_rib_string(out_, s);
  return *this;
}

RibWriter& RibWriter::num(float v) {
  if (format_ == RibFormat::kBinary) {
    out_.push_back(char(kFloat));
    put_float(v);
    return *this;
  }
  sep();
  append_float(out_, v);
  return *this;
}

RibWriter& RibWriter::num(int v) {
  if (format_ == RibFormat::kBinary) {
    put_int(v);
    return *this;
  }
  sep();
  append_int(out_, v);
  return *this;
}

RibWriter& RibWriter::floats(const float* v, std::size_t n) {
  if (format_ == RibFormat::kBinary) {
    put_length(kFloatArray, n);
    for (std::size_t i = 0; i < n; ++i) put_float(v[i]);
    return *this;
  }
  out_ += " [";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out_.push_back(' ');
    append_float(out_, v[i]);
  }
  out_.push_back(']');
  return *this;
}

RibWriter& RibWriter::ints(const int* v, std::size_t n) {
  if (format_ == RibFormat::kBinary) {
    out_.push_back('[');
    for (std::size_t i = 0; i < n; ++i) put_int(v[i]);
    out_.push_back(']');
    return *this;
  }
  out_ += " [";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out_.push_back(' ');
    append_int(out_, v[i]);
  }
  out_.push_back(']');
  return *this;
}

RibWriter& RibWriter::strings(const char* const* v, std::size_t n) {
  if (format_ == RibFormat::kBinary) {
    out_.push_back('[');
    for (std::size_t i = 0; i < n; ++i) put_string(v[i] ? std::string_view(v[i]) : std::string_view());
    out_.push_back(']');
    return *this;
  }
  out_ += " [";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out_.push_back(' ');
    append_rib_string(out_, v[i] ? std::string_view(v[i]) : std::string_view());
  }
  out_.push_back(']');
  return *this;
}

RibWriter& RibWriter::raw(std::string_view text) {
  sep();
  out_ += text;
  if (format_ == RibFormat::kBinary) sep();
  return *this;
}

RibWriter& RibWriter::splice(std::string_view rib) {
  finish();
  if (format_ == RibFormat::kBinary) {
    out_ += rib;
    forget_definitions();
    return *this;
  }
  // Line by line, as std::getline splits them: a last line without its
  // newline gets one.
  const std::size_t indent = std::size_t(depth_) * 2;
  std::size_t start = 0;
  while (start < rib.size()) {
    std::size_t nl = rib.find('\n', start);
    if (nl == std::string_view::npos) nl = rib.size();
    out_.append(indent, ' ');
    out_.append(rib.data() + start, nl - start);
    out_.push_back('\n');
    start = nl + 1;
  }
  return *this;
}

RibWriter& RibWriter::verbatim(std::string_view rib) {
  finish();
  out_ += rib;
  if (!rib.empty() && rib.back() != '\n') out_.push_back('\n');
  if (format_ == RibFormat::kBinary) forget_definitions();
  return *this;
}

void RibWriter::finish() {
  if (open_) {
    out_.push_back('\n');
    open_ = false;
  }
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
