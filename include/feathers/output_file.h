// Whole-file input, and output written so that nothing half-written is ever
// left under a final name: the data goes to a temporary file in the same
// folder, is flushed to disk, and is renamed into place.
#pragma once

#include "feathers/version.h"

#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Reads a whole file into text. False when it cannot be opened or read.
bool read_file(const std::string& path, std::string& text);

/// Writes data to path atomically. False, with error naming the file, when
/// any step fails; the temporary file is then removed.
bool write_file_atomically(const std::string& path, std::string_view data, std::string& error);

FEATHERS_NAMESPACE_END
}  // namespace feathers
