// The rachis dynamics' state cache: one file per simulated frame, written
// by the simulation pass and read by the frames that follow it.
#pragma once

#include "feathers/solvers/dynamics.h"

#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Writes the state (RachisDynamics::serialize) to path atomically
/// (write_file_atomically). Throws InputError naming the file when writing
/// fails.
void save_dynamics(const RachisDynamics& state, const std::string& path);

/// Reads a state save_dynamics() wrote. Throws InputError naming the file
/// and what is wrong: unreadable ("cannot open: " and why, a folder or an
/// oversize file included: read_file), or any fault
/// RachisDynamics::deserialize finds.
RachisDynamics load_dynamics(const std::string& path);

FEATHERS_NAMESPACE_END
}  // namespace feathers
