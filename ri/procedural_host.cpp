#include "feathers/ri/procedural_host.h"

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
  subdivide2_ = reinterpret_cast<Subdivide2Fn>(dlsym(handle_, "Subdivide2"));
  bound_ = reinterpret_cast<BoundFn>(dlsym(handle_, "Bound"));
  if (!has_classic() && !has_procedural2()) {
    error_ = path +
             " is not a procedural DSO: it has neither ConvertParameters, Subdivide and Free "
             "nor Subdivide2";
    dlclose(handle_);
    handle_ = nullptr;
    return false;
  }
  error_.clear();
  return true;
}

void Procedural2Params::add_strings(std::string token, std::vector<std::string> values) {
  params_.push_back({std::move(token), std::move(values), {}, {}});
  built_ = false;
}

void Procedural2Params::add_floats(std::string token, std::vector<RtFloat> values) {
  params_.push_back({std::move(token), {}, std::move(values), {}});
  built_ = false;
}

void Procedural2Params::add_ints(std::string token, std::vector<RtInt> values) {
  params_.push_back({std::move(token), {}, {}, std::move(values)});
  built_ = false;
}

void Procedural2Params::build() const {
  if (built_) return;
  string_pointers_.assign(params_.size(), {});
  tokens_.clear();
  values_.clear();
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const Param& p = params_[i];
    tokens_.push_back(const_cast<RtToken>(p.token.c_str()));
    if (!p.floats.empty()) {
      values_.push_back(const_cast<RtFloat*>(p.floats.data()));
    } else if (!p.ints.empty()) {
      values_.push_back(const_cast<RtInt*>(p.ints.data()));
    } else {
      for (const std::string& v : p.strings)
        string_pointers_[i].push_back(const_cast<RtString>(v.c_str()));
      string_pointers_[i].push_back(nullptr);  // never read: keeps data() valid when empty
      values_.push_back(string_pointers_[i].data());
    }
  }
  built_ = true;
}

RtToken const* Procedural2Params::tokens() const {
  build();
  return tokens_.data();
}

RtPointer const* Procedural2Params::values() const {
  build();
  return values_.data();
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
