// Loading a procedural primitive DSO the way a renderer does: dlopen, then
// the three RiProcDynamicLoad entry points by dlsym.
//
// The host must provide the Ri* symbols the DSO calls (link libfeathers_ri
// and set a Target with ri::TargetScope before Subdivide).
#pragma once

#include "feathers/ri.h"
#include "feathers/version.h"

#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace ri {

class ProceduralDso {
 public:
  using ConvertFn = RtPointer (*)(RtString);
  using SubdivideFn = RtVoid (*)(RtPointer, RtFloat);
  using FreeFn = RtVoid (*)(RtPointer);

  ProceduralDso() = default;
  ~ProceduralDso();
  ProceduralDso(const ProceduralDso&) = delete;
  ProceduralDso& operator=(const ProceduralDso&) = delete;

  /// Loads the DSO at path (RTLD_NOW | RTLD_LOCAL). False, with error(),
  /// when it cannot be loaded or lacks an entry point.
  bool open(const std::string& path);
  bool is_open() const { return handle_ != nullptr; }
  const std::string& error() const { return error_; }

  RtPointer convert(const char* payload) const { return convert_(const_cast<RtString>(payload)); }
  void subdivide(RtPointer data, RtFloat detail) const { subdivide_(data, detail); }
  void free(RtPointer data) const { free_(data); }

 private:
  void* handle_ = nullptr;
  ConvertFn convert_ = nullptr;
  SubdivideFn subdivide_ = nullptr;
  FreeFn free_ = nullptr;
  std::string error_;
};

/// Searches a colon-separated procedural search path for a DSO named as in
/// RIB ("feather_detail", or a path), appending ".so" when needed, as a
/// renderer does. Returns the path found, or an empty string.
std::string find_procedural(const std::string& name, const std::string& searchpath);

}  // namespace ri
FEATHERS_NAMESPACE_END
}  // namespace feathers
