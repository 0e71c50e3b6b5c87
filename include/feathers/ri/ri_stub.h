// The stub Ri layer: an implementation of the Ri calls in ri.h that hands
// them to a Target instead of a renderer.
//
// libfeathers_ri defines the Ri* symbols; a host (a test, feather-bake, the
// preview) links it and then dlopen()s feather_detail, whose Ri* references
// resolve to it, exactly as they would to a renderer's. Each thread has its
// own current target (TargetScope), so concurrent Subdivide calls on several
// threads record separately.
//
// Implementations: RibTarget (RIB text through the project's RibWriter),
// CaptureTarget (structured records for assertions, plus the RIB text),
// CountingTarget (counts only, for benchmarks).
#pragma once

#include "feathers/core/rib_writer.h"
#include "feathers/ri/ri.h"

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN
namespace ri {

/// Storage classes of primitive variables.
enum class StorageClass { kConstant, kUniform, kVarying, kVertex, kFaceVarying, kFaceVertex };
/// Types of primitive variables.
enum class ValueType { kFloat, kInt, kString, kPoint, kVector, kNormal, kColor, kHPoint, kMatrix };

const char* class_name(StorageClass c);
const char* type_name(ValueType t);
/// Number of scalars per element: 1, 3 (point, vector, normal, colour), 4 or 16.
int components(ValueType t);

/// A parsed parameter declaration: "[class] type[[n]] name", or a name
/// looked up among the standard and declared ones.
struct Declaration {
  StorageClass cls = StorageClass::kUniform;
  ValueType type = ValueType::kFloat;
  int array = 1;     ///< the [n] of "float[2] st"
  std::string name;  ///< the bare name
};

/// Declarations in force: the standard ones, plus RiDeclare'd.
class Declarations {
 public:
  Declarations();
  /// Parses an inline declaration ("varying float width") or resolves a bare
  /// name. Returns false, with why, for an unknown name or bad declaration.
  bool resolve(std::string_view token, Declaration& out, std::string& why) const;
  /// RiDeclare(name, "class type"); false, with why, when malformed.
  bool declare(std::string_view name, std::string_view declaration, std::string& why);

 private:
  std::map<std::string, Declaration, std::less<>> table_;
};

/// Parses "[class] type[[n]]" (without a name) into d. False when malformed.
bool parse_class_type(std::string_view text, Declaration& d);

/// Values per storage class for RiCurves, computed as RISpec 3.2 defines
/// them (see ri.h). `valid` is false when the counts are inconsistent with
/// the type, wrap and basis step (e.g. 5 vertices for a Bezier step-3 cubic).
struct CurveSizes {
  bool valid = false;
  std::string why;
  std::size_t vertex = 0, varying = 0, uniform = 0, constant = 1;
  std::size_t of(StorageClass c) const;
};
CurveSizes curve_sizes(std::string_view type, std::string_view wrap, int ncurves,
                       const RtInt* nvertices, int vstep);

/// A primitive-variable argument of a call, with its resolved declaration
/// and its value count (elements x components x array).
struct Param {
  std::string token;  ///< as passed
  Declaration decl;
  std::size_t count = 0;
  const float* floats = nullptr;  ///< for float-based types
  const RtInt* ints = nullptr;
  const char* const* strings = nullptr;
};

/// One RiCurves call, with its arguments checked.
struct CurvesCall {
  std::string type;
  std::string wrap;
  int ncurves = 0;
  const RtInt* nvertices = nullptr;
  CurveSizes sizes;
  std::vector<Param> params;
};

/// One RiProcedural2V call, with its parameters resolved. The built-in
/// functions are named as in RIB: "DynamicLoad" (RiProc2DynamicLoad),
/// "SimpleBound" (RiSimpleBound), "DSOBound" (RiDSOBound).
struct Procedural2Call {
  std::string subdivide;
  std::string bound;
  /// Each with one element: count = components x array ("float[6] bound": 6).
  std::vector<Param> params;
};

/// The receiver of Ri calls. Graphics state that the stub tracks itself
/// (basis step, declarations, nesting) lives here; subclasses only record.
class Target {
 public:
  virtual ~Target() = default;

  // Ri entry points, forwarded by libfeathers_ri.
  void AttributeBegin();
  void AttributeEnd();
  void Basis(RtBasis u, RtInt ustep, RtBasis v, RtInt vstep);
  void Curves(RtToken type, RtInt ncurves, RtInt nvertices[], RtToken wrap, RtInt n,
              RtToken tokens[], RtPointer params[]);
  void MotionBegin(RtInt n, const RtFloat times[]);
  void MotionEnd();
  void Declare(const char* name, const char* declaration);
  void Procedural2(RtProc2SubdivFunc subdivide, RtProc2BoundFunc bound, RtInt n,
                   RtToken const tokens[], RtPointer const values[]);

