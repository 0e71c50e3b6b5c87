// Whole-file input, and output written so that nothing half-written is ever
// left under a final name: the data goes to a temporary file in the same
// folder, is flushed to disk, and is renamed into place.
#pragma once

#include "feathers/core/version.h"

#include <cstddef>
#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Bytes read_file() reads at most (FEATHERS_MAX_INPUT_BYTES raises it; see
/// input_limits.h).
inline constexpr std::size_t kMaxInputBytes = std::size_t(1) << 30;

/// Reads a whole regular file into text. False, with the reason in *why when
/// given, when it cannot be opened or read, is not a regular file (a
/// directory, a device such as /dev/zero, a pipe: nothing that could be read
/// forever) or is larger than kMaxInputBytes (or FEATHERS_MAX_INPUT_BYTES).
bool read_file(const std::string& path, std::string& text, std::string* why = nullptr);

/// Writes data to path atomically. False, with error naming the file, when
/// any step fails; the temporary file is then removed.
bool write_file_atomically(const std::string& path, std::string_view data, std::string& error);

/// How the RIB files ribgen writes are compressed. Either way a file keeps
/// its ".rib" name: renderers, and RibReader, tell a gzip stream by its
/// magic bytes.
enum class RibCompression { kNone, kGzip };

/// "none" or "gzip".
const char* rib_compression_name(RibCompression compression);

/// Appends to out the gzip stream (RFC 1952) of data, at zlib's default
/// level. Deterministic: the header names no file and no time.
void gzip_compress(std::string_view data, std::string& out);

/// Writes a RIB file atomically (write_file_atomically), gzip-compressed
/// when asked; bytes is what the file holds. False with error as there.
bool write_rib_file(const std::string& path, std::string_view rib, RibCompression compression,
                    std::size_t& bytes, std::string& error);

FEATHERS_NAMESPACE_END
}  // namespace feathers
