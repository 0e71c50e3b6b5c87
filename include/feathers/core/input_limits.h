// Limits on what ribgen's inputs may ask for, each with a default that a
// user can raise through an environment variable (docs/robustness.md lists
// them). An input over a limit is refused with InputError before anything
// is allocated for it.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#include "feathers/core/input_error.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Vertices one OBJ face may have (FEATHERS_MAX_FACE_VERTICES).
inline constexpr std::size_t kMaxFaceVertices = std::size_t(1) << 20;
/// Bytes a groom file may have (FEATHERS_MAX_GROOM_BYTES).
inline constexpr std::size_t kMaxGroomBytes = std::size_t(64) << 20;
/// Bytes one feather-runprogram request line may have, its newline not
/// counted (FEATHERS_MAX_REQUEST_BYTES): well above the largest payload ribgen
/// writes for one procedural call.
inline constexpr std::size_t kMaxRequestBytes = std::size_t(256) << 20;

/// Bytes a RIB stream may decode to (FEATHERS_MAX_RIB_BYTES): a gzip stream
/// inflated, the strings of one binary request, the strings a binary stream
/// defines (rib_reader.h).
inline constexpr std::size_t kMaxRibBytes = std::size_t(1) << 30;

/// The limit in the environment variable `name` (a positive decimal
/// integer), or `fallback` when it is unset or empty. Throws InputError
/// naming the variable when it is set to anything else.
inline std::size_t limit_from_env(const char* name, std::size_t fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  const char* e = v + std::strlen(v);
  unsigned long long n = 0;
  const auto r = std::from_chars(v, e, n);
  if (r.ec != std::errc() || r.ptr != e || n == 0)
    throw InputError(std::string(name) + "=" + v + ": expected a positive integer");
  return std::size_t(n);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
