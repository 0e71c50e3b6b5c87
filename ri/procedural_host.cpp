#include "feathers/procedural_host.h"

#include <dlfcn.h>
#include <sys/stat.h>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace ri {

ProceduralDso::~ProceduralDso() {
  if (handle_) dlclose(handle_);
}

bool ProceduralDso::open(const std::string& path) {
  if (handle_) {
    dlclose(handle_);
    handle_ = nullptr;
  }
  handle_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* e = dlerror();
    error_ = "cannot load " + path + ": " + (e ? e : "unknown error");
    return false;
  }
  convert_ = reinterpret_cast<ConvertFn>(dlsym(handle_, "ConvertParameters"));
  subdivide_ = reinterpret_cast<SubdivideFn>(dlsym(handle_, "Subdivide"));
  free_ = reinterpret_cast<FreeFn>(dlsym(handle_, "Free"));
  if (!convert_ || !subdivide_ || !free_) {
    error_ = path + " is not a procedural DSO: it lacks ConvertParameters, Subdivide or Free";
    dlclose(handle_);
    handle_ = nullptr;
    return false;
  }
  error_.clear();
  return true;
}

namespace {
bool is_file(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}
}  // namespace

std::string find_procedural(const std::string& name, const std::string& searchpath) {
  auto try_name = [](const std::string& base) -> std::string {
    if (is_file(base)) return base;
    if (base.size() < 3 || base.compare(base.size() - 3, 3, ".so") != 0)
      if (is_file(base + ".so")) return base + ".so";
    return {};
  };
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos) return try_name(name);
  std::size_t start = 0;
  while (start <= searchpath.size()) {
    std::size_t end = searchpath.find(':', start);
    if (end == std::string::npos) end = searchpath.size();
    const std::string dir = searchpath.substr(start, end - start);
    if (!dir.empty() && dir != "@" && dir != "&") {
      const std::string found = try_name(dir + "/" + name);
      if (!found.empty()) return found;
    }
    start = end + 1;
  }
  return {};
}

}  // namespace ri
FEATHERS_NAMESPACE_END
}  // namespace feathers
