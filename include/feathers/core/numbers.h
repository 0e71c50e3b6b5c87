// Locale-independent, shortest round-trip number formatting.
#pragma once

#include "feathers/core/version.h"

#include <charconv>
#include <cstdint>
#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Appends the shortest decimal form of v that reads back as exactly v
/// (std::to_chars). Never locale-dependent. Non-finite values are the
/// caller's responsibility: RIB and payloads have no spelling for them.
inline void append_float(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, std::size_t(r.ptr - buf));
}

inline void append_int(std::string& out, std::int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, std::size_t(r.ptr - buf));
}

inline void append_uint(std::string& out, std::uint64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, std::size_t(r.ptr - buf));
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
