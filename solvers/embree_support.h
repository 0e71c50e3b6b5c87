// The one Embree device of the process, and Embree's errors as exceptions.
// Private to feathers_solvers.
#pragma once

#include "feathers/core/version.h"

#include <embree3/rtcore.h>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace embree {

/// The process's device, created on first use (thread-safe) and kept for the
/// life of the process, so that no scene outlives it. Throws
/// std::runtime_error when Embree cannot create it.
RTCDevice device();

/// Clears the calling thread's pending error message.
void clear_error();

/// Throws std::runtime_error "<who>: Embree <what>: <message>" when the
/// device holds an error for the calling thread.
void check(RTCDevice device, const char* who, const char* what);

}  // namespace embree
FEATHERS_NAMESPACE_END
}  // namespace feathers
