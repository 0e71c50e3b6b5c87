#include "feathers/io/paths.h"

#include <unistd.h>

#include <cstddef>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

std::string executable_folder() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  const std::string p(buf, std::size_t(n));
  const std::size_t slash = p.rfind('/');
  return slash == std::string::npos ? std::string(".") : p.substr(0, slash);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