  /// Misuse the stub detected (wrong counts, unknown tokens, unbalanced
  /// blocks, motion blocks with mismatched requests), in call order. A real
  /// renderer would report each of these.
  const std::vector<std::string>& errors() const { return errors_; }
  /// Number of Ri calls received.
  std::size_t calls() const { return calls_; }
  /// Block nesting left open (should be 0 after a Subdivide).
  int open_blocks() const { return int(blocks_.size()); }

 protected:
  virtual void on_attribute_begin() {}
  virtual void on_attribute_end() {}
  virtual void on_basis(const RtBasis, int, const RtBasis, int) {}
  virtual void on_curves(const CurvesCall&) {}
  virtual void on_motion_begin(const RtFloat*, int) {}
  virtual void on_motion_end() {}
  virtual void on_declare(const char*, const char*) {}
  virtual void on_procedural2(const Procedural2Call&) {}
  void error(std::string what);
  /// Whether Curves checks every float for finiteness (off for benchmarks).
  bool check_values_ = true;

 private:
  struct Attributes {
    int vstep = 3;
    bool bezier = true;
  };
  struct Motion {
    int expected = 0;
    int seen = 0;
    std::uint64_t signature = 0;  ///< hash of the first request's counts and tokens
  };
  /// Resolves one parameter of a request: its declaration, its values and
  /// their count (per element of sizes' storage classes, or one element
  /// without sizes). False, after an error naming the request, when the
  /// token is undeclared or malformed or the values are NULL.
  bool param(const char* request, const char* token, const void* values, const CurveSizes* sizes,
             Param& p);

  std::vector<char> blocks_;  ///< 'A' attribute, 'M' motion
  std::vector<Attributes> attributes_{Attributes{}};
  Motion motion_;
  Declarations declarations_;
  std::vector<std::string> errors_;
  std::size_t calls_ = 0;
};

/// Records the calls as RIB text through RibWriter.
class RibTarget : public Target {
 public:
  explicit RibTarget(std::string& out, RibFormat format = RibFormat::kAscii)
      : rib_(out, format) {}
  RibWriter& writer() { return rib_; }

 protected:
  void on_attribute_begin() override;
  void on_attribute_end() override;
  void on_basis(const RtBasis u, int us, const RtBasis v, int vs) override;
  void on_curves(const CurvesCall& c) override;
  void on_motion_begin(const RtFloat* t, int n) override;
  void on_motion_end() override;
  void on_declare(const char* name, const char* declaration) override;
  void on_procedural2(const Procedural2Call& c) override;

 private:
  RibWriter rib_;
};

/// Writes one RiCurves call as RIB (shared by RibTarget and feather-bake).
void write_curves(RibWriter& rib, const CurvesCall& c);

/// A captured RiCurves call, with copies of its data.
struct CapturedParam {
  Declaration decl;
  std::vector<float> values;
};
struct CapturedCurves {
  std::string type, wrap;
  std::vector<int> nvertices;
  int motion_sample = -1;  ///< index inside a motion block, or -1
  std::vector<float> motion_times;  ///< of the enclosing block
  std::vector<CapturedParam> params;
  const CapturedParam* find(std::string_view name) const;
};

/// Records structured copies of every curves call, and the RIB text.
class CaptureTarget : public RibTarget {
 public:
  explicit CaptureTarget(RibFormat format = RibFormat::kAscii) : RibTarget(text_, format) {}
  /// The base's writer ends its line when destroyed, after text_ is gone:
  /// end it here, while text_ is alive.
  ~CaptureTarget() override { writer().finish(); }
  CaptureTarget(const CaptureTarget&) = delete;
  CaptureTarget& operator=(const CaptureTarget&) = delete;
  const std::vector<CapturedCurves>& curves() const { return curves_; }
  /// The RIB text recorded so far.
  const std::string& text() {
    writer().finish();
    return text_;
  }

 protected:
  void on_curves(const CurvesCall& c) override;
  void on_motion_begin(const RtFloat* t, int n) override;
  void on_motion_end() override;

 private:
  std::string text_;
  std::vector<CapturedCurves> curves_;
  std::vector<float> motion_;
  int motion_index_ = -1;
};

/// Counts calls, curves and values; keeps nothing else.
class CountingTarget : public Target {
 public:
  CountingTarget() { check_values_ = false; }
  std::size_t curves_calls = 0;
  std::size_t curves = 0;
  std::size_t vertices = 0;
  std::size_t values = 0;

 protected:
  void on_curves(const CurvesCall& c) override;
};

/// What RiSimpleBound gives: the "float[6] bound" parameter of a Procedural2
/// list as both boxes; empty boxes at the origin (and false) without one.
bool simple_bound(RtInt n, RtToken const tokens[], RtPointer const values[], RtBound result[2]);

/// Makes t the current target of this thread for the scope's lifetime.
class TargetScope {
 public:
  explicit TargetScope(Target& t);
  ~TargetScope();
  TargetScope(const TargetScope&) = delete;
  TargetScope& operator=(const TargetScope&) = delete;

 private:
  Target* previous_;
};

/// The current target of this thread, or nullptr (calls are then ignored).
Target* current();

}  // namespace ri
FEATHERS_NAMESPACE_END
}  // namespace feathers
