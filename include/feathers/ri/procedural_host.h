// Loading a procedural primitive DSO the way a renderer does: dlopen, then
// by dlsym the three RiProcDynamicLoad entry points (ConvertParameters,
// Subdivide, Free) and the two of Procedural2 (Subdivide2, Bound), either
// set or both.
//
// The host must provide the Ri* symbols the DSO calls (link libfeathers_ri
// and set a Target with ri::TargetScope before Subdivide).
#pragma once

#include "feathers/core/version.h"
#include "feathers/ri/ri.h"

#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace ri {

class ProceduralDso {
 public:
  using ConvertFn = RtPointer (*)(RtString);
  using SubdivideFn = RtVoid (*)(RtPointer, RtFloat);
  using FreeFn = RtVoid (*)(RtPointer);
  using Subdivide2Fn = RtProc2SubdivFunc;
  using BoundFn = RtProc2BoundFunc;

  ProceduralDso() = default;
  ~ProceduralDso();
  ProceduralDso(const ProceduralDso&) = delete;
  ProceduralDso& operator=(const ProceduralDso&) = delete;

  /// Loads the DSO at path (RTLD_NOW | RTLD_LOCAL). False, with error(),
  /// when it cannot be loaded or has neither ABI whole.
  bool open(const std::string& path);
  bool is_open() const { return handle_ != nullptr; }
  const std::string& error() const { return error_; }
  /// Whether ConvertParameters, Subdivide and Free are all there.
  bool has_classic() const { return convert_ && subdivide_ && free_; }
  /// Whether Subdivide2 is there (Bound is needed only by "DSOBound").
  bool has_procedural2() const { return subdivide2_ != nullptr; }
  bool has_bound() const { return bound_ != nullptr; }

  RtPointer convert(const char* payload) const { return convert_(const_cast<RtString>(payload)); }
  void subdivide(RtPointer data, RtFloat detail) const { subdivide_(data, detail); }
  void free(RtPointer data) const { free_(data); }
  void subdivide2(RtFloat detail, RtInt n, RtToken const tokens[], RtPointer const values[]) const {
    subdivide2_(nullptr, detail, n, tokens, values);
  }
  void bound(RtInt n, RtToken const tokens[], RtPointer const values[], RtBound result[2]) const {
    bound_(n, tokens, values, result);
  }

 private:
  void* handle_ = nullptr;
  ConvertFn convert_ = nullptr;
  SubdivideFn subdivide_ = nullptr;
  FreeFn free_ = nullptr;
  Subdivide2Fn subdivide2_ = nullptr;
  BoundFn bound_ = nullptr;
  std::string error_;
};

/// A Procedural2 parameter list as a renderer hands it to Subdivide2 and
/// Bound: tokens as written ("string payload"), each value an array of
/// RtString, RtFloat or RtInt. The arrays stay valid while the list lives
/// and is not added to.
class Procedural2Params {
 public:
  void add_strings(std::string token, std::vector<std::string> values);
  void add_floats(std::string token, std::vector<RtFloat> values);
  void add_ints(std::string token, std::vector<RtInt> values);

  RtInt size() const { return RtInt(params_.size()); }
  RtToken const* tokens() const;
  RtPointer const* values() const;

 private:
  struct Param {
    std::string token;
    std::vector<std::string> strings;
    std::vector<RtFloat> floats;
    std::vector<RtInt> ints;
  };
  void build() const;
  std::vector<Param> params_;
  mutable std::vector<std::vector<RtString>> string_pointers_;
  mutable std::vector<RtToken> tokens_;
  mutable std::vector<RtPointer> values_;
  mutable bool built_ = false;
};

/// Searches a colon-separated procedural search path for a DSO named as in
/// RIB ("feather_detail", or a path), appending ".so" when needed, as a
/// renderer does. Returns the path found, or an empty string.
std::string find_procedural(const std::string& name, const std::string& searchpath);

}  // namespace ri
FEATHERS_NAMESPACE_END
}  // namespace feathers
