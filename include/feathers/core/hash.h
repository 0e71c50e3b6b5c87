// The project's one seeded random stream and one hash, identical on every
// platform and standard library: SplitMix64 (Steele, Lea and Flood, "Fast
// splittable pseudorandom number generators", OOPSLA 2014) and FNV-1a 64.
//
// Header-only, no dependency: every layer may use it.
#pragma once

#include "feathers/core/version.h"

#include <cstddef>
#include <cstdint>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// SplitMix64's increment (the golden ratio in 64 bits).
inline constexpr std::uint64_t kSplitMixGamma = 0x9E3779B97F4A7C15ull;

/// SplitMix64 from state x: its finaliser applied to x + kSplitMixGamma. A
/// good 64-bit mix of x on its own (seeds from ids), and the stream's next
/// number when x is the state before the step.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x += kSplitMixGamma;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// The next number of the SplitMix64 stream whose state is `state`.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  const std::uint64_t x = state;
  state += kSplitMixGamma;
  return mix64(x);
}

/// Uniform in [0, 1), from the top 53 bits of a 64-bit number.
constexpr double unit_interval(std::uint64_t bits) { return double(bits >> 11) * 0x1.0p-53; }

/// FNV-1a 64 over `size` bytes, continuing from `hash` (the offset basis to
/// start).
inline constexpr std::uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ull;
inline std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t hash = kFnvOffsetBasis) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ p[i]) * 0x100000001b3ull;
  return hash;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
