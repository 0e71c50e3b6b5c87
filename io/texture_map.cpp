#include "feathers/io/texture_map.h"

#include <Iex.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfPartType.h>
#include <ImfStdIO.h>
#include <ImfTileDescription.h>
#include <ImfVersion.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "feathers/core/input_limits.h"
#include "feathers/io/exr.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// The most texels a map may have (4 GiB of float RGBA).
constexpr std::int64_t kMaxTexels = std::int64_t(1) << 28;

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw InputError(path + ": " + what);
}

std::int64_t box_width(const Imath::Box2i& b) {
  return std::int64_t(b.max.x) - b.min.x + 1;
}
std::int64_t box_height(const Imath::Box2i& b) {
  return std::int64_t(b.max.y) - b.min.y + 1;
}

void check_window(const std::string& path, const Imath::Box2i& b, const char* which) {
  const std::int64_t w = box_width(b), h = box_height(b);
  if (w < 1 || h < 1) refuse(path, std::string("empty ") + which + " window");
  const std::int64_t most = std::int64_t(std::min<std::size_t>(
      limit_from_env("FEATHERS_MAX_MAP_TEXELS", std::size_t(kMaxTexels)), std::size_t(kMaxTexels)));
  if (w > most || h > most || w * h > most)
    refuse(path, std::string(which) + " window of " + std::to_string(w) + " x " +
                     std::to_string(h) + " texels is larger than the limit of " +
                     (most == kMaxTexels ? std::string("2^28") : std::to_string(most)) +
                     " texels (FEATHERS_MAX_MAP_TEXELS lowers it)");
}

/// a x b of non-negative sizes, or the largest int64 once it is past it.
std::int64_t times(std::int64_t a, std::int64_t b) {
  return b != 0 && a > INT64_MAX / b ? INT64_MAX : a * b;
}

/// Reads a NUL-terminated name as the library does: at most 256 bytes.
/// False at the end of the file.
bool read_name(std::ifstream& in, std::string& out) {
  out.clear();
  for (int n = 0; n < 256; ++n) {
    char c;
    if (!in.get(c)) return false;
    if (c == '\0') return true;
    out += c;
  }
  return true;
}

bool read_u32(std::ifstream& in, std::uint32_t& v) {
  unsigned char b[4];
  if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
  v = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
      std::uint32_t(b[3]) << 24;
  return true;
}

