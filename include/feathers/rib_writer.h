// The project's one RIB writer.
//
// Everything that writes RIB goes through it: ribgen's frames, the stub Ri
// layer's capture, the bake of procedurals into flat RIB. Requests are one
// per line, nested blocks indented by two spaces, strings quoted and escaped
// per the RenderMan Interface Specification, floats shortest-round-trip
// (std::to_chars), so output is deterministic byte for byte and independent
// of the locale.
#pragma once

#include "feathers/version.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Appends s to out as a RIB string literal: in double quotes, with quote,
/// backslash, newline, return and tab escaped, and every other byte outside
/// printable ASCII as a three-digit octal escape.
void append_rib_string(std::string& out, std::string_view s);

class RibWriter {
 public:
  /// Writes into out (appending). The writer does not own it.
  explicit RibWriter(std::string& out) : out_(out) {}
  ~RibWriter() { finish(); }
  RibWriter(const RibWriter&) = delete;
  RibWriter& operator=(const RibWriter&) = delete;

  /// "##RenderMan RIB" and "version 3.04": the structural header of a file.
  RibWriter& header();
  /// A "# text" line (newlines in text become separate comment lines).
  RibWriter& comment(std::string_view text);

  /// Starts a request on a new line. Requests whose names end in "Begin"
  /// indent what follows; those ending in "End" undo it.
  RibWriter& request(std::string_view name);

  RibWriter& str(std::string_view s);
  RibWriter& num(float v);
  RibWriter& num(int v);
  RibWriter& floats(const float* v, std::size_t n);  ///< [v0 v1 ...]
  RibWriter& ints(const int* v, std::size_t n);      ///< [i0 i1 ...]
  RibWriter& strings(const char* const* v, std::size_t n);  ///< ["a" "b"]
  /// Raw text, for already-formatted arguments; a leading space is added.
  RibWriter& raw(std::string_view text);

  /// Ends the current line. Called by the destructor too.
  void finish();

  int depth() const { return depth_; }

 private:
  void sep();

  std::string& out_;
  int depth_ = 0;
  bool open_ = false;  ///< a request line has been started and not ended
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
