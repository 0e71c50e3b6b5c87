// The project's one RIB writer.
//
// Everything that writes RIB goes through it: ribgen's frames, the stub Ri
// layer's capture, the bake of procedurals into flat RIB. It writes either
// encoding of RISpec 3.2, appendix C:
//
// - ASCII: requests one per line, nested blocks indented by two spaces,
//   strings quoted and escaped, floats shortest-round-trip (std::to_chars).
// - Binary: each request name defined once (0314 code name) and then sent
//   as 0246 code; floats as 0244 and float arrays as 0310+l, big-endian IEEE
//   single precision; integers as 0200+w in the fewest bytes; strings by
//   length (0220+w up to 15 bytes, else 0240+l), and a string met a second
//   time defined as a token (0315+w) and sent as 0317+w from then on. Arrays
//   of integers and strings, which the encoding has no token for, are the
//   ASCII brackets around encoded values, as the encoding allows. The header
//   and comments stay ASCII lines. Decoded, a binary stream gives the same
//   requests and the same values, bit for bit, as the ASCII one.
//
// Either way the output is deterministic byte for byte and independent of
// the locale.
#pragma once

#include "feathers/core/version.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Appends s to out as a RIB string literal: in double quotes, with quote,
/// backslash, newline, return and tab escaped, and every other byte outside
/// printable ASCII as a three-digit octal escape.
void append_rib_string(std::string& out, std::string_view s);

/// The encoding a RibWriter writes.
enum class RibFormat { kAscii, kBinary };

/// "ascii" or "binary".
const char* rib_format_name(RibFormat format);

class RibWriter {
 public:
  /// Writes into out (appending). The writer does not own it.
  explicit RibWriter(std::string& out, RibFormat format = RibFormat::kAscii)
      : out_(out), format_(format) {}
  ~RibWriter() { finish(); }
  RibWriter(const RibWriter&) = delete;
  RibWriter& operator=(const RibWriter&) = delete;

  /// "##RenderMan RIB" and "version 3.04": the structural header of a file
  /// (ASCII lines in either format).
  RibWriter& header();
  /// A "# text" line (newlines in text become separate comment lines), in
  /// either format; not indented in binary.
  RibWriter& comment(std::string_view text);

  /// Starts a request (in ASCII on a new line). Requests whose names end in
  /// "Begin" indent what follows; those ending in "End" undo it.
  RibWriter& request(std::string_view name);

  RibWriter& str(std::string_view s);
  RibWriter& num(float v);
  RibWriter& num(int v);
  RibWriter& floats(const float* v, std::size_t n);  ///< [v0 v1 ...]
  RibWriter& ints(const int* v, std::size_t n);      ///< [i0 i1 ...]
  RibWriter& strings(const char* const* v, std::size_t n);  ///< ["a" "b"]
  /// Raw text, for already-formatted ASCII arguments; a leading space is
  /// added (and in binary a trailing one, so that what follows is apart).
  RibWriter& raw(std::string_view text);

  /// Appends RIB that another writer of the same format wrote (whole
  /// requests): in ASCII each line indented to the current depth; in binary
  /// as it is, after which this writer defines its requests and strings
  /// anew, since the spliced stream may have bound their codes otherwise.
  RibWriter& splice(std::string_view rib);
  /// Appends RIB text from elsewhere (a file, in either encoding) as it is,
  /// with a newline after it when it lacks one; a binary writer then
  /// defines its requests and strings anew, as after splice().
  RibWriter& verbatim(std::string_view rib);

  /// Ends the current line (ASCII). Called by the destructor too.
  void finish();

  int depth() const { return depth_; }
  RibFormat format() const { return format_; }

 private:
  void sep();
  void forget_definitions();
  // Binary encoding.
  void put_request(std::string_view name);
  void put_string(std::string_view s);   ///< defined-string aware
  void put_plain_string(std::string_view s);
  void put_int(std::int64_t v);
  void put_float(float v);
  void put_length(unsigned token, std::size_t n);  ///< token+l, then n in l+1 bytes

  std::string& out_;
  RibFormat format_;
  int depth_ = 0;
  bool open_ = false;  ///< a request line has been started and not ended
  // Binary: request codes and string tokens defined so far, and the strings
  // met once (candidates for a token when they come again).
  std::unordered_map<std::string, unsigned> requests_;
  std::unordered_map<std::string, unsigned> strings_;
  std::unordered_set<std::string> seen_;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
