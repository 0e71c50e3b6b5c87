#include "feathers/rib_writer.h"

#include "feathers/numbers.h"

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
    out_.append(std::size_t(depth_) * 2, ' ');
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
  out_.append(std::size_t(depth_) * 2, ' ');
  out_ += name;
  if (ends_with(name, "Begin")) ++depth_;
  open_ = true;
  return *this;
}

void RibWriter::sep() { out_.push_back(' '); }

RibWriter& RibWriter::str(std::string_view s) {
  sep();
  append_rib_string(out_, s);
  return *this;
}

RibWriter& RibWriter::num(float v) {
  sep();
  append_float(out_, v);
  return *this;
}

RibWriter& RibWriter::num(int v) {
  sep();
  append_int(out_, v);
  return *this;
}

RibWriter& RibWriter::floats(const float* v, std::size_t n) {
  out_ += " [";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out_.push_back(' ');
    append_float(out_, v[i]);
  }
  out_.push_back(']');
  return *this;
}

RibWriter& RibWriter::ints(const int* v, std::size_t n) {
  out_ += " [";
  for (std::size_t i = 0; i < n; ++i) {
    if (i) out_.push_back(' ');
    append_int(out_, v[i]);
  }
  out_.push_back(']');
  return *this;
}

RibWriter& RibWriter::strings(const char* const* v, std::size_t n) {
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
