#include "feathers/io/output_file.h"

#include "feathers/core/input_limits.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <fstream>
#include <sstream>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

bool read_file(const std::string& path, std::string& text, std::string* why) {
  auto fail = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  std::size_t limit = kMaxInputBytes;
  try {
    limit = limit_from_env("FEATHERS_MAX_INPUT_BYTES", kMaxInputBytes);
  } catch (const InputError& e) {
    return fail(e.what());
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return fail(std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    return fail(reason);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return fail("not a regular file");
  }
  if (std::uint64_t(st.st_size) > std::uint64_t(limit)) {
    ::close(fd);
    return fail(std::to_string(st.st_size) + " bytes, more than the limit of " +
                std::to_string(limit) + " (FEATHERS_MAX_INPUT_BYTES raises it)");
  }
  std::string out(std::size_t(st.st_size), '\0');
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string reason = std::strerror(errno);
      ::close(fd);
      return fail(reason);
    }
    if (n == 0) break;  // shrank while read: what is there
    got += std::size_t(n);
  }
  ::close(fd);
  out.resize(got);
  text = std::move(out);
  return true;
}

bool write_file_atomically(const std::string& path, std::string_view data, std::string& error) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = path + ": cannot create " + tmp + ": " + std::strerror(errno);
    return false;
  }
  auto fail = [&](const char* what) {
    error = path + ": " + what + ": " + std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    return false;
  };
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("cannot write");
    }
    done += std::size_t(n);
  }
  if (::fsync(fd) != 0) return fail("cannot flush to disk");
  if (::close(fd) != 0) {
    error = path + ": cannot close: " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = path + ": cannot rename " + tmp + " into place: " + std::strerror(errno);
    ::unlink(tmp.c_str());
    return false;
  }
  return true;
}

const char* rib_compression_name(RibCompression compression) {
  return compression == RibCompression::kGzip ? "gzip" : "none";
}

void gzip_compress(std::string_view data, std::string& out) {
  z_stream zs;
  std::memset(&zs, 0, sizeof zs);
  // 16 + window bits: a gzip header, without name or time (zlib's default).
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 16 + MAX_WBITS, 8,
                   Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("gzip: cannot start compressing");
  constexpr std::size_t kStep = std::size_t(1) << 30;  // what zlib's counters take at once
  const std::size_t start = out.size();
  std::size_t in_pos = 0, produced = 0;
  out.resize(start + deflateBound(&zs, uLong(std::min(data.size(), kStep))) + 64);
  int r = Z_OK;
  while (r != Z_STREAM_END) {
    if (start + produced == out.size()) out.resize(out.size() + out.size() / 2 + 4096);
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + in_pos));
    zs.avail_in = uInt(std::min(data.size() - in_pos, kStep));
    zs.next_out = reinterpret_cast<Bytef*>(out.data() + start + produced);
    zs.avail_out = uInt(std::min(out.size() - start - produced, kStep));
    const uInt avail_in = zs.avail_in, avail_out = zs.avail_out;
    r = deflate(&zs, in_pos + avail_in == data.size() ? Z_FINISH : Z_NO_FLUSH);
    in_pos += avail_in - zs.avail_in;
    produced += avail_out - zs.avail_out;
    if (r == Z_STREAM_ERROR) {
      deflateEnd(&zs);
      throw std::runtime_error("gzip: compression failed");
    }
  }
  deflateEnd(&zs);
  out.resize(start + produced);
}

bool write_rib_file(const std::string& path, std::string_view rib, RibCompression compression,
                    std::size_t& bytes, std::string& error) {
  if (compression == RibCompression::kNone) {
    bytes = rib.size();
    return write_file_atomically(path, rib, error);
  }
  std::string packed;
  gzip_compress(rib, packed);
  bytes = packed.size();
  return write_file_atomically(path, packed, error);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
