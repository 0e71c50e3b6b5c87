#include "feathers/io/frame_range.h"

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

[[noreturn]] void bad(const std::string& text, const std::string& what) {
  throw InputError("frame range '" + text + "': " + what);
}

/// Reads an integer (with an optional leading '-') at s[pos], advancing pos.
bool read_int(const std::string& s, std::size_t& pos, long long& v) {
  const char* b = s.data() + pos;
  const char* e = s.data() + s.size();
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc()) return false;
  pos += std::size_t(r.ptr - b);
  return true;
}

}  // namespace

std::vector<int> parse_frame_range(const std::string& text, std::size_t limit) {
  std::vector<int> frames;
  std::string s;
  for (char c : text)
    if (c != ' ' && c != '\t') s.push_back(c);
  if (s.empty()) bad(text, "empty");
  std::size_t pos = 0;
  while (true) {
    long long first = 0, last = 0, step = 1;
    if (!read_int(s, pos, first)) bad(text, "expected a frame number at character " + std::to_string(pos + 1));
    last = first;
    if (pos < s.size() && s[pos] == '-') {
      ++pos;
      if (!read_int(s, pos, last)) bad(text, "expected the last frame after '-'");
      if (pos < s.size() && (s[pos] == 'x' || s[pos] == ':')) {
        ++pos;
        if (!read_int(s, pos, step)) bad(text, "expected a step after 'x'");
        if (step < 1) bad(text, "the step must be at least 1");
      }
      if (last < first) bad(text, std::to_string(last) + " comes before " + std::to_string(first));
    }
    const long long lo = -1000000000LL, hi = 1000000000LL;
    if (first < lo || last > hi) bad(text, "frame numbers must be within +-1000000000");
    if ((last - first) / step + 1 + (long long)frames.size() > (long long)limit)
      bad(text, "more than " + std::to_string(limit) + " frames");
    for (long long f = first; f <= last; f += step) frames.push_back(int(f));
    if (pos == s.size()) break;
    if (s[pos] != ',') bad(text, std::string("unexpected '") + s[pos] + "'");
    ++pos;
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::string frame_digits(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d", frame);
  return buf;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
