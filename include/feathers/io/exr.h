// Writing OpenEXR images: RGBA pixels encoded in memory, and written to a
// file atomically (write_file_atomically: nothing half-written is ever left
// under the final name).
//
// The file: one scanline part, channels R, G, B and A as half floats,
// ZIP-compressed (16 lines a block), the data window the display window
// (0, 0) to (width - 1, height - 1), pixel aspect ratio 1, lines in
// increasing y. The same pixels give the same bytes, whatever the thread
// count of OpenEXR. Every function is thread-safe for distinct outputs.
#pragma once

#include "feathers/core/version.h"

#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Encodes width x height pixels as the OpenEXR file above, into out.
/// rgba holds 4 floats a pixel (red, green, blue, alpha), row by row, row 0
/// on top; they are stored as given (their colour space and whether alpha
/// is premultiplied are the caller's), rounded to half (beyond its range:
/// infinities). False, with error ("cannot encode OpenEXR: what"), when
/// OpenEXR refuses them (a size below 1 by 1).
bool encode_rgba_exr(const float* rgba, int width, int height, std::string& out,
                     std::string& error);

/// Encodes the pixels (encode_rgba_exr) and writes them to path atomically.
/// False, with error starting "path: ", when either step fails; nothing is
/// then left under path, nor any temporary file.
bool write_rgba_exr(const std::string& path, const float* rgba, int width, int height,
                    std::string& error);

FEATHERS_NAMESPACE_END
}  // namespace feathers