/// Bytes the library reads for a value of a fixed-size attribute type,
/// whatever the attribute's size field says; -1 for the other types.
int fixed_value_size(const std::string& type) {
  static const std::pair<const char*, int> kSizes[] = {
      {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
      {"compression", 1}, {"double", 8},   {"envmap", 1},
      {"float", 4},       {"int", 4},      {"keycode", 28},
      {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
      {"m44f", 64},       {"m44d", 128},   {"rational", 8},
      {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
      {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
      {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return -1;
}

/// Walks the attributes of the file's headers the way the library reads
/// them and refuses one that would make it allocate more than the file
/// holds: the library allocates an unknown or variable-size attribute's
/// claimed size (and a preview image's width x height) before reading it,
/// so that a few corrupt bytes could ask for gigabytes. Anything else wrong
/// is left to the library to report.
void check_attribute_sizes(const std::string& path, int version) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::int64_t file_size = std::int64_t(in.tellg());
  in.seekg(8);
  const bool multipart = (Imf::getFlags(version) & Imf::MULTI_PART_FILE_FLAG) != 0;
  std::string name, type;
  const auto too_big = [&](std::int64_t claimed) {
    const std::int64_t left = file_size - std::int64_t(in.tellg());
    if (claimed >= 0 && claimed <= left) return;
    refuse(path, "corrupt header: attribute '" + name + "' (" + type + ") claims " +
                     (claimed == INT64_MAX ? "over 2^63" : std::to_string(claimed)) +
                     " bytes, the file has " + std::to_string(left) + " after it");
  };
  for (;;) {  // each header takes bytes: the end of the file ends the loop
    int attributes = 0;
    for (;; ++attributes) {
      if (!read_name(in, name)) return;
      if (name.empty()) break;  // the end of this header
      std::uint32_t size = 0;
      if (!read_name(in, type) || !read_u32(in, size)) return;
      const std::int64_t claimed = std::int32_t(size);
      const int fixed = fixed_value_size(type);
      if (fixed >= 0) {
        in.seekg(fixed, std::ios::cur);
      } else if (type == "chlist") {
        // Channels until an empty name, 16 bytes each after the name.
        std::string channel;
        for (;;) {  // each name takes bytes: the end of the file ends the loop
          if (!read_name(in, channel)) return;
          if (channel.empty()) break;
          in.seekg(16, std::ios::cur);
        }
      } else if (type == "preview") {
        std::uint32_t w = 0, h = 0;
        if (!read_u32(in, w) || !read_u32(in, h)) return;
        const std::int64_t bytes = times(times(w, h), 4);  // RGBA, a byte each
        too_big(bytes);
        in.seekg(bytes, std::ios::cur);
      } else if (type == "stringvector") {
        // Strings, each its int32 length then its bytes, to the claimed size.
        too_big(claimed);
        for (std::int64_t read = 0; read < claimed;) {
          std::uint32_t length = 0;
          if (!read_u32(in, length)) return;
          too_big(std::int32_t(length));
          in.seekg(std::int32_t(length), std::ios::cur);
          read += 4 + std::int64_t(std::int32_t(length));
        }
      } else {
        too_big(claimed);  // string, floatvector, unknown types
        in.seekg(claimed, std::ios::cur);
      }
      if (!in) return;
    }
    // A multi-part file's headers end with an empty one.
    if (!multipart || attributes == 0) return;
  }
}

/// The refusal of a deep image, or of a multi-part file's deep part.
constexpr const char* kDeepData = "the image holds deep data, which a map cannot be read from";

/// The most bytes the library may hold unpacked for one block of scan lines
/// or one tile: a few times the largest block a real map has (a 16384-wide
/// RGBA float map in DWAB's blocks of 256 lines takes 64 MiB).
constexpr std::int64_t kMaxBlockBytes = std::int64_t(1) << 28;

/// Scan lines in one block of the file for each compression, as the library
/// stores them; 1 for a value it does not know (it refuses those itself).
int lines_per_block(Imf::Compression c) {
  switch (c) {
    case Imf::ZIP_COMPRESSION:
    case Imf::PXR24_COMPRESSION:
      return 16;
    case Imf::PIZ_COMPRESSION:
    case Imf::B44_COMPRESSION:
    case Imf::B44A_COMPRESSION:
    case Imf::DWAA_COMPRESSION:
      return 32;
    case Imf::DWAB_COMPRESSION:
      return 256;
    default:
      return 1;
  }
}

/// Refuses a part whose header would make the library allocate more than a
/// map can need before it reads a pixel: its windows beyond the texel limit,
/// a block of lines or a tile beyond kMaxBlockBytes unpacked (the library
/// allocates its line or tile buffers, and the compressor's, at that size,
/// and for a tiled file read by scan lines a row of tiles as wide as the
/// data window), or a table of block offsets the file is too small to hold.
void check_part(const std::string& path, const Imf::Header& header, bool multipart, bool tiled,
                std::int64_t file_size) {
  check_window(path, header.displayWindow(), "display");
  check_window(path, header.dataWindow(), "data");
  if (header.hasType() && Imf::isDeepData(header.type())) refuse(path, kDeepData);

  std::int64_t pixel_bytes = 0;  // unpacked, as the library counts them
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it)
    pixel_bytes += it.channel().type == Imf::HALF ? 2 : 4;
  const std::int64_t most = std::int64_t(std::min<std::size_t>(
      limit_from_env("FEATHERS_MAX_MAP_BLOCK_BYTES", std::size_t(kMaxBlockBytes)),
      std::size_t(kMaxBlockBytes)));
  const std::int64_t w = box_width(header.dataWindow()), h = box_height(header.dataWindow());
  const auto product = [](std::int64_t a, std::int64_t b, std::int64_t c) {
    return times(times(a, b), c);
  };
  const auto too_big = [&](const std::string& block, std::int64_t bytes) {
    if (bytes <= most) return;
    refuse(path, "corrupt header: " + block + " of " + std::to_string(pixel_bytes) +
                     "-byte pixels takes " + std::to_string(bytes) +
                     " bytes unpacked, more than the limit of " +
                     (most == kMaxBlockBytes ? std::string("2^28") : std::to_string(most)) +
                     " (FEATHERS_MAX_MAP_BLOCK_BYTES lowers it)");
  };

  std::int64_t blocks = 0;  // at least this many offsets in the file's table
  if (tiled && header.hasTileDescription()) {
    const Imf::TileDescription& tiles = header.tileDescription();
    const std::int64_t tx = tiles.xSize, ty = tiles.ySize;
    if (tx < 1 || ty < 1)
      refuse(path, "corrupt header: tiles of " + std::to_string(tx) + " x " + std::to_string(ty) +
                       " texels");
    too_big("a tile of " + std::to_string(tx) + " x " + std::to_string(ty) + " texels",
            product(tx, ty, pixel_bytes));
    too_big("a row of tiles " + std::to_string(w) + " x " + std::to_string(ty) + " texels",
            product(w, ty, 16));                         // at most RGBA float, what load() reads
    blocks = ((w + tx - 1) / tx) * ((h + ty - 1) / ty);  // the full-size level alone
  } else {
    const int lines = lines_per_block(header.compression());
    too_big("a block of " + std::to_string(lines) + " lines of " + std::to_string(w) + " texels",
            product(w, lines, pixel_bytes));
    blocks = (h + lines - 1) / lines;
  }
  if (multipart && header.hasChunkCount())
    blocks = std::max<std::int64_t>(blocks, header.chunkCount());
  if (blocks * 8 > file_size)
    refuse(path, "corrupt header: its " + std::to_string(blocks) +
                     " blocks need an offset table of " + std::to_string(blocks * 8) +
                     " bytes, the file has " + std::to_string(file_size));
}

/// Reads every header of the file before the library opens it, so that an
/// absurd size is refused before the library allocates tables and buffers
/// for it (a multi-part file's are allocated for every part).
void check_header(const std::string& path) {
  char start[8];
  std::int64_t file_size = 0;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in.read(start, sizeof start)) return;  // InputFile reports it
    in.seekg(0, std::ios::end);
    file_size = std::int64_t(in.tellg());
  }
  if (!Imf::isImfMagic(start)) return;
  const int version = int(
      std::uint32_t(std::uint8_t(start[4])) | std::uint32_t(std::uint8_t(start[5])) << 8 |
      std::uint32_t(std::uint8_t(start[6])) << 16 | std::uint32_t(std::uint8_t(start[7])) << 24);
  if (Imf::getVersion(version) != Imf::EXR_VERSION || !Imf::supportsFlags(Imf::getFlags(version)))
    return;
  const bool multipart = Imf::isMultiPart(version);
  if (!multipart && Imf::isNonImage(version)) refuse(path, kDeepData);
  check_attribute_sizes(path, version);
  Imf::StdIFStream is(path.c_str());
  is.seekg(8);
  // The library reads one header, or a multi-part file's headers up to the
  // first that reads nothing (the empty header that ends them), just so.
  for (;;) {  // each header takes bytes: the end of the file ends the loop
    Imf::Header header;
    int v = version;
    header.readFrom(is, v);
    if (header.readsNothing()) return;
    const bool tiled =
        multipart ? header.hasType() && Imf::isTiled(header.type()) : Imf::isTiled(version);
    check_part(path, header, multipart, tiled, file_size);
    if (!multipart) return;
  }
}

}  // namespace

TextureMap::TextureMap(int width, int height, std::vector<glm::vec4> texels, std::string name)
    : width_(width), height_(height), texels_(std::move(texels)), name_(std::move(name)) {
  if (width < 1 || height < 1 || std::int64_t(width) * height > kMaxTexels)
    throw std::invalid_argument("TextureMap " + name_ + ": bad size " + std::to_string(width) +
                                " x " + std::to_string(height));
  if (texels_.size() != std::size_t(width) * std::size_t(height))
    throw std::invalid_argument("TextureMap " + name_ + ": " + std::to_string(texels_.size()) +
                                " texels for " + std::to_string(width) + " x " +
                                std::to_string(height));
}

TextureMap TextureMap::load(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) refuse(path, "no such file");
  if (std::filesystem::is_directory(status)) refuse(path, "is a folder, not an OpenEXR image");

  try {
    check_header(path);
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i display = header.displayWindow();
    const Imath::Box2i data = header.dataWindow();
    check_window(path, display, "display");
    check_window(path, data, "data");

    // Which file channel feeds R, G, B and A; the rest take their fill value.
    const Imf::ChannelList& channels = header.channels();
    std::vector<std::string> names;
    for (auto it = channels.begin(); it != channels.end(); ++it) names.emplace_back(it.name());
    if (names.empty()) refuse(path, "the image has no channels");
    auto has = [&](const char* n) { return channels.findChannel(n) != nullptr; };
    std::array<std::string, 4> source;  // empty: not in the file
    if (names.size() == 1) {
      source[0] = source[1] = source[2] = names[0];
    } else if (!has("R") && !has("G") && !has("B") && has("Y")) {
      source[0] = source[1] = source[2] = "Y";
      if (has("A")) source[3] = "A";
    } else {
      const char* rgba[4] = {"R", "G", "B", "A"};
      for (int c = 0; c < 4; ++c)
        if (has(rgba[c])) source[std::size_t(c)] = rgba[c];
    }
    if (source[0].empty() && source[1].empty() && source[2].empty() && source[3].empty())
      refuse(path, "no R, G, B, A or Y channel");
    std::vector<std::string> read;  // distinct channels to read
    std::array<int, 4> slot{-1, -1, -1, -1};
    for (std::size_t c = 0; c < 4; ++c) {
      if (source[c].empty()) continue;
      auto it = std::find(read.begin(), read.end(), source[c]);
      if (it == read.end()) it = read.insert(read.end(), source[c]);
      slot[c] = int(it - read.begin());
      const Imf::Channel* ch = channels.findChannel(source[c]);
      if (ch->xSampling != 1 || ch->ySampling != 1)
        refuse(path, "channel " + source[c] + " is subsampled, which maps do not support");
    }

    // Texels outside the data window are black: zero in the channels the
    // file has, the fill value (alpha 1) in those it lacks.
    const glm::vec4 fill(0.0f, 0.0f, 0.0f, slot[3] < 0 ? 1.0f : 0.0f);
    const int width = int(box_width(display)), height = int(box_height(display));
    std::vector<glm::vec4> texels(std::size_t(width) * std::size_t(height), fill);

    const int y_lo = std::max(data.min.y, display.min.y);
    const int y_hi = std::min(data.max.y, display.max.y);
    const int x_lo = std::max(data.min.x, display.min.x);
    const int x_hi = std::min(data.max.x, display.max.x);
    if (y_lo <= y_hi && x_lo <= x_hi) {
      const std::int64_t data_w = box_width(data);
      const int rows =
          int(std::max<std::int64_t>(1, std::min<std::int64_t>(256, (1 << 22) / data_w)));
      std::vector<std::vector<float>> buffers(read.size(),
                                              std::vector<float>(std::size_t(data_w) * rows));
      const glm::vec4 base(0.0f, 0.0f, 0.0f, 1.0f);
      for (int y0 = y_lo; y0 <= y_hi; y0 += rows) {
        const int y1 = int(std::min<std::int64_t>(std::int64_t(y0) + rows - 1, y_hi));
        Imf::FrameBuffer fb;
        for (std::size_t k = 0; k < read.size(); ++k)
          fb.insert(read[k], Imf::Slice::Make(Imf::FLOAT, buffers[k].data(),
                                              Imath::V2i(data.min.x, y0), data_w, rows,
                                              sizeof(float), sizeof(float) * std::size_t(data_w)));
        file.setFrameBuffer(fb);
        file.readPixels(y0, y1);
        for (int y = y0; y <= y1; ++y) {
          const std::size_t row = std::size_t(y - display.min.y) * std::size_t(width);
          const std::size_t src_row = std::size_t(y - y0) * std::size_t(data_w);
          for (int x = x_lo; x <= x_hi; ++x) {
            const std::size_t src = src_row + std::size_t(x - data.min.x);
            glm::vec4 t = base;
            for (int c = 0; c < 4; ++c) {
              if (slot[std::size_t(c)] < 0) continue;
              const float v = buffers[std::size_t(slot[std::size_t(c)])][src];
              if (!std::isfinite(v))
                refuse(path, "texel (" + std::to_string(x) + ", " + std::to_string(y) +
                                 ") of channel " + source[std::size_t(c)] + " is not finite");
              t[c] = v;
            }
            texels[row + std::size_t(x - display.min.x)] = t;
          }
        }
      }
    }
    return TextureMap(width, height, std::move(texels), path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {  // Iex::BaseExc is a std::exception
    refuse(path, std::string("cannot read OpenEXR image: ") + e.what());
  } catch (...) {
    refuse(path, "cannot read OpenEXR image: unknown error");
  }
}

glm::vec4 TextureMap::sample(const glm::vec2& uv) const {
  // Continuous texel coordinates with texel centres on integers, clamped to
  // the outermost centres (clamp to edge); fmin/fmax also turn NaN into an edge.
  const float fx = std::fmax(0.0f, std::fmin(uv.x * float(width_) - 0.5f, float(width_ - 1)));
  const float fy =
      std::fmax(0.0f, std::fmin((1.0f - uv.y) * float(height_) - 0.5f, float(height_ - 1)));
  const int x0 = int(fx), y0 = int(fy);
  const int x1 = std::min(x0 + 1, width_ - 1), y1 = std::min(y0 + 1, height_ - 1);
  const float ax = fx - float(x0), ay = fy - float(y0);
  const glm::vec4 top = texel(x0, y0) * (1.0f - ax) + texel(x1, y0) * ax;
  const glm::vec4 bottom = texel(x0, y1) * (1.0f - ax) + texel(x1, y1) * ax;
  return top * (1.0f - ay) + bottom * ay;
}

void TextureMap::save(const std::string& path) const {
  std::vector<float> rgba;
  rgba.reserve(texels_.size() * 4);
  for (const glm::vec4& t : texels_) rgba.insert(rgba.end(), {t.r, t.g, t.b, t.a});
  std::string error;
  if (!write_rgba_exr(path, rgba.data(), width_, height_, error)) throw std::runtime_error(error);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
