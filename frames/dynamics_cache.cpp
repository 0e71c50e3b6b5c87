#include "feathers/frames/dynamics_cache.h"

#include "feathers/core/input_error.h"
#include "feathers/io/output_file.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

void save_dynamics(const RachisDynamics& state, const std::string& path) {
  std::string error;
  if (!write_file_atomically(path, state.serialize(), error)) throw InputError(error);
}

RachisDynamics load_dynamics(const std::string& path) {
  std::string data, why;
  if (!read_file(path, data, &why))
    throw InputError(path + ": rachis dynamics cache: cannot open: " + why);
  return RachisDynamics::deserialize(data, path);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
