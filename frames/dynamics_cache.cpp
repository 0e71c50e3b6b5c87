#include "feathers/frames/dynamics_cache.h"

#include "feathers/core/input_error.h"
#include "feathers/io/output_file.h"

#include <fstream>
#include <iterator>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

void save_dynamics(const RachisDynamics& state, const std::string& path) {
  std::string error;
  if (!write_file_atomically(path, state.serialize(), error)) throw InputError(error);
}

RachisDynamics load_dynamics(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": rachis dynamics cache: cannot open");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path + ": rachis dynamics cache: read error");
  return RachisDynamics::deserialize(data, path);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
