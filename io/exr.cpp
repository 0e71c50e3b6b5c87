#include "feathers/io/exr.h"

#include "feathers/io/output_file.h"

#include <ImfHeader.h>
#include <ImfRgbaFile.h>
#include <ImfStdIO.h>

#include <cstddef>
#include <exception>
#include <stdexcept>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

bool encode_rgba_exr(const float* rgba, int width, int height, std::string& out,
                     std::string& error) {
  try {
    if (width < 1 || height < 1)
      throw std::invalid_argument("bad size " + std::to_string(width) + " x " +
                                  std::to_string(height));
    std::vector<Imf::Rgba> px(std::size_t(width) * std::size_t(height));
    for (std::size_t i = 0; i < px.size(); ++i) {
      const float* c = &rgba[i * 4];
      px[i] = Imf::Rgba(c[0], c[1], c[2], c[3]);
    }
    Imf::StdOSStream stream;
    {
      Imf::Header header(width, height, 1.0f, Imath::V2f(0, 0), 1.0f, Imf::INCREASING_Y,
                         Imf::ZIP_COMPRESSION);
      Imf::RgbaOutputFile file(stream, header, Imf::WRITE_RGBA, 1);
      file.setFrameBuffer(px.data(), 1, std::size_t(width));
      file.writePixels(height);
    }  // the file writes its table of line offsets as it closes
    out = stream.str();
    return true;
  } catch (const std::exception& e) {
    error = std::string("cannot encode OpenEXR: ") + e.what();
    return false;
  }
}

bool write_rgba_exr(const std::string& path, const float* rgba, int width, int height,
                    std::string& error) {
  std::string data;
  if (!encode_rgba_exr(rgba, width, height, data, error)) {
    error = path + ": " + error;
    return false;
  }
  return write_file_atomically(path, data, error);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
