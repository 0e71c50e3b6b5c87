// The error ribgen's readers throw for bad input: the message names the
// file, the frame, the element or the key, and what was expected.
#pragma once

#include "feathers/core/version.h"

#include <stdexcept>
#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

FEATHERS_NAMESPACE_END
}  // namespace feathers
