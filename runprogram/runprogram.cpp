#include "feathers/runprogram/runprogram.h"

#include "feathers/ri/ri_stub.h"

#include <charconv>
#include <cstring>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

bool parse_runprogram_request(std::string_view line, RunProgramRequest& out, std::string& why) {
  const std::size_t space = line.find(' ');
  if (space == std::string_view::npos) {
    why = "expected \"detail data\" (a number, a space, the payload), found no space";
    return false;
  }
  const char* first = line.data();
  const char* last = first + space;
  float detail = 0.0f;
  const auto r = std::from_chars(first, last, detail);
  if (space == 0 || r.ec != std::errc() || r.ptr != last) {
    why = "the detail \"" + std::string(line.substr(0, std::min<std::size_t>(space, 40))) +
          "\" is not a decimal number";
    return false;
  }
  if (space + 1 == line.size()) {
    why = "no payload after the detail";
    return false;
  }
  out.detail = detail;
  out.data = line.substr(space + 1);
  return true;
}

bool runprogram_reply(std::string_view payload, RtFloat detail, std::string& rib,
                      const ProceduralReport& report) {
  rib.clear();
  const auto data = prepare_procedural(payload, report);
  if (!data) return false;
  ri::RibTarget target(rib);
  {
    ri::TargetScope scope(target);
    emit_procedural(*data, detail);
  }
  target.writer().finish();
  for (const std::string& e : target.errors()) report("warning: bad Ri call: " + e);
  return true;
}

namespace {

/// Reads lines of at most max_line bytes through a fixed buffer.
class LineReader {
 public:
  LineReader(std::FILE* in, std::size_t max_line) : in_(in), max_(max_line), buf_(1 << 16) {}

  enum class Got { kLine, kTooLong, kEnd };

  /// The next line into line, without its '\n'. kTooLong: the line was
  /// skipped to its end; `length` tells how long it was, at least.
  Got next(std::string& line, std::size_t& length) {
    line.clear();
    length = 0;
    bool too_long = false, any = false;
    for (;;) {
      if (pos_ == end_) {
        end_ = std::fread(buf_.data(), 1, buf_.size(), in_);
        pos_ = 0;
        if (end_ == 0) {
          if (!any) return Got::kEnd;
          return too_long ? Got::kTooLong : Got::kLine;
        }
      }
      any = true;
      const char* start = buf_.data() + pos_;
      const auto* nl = static_cast<const char*>(std::memchr(start, '\n', end_ - pos_));
      const std::size_t n = nl ? std::size_t(nl - start) : end_ - pos_;
      length += n;
      if (!too_long && line.size() + n > max_) {
        too_long = true;
        line.clear();
        line.shrink_to_fit();
      }
      if (!too_long) line.append(start, n);
      pos_ += n + (nl ? 1 : 0);
      if (nl) return too_long ? Got::kTooLong : Got::kLine;
    }
  }

 private:
  std::FILE* in_;
  std::size_t max_;
  std::vector<char> buf_;
  std::size_t pos_ = 0, end_ = 0;
};

}  // namespace

bool serve_runprogram(std::FILE* in, std::FILE* out, std::size_t max_line,
                      const ProceduralReport& report, RunProgramStats& stats) {
  LineReader reader(in, max_line);
  std::string line, rib;
  std::size_t length = 0;
  for (;;) {
    const LineReader::Got got = reader.next(line, length);
    if (got == LineReader::Got::kEnd) return true;
    const std::string where = "request " + std::to_string(stats.requests + 1) + ": ";
    const ProceduralReport here = [&](const std::string& what) {
      // "error: ..." becomes "error: request N: ...".
      const std::size_t colon = what.find(": ");
      report(colon == std::string::npos ? where + what
                                        : what.substr(0, colon + 2) + where + what.substr(colon + 2));
    };
    rib.clear();
    bool ok = false;
    if (got == LineReader::Got::kTooLong) {
      here("error: longer than " + std::to_string(max_line) +
           " bytes (FEATHERS_MAX_REQUEST_BYTES raises it), nothing rendered for it");
    } else {
      RunProgramRequest request;
      std::string why;
      if (!parse_runprogram_request(line, request, why))
        here("error: " + why + ", nothing rendered for it");
      else
        ok = runprogram_reply(request.data, request.detail, rib, here);
    }
    ++stats.requests;
    if (!ok) ++stats.refused;
    rib.push_back(kRunProgramEnd);
    if (std::fwrite(rib.data(), 1, rib.size(), out) != rib.size() || std::fflush(out) != 0)
      return false;
  }
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
