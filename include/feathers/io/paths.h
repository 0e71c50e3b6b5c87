// Where the running program is.
#pragma once

#include "feathers/core/version.h"

#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// The folder of the running executable (from /proc/self/exe), or "." when
/// it cannot be read.
std::string executable_folder();

FEATHERS_NAMESPACE_END
}  // namespace feathers
