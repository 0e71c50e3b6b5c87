// The stub Ri layer: RiCurves storage-class sizes, declarations, and the
// capturing target reached through the C entry points of ri.h.
#include "feathers/ri/ri_stub.h"

#include "feathers/ri/ri.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

namespace feathers {
namespace {

using ri::CaptureTarget;
using ri::curve_sizes;
using ri::Declaration;
using ri::Declarations;
using ri::StorageClass;
using ri::TargetScope;
using ri::ValueType;

ri::CurveSizes sizes(const char* type, const char* wrap, std::vector<RtInt> nv, int step) {
  return curve_sizes(type, wrap, int(nv.size()), nv.data(), step);
}

TEST(CurveSizes, CubicBezierStep3) {
  for (auto [nv, varying] : {std::pair{4, 2}, std::pair{7, 3}, std::pair{10, 4}, std::pair{31, 11}}) {
    const ri::CurveSizes s = sizes("cubic", "nonperiodic", {nv}, 3);
    ASSERT_TRUE(s.valid) << nv << ": " << s.why;
    EXPECT_EQ(s.vertex, std::size_t(nv));
    EXPECT_EQ(s.varying, std::size_t(varying)) << nv;
    EXPECT_EQ(s.uniform, 1u);
    EXPECT_EQ(s.constant, 1u);
  }
  const ri::CurveSizes s = sizes("cubic", "nonperiodic", {4, 7, 10}, 3);
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.vertex, 21u);
  EXPECT_EQ(s.varying, 9u);
  EXPECT_EQ(s.uniform, 3u);
  EXPECT_EQ(s.constant, 1u);
  EXPECT_EQ(s.of(StorageClass::kVertex), 21u);
  EXPECT_EQ(s.of(StorageClass::kVarying), 9u);
  EXPECT_EQ(s.of(StorageClass::kUniform), 3u);
  EXPECT_EQ(s.of(StorageClass::kConstant), 1u);
  EXPECT_EQ(s.of(StorageClass::kFaceVarying), 9u);
  EXPECT_EQ(s.of(StorageClass::kFaceVertex), 21u);
}

TEST(CurveSizes, CatmullRomAndBSplineStep1) {
  // varying = (nv - 4) / 1 + 2 = nv - 2 segments + 1.
  for (int nv : {4, 5, 6, 10}) {
    const ri::CurveSizes s = sizes("cubic", "nonperiodic", {nv}, 1);
    ASSERT_TRUE(s.valid) << s.why;
    EXPECT_EQ(s.vertex, std::size_t(nv));
    EXPECT_EQ(s.varying, std::size_t(nv - 2));
  }
  // Hermite-like step 2.
  const ri::CurveSizes h = sizes("cubic", "nonperiodic", {6}, 2);
  ASSERT_TRUE(h.valid);
  EXPECT_EQ(h.varying, 3u);
  EXPECT_FALSE(sizes("cubic", "nonperiodic", {5}, 2).valid);
}

TEST(CurveSizes, Linear) {
  const ri::CurveSizes s = sizes("linear", "nonperiodic", {2, 3, 7}, 3);
  ASSERT_TRUE(s.valid) << s.why;
  EXPECT_EQ(s.vertex, 12u);
  EXPECT_EQ(s.varying, 12u);
  EXPECT_EQ(s.uniform, 3u);
  // The basis step does not matter to linear curves.
  EXPECT_TRUE(sizes("linear", "nonperiodic", {5}, 3).valid);
  EXPECT_FALSE(sizes("linear", "nonperiodic", {1}, 3).valid);
  const ri::CurveSizes p = sizes("linear", "periodic", {3, 4}, 1);
  ASSERT_TRUE(p.valid) << p.why;
  EXPECT_EQ(p.vertex, 7u);
  EXPECT_EQ(p.varying, 7u);
  EXPECT_FALSE(sizes("linear", "periodic", {2}, 1).valid);
}

TEST(CurveSizes, Periodic) {
  // Periodic cubic: nv / step segments, as many varying values.
  const ri::CurveSizes b = sizes("cubic", "periodic", {6, 9}, 3);
  ASSERT_TRUE(b.valid) << b.why;
  EXPECT_EQ(b.vertex, 15u);
  EXPECT_EQ(b.varying, 5u);
  const ri::CurveSizes c = sizes("cubic", "periodic", {4, 5}, 1);
  ASSERT_TRUE(c.valid) << c.why;
  EXPECT_EQ(c.varying, 9u);
  EXPECT_FALSE(sizes("cubic", "periodic", {4}, 3).valid);
  EXPECT_FALSE(sizes("cubic", "periodic", {7}, 3).valid);
}

TEST(CurveSizes, InvalidCounts) {
  const ri::CurveSizes s = sizes("cubic", "nonperiodic", {4, 5}, 3);
  EXPECT_FALSE(s.valid);
  EXPECT_NE(s.why.find("curve 1"), std::string::npos) << s.why;
  EXPECT_NE(s.why.find("5 vertices"), std::string::npos) << s.why;
  for (int nv : {0, 1, 3, 5, 6, 8, 9, -4}) EXPECT_FALSE(sizes("cubic", "nonperiodic", {nv}, 3).valid) << nv;
  EXPECT_FALSE(sizes("cubic", "nonperiodic", {4}, 0).valid);
  EXPECT_FALSE(sizes("quadratic", "nonperiodic", {4}, 3).valid);
  EXPECT_NE(sizes("quadratic", "nonperiodic", {4}, 3).why.find("quadratic"), std::string::npos);
  EXPECT_FALSE(sizes("cubic", "clamped", {4}, 3).valid);
  EXPECT_FALSE(curve_sizes("cubic", "nonperiodic", -1, nullptr, 3).valid);
  EXPECT_FALSE(curve_sizes("cubic", "nonperiodic", 2, nullptr, 3).valid);
  // No curves: valid and empty.
  const ri::CurveSizes none = curve_sizes("cubic", "nonperiodic", 0, nullptr, 3);
  EXPECT_TRUE(none.valid);
  EXPECT_EQ(none.vertex, 0u);
  EXPECT_EQ(none.uniform, 0u);
}

Declaration resolve_ok(const Declarations& d, const char* token) {
  Declaration out;
  std::string why;
  EXPECT_TRUE(d.resolve(token, out, why)) << token << ": " << why;
  return out;
}

TEST(Declarations, StandardNames) {
  const Declarations d;
  struct Want {
    const char* name;
    StorageClass cls;
    ValueType type;
    int array;
  };
  for (const Want& w : {Want{"P", StorageClass::kVertex, ValueType::kPoint, 1},
                        Want{"Pw", StorageClass::kVertex, ValueType::kHPoint, 1},
                        Want{"N", StorageClass::kVarying, ValueType::kNormal, 1},
                        Want{"Cs", StorageClass::kVarying, ValueType::kColor, 1},
                        Want{"Os", StorageClass::kVarying, ValueType::kColor, 1},
                        Want{"width", StorageClass::kVarying, ValueType::kFloat, 1},
                        Want{"constantwidth", StorageClass::kConstant, ValueType::kFloat, 1},
                        Want{"s", StorageClass::kVarying, ValueType::kFloat, 1},
                        Want{"st", StorageClass::kVarying, ValueType::kFloat, 2}}) {
    const Declaration r = resolve_ok(d, w.name);
    EXPECT_EQ(r.name, w.name);
    EXPECT_EQ(r.cls, w.cls) << w.name;
    EXPECT_EQ(r.type, w.type) << w.name;
    EXPECT_EQ(r.array, w.array) << w.name;
  }
}

TEST(Declarations, InlineDeclarations) {
  const Declarations d;
  Declaration r = resolve_ok(d, "varying float width");
  EXPECT_EQ(r.name, "width");
  EXPECT_EQ(r.cls, StorageClass::kVarying);
  EXPECT_EQ(r.type, ValueType::kFloat);
  r = resolve_ok(d, "uniform color Cs");
  EXPECT_EQ(r.name, "Cs");
  EXPECT_EQ(r.cls, StorageClass::kUniform);
  EXPECT_EQ(r.type, ValueType::kColor);
  r = resolve_ok(d, "float[2] st");
  EXPECT_EQ(r.name, "st");
  EXPECT_EQ(r.cls, StorageClass::kUniform);  // the default class
  EXPECT_EQ(r.type, ValueType::kFloat);
  EXPECT_EQ(r.array, 2);
  r = resolve_ok(d, "constant float constantwidth");
  EXPECT_EQ(r.cls, StorageClass::kConstant);
  EXPECT_EQ(r.name, "constantwidth");
  r = resolve_ok(d, "vertex point P");
  EXPECT_EQ(r.cls, StorageClass::kVertex);
  EXPECT_EQ(r.type, ValueType::kPoint);
  r = resolve_ok(d, "  varying\tnormal   Nskin ");
  EXPECT_EQ(r.name, "Nskin");
  EXPECT_EQ(r.type, ValueType::kNormal);
  r = resolve_ok(d, "facevarying matrix[3] m");
  EXPECT_EQ(r.cls, StorageClass::kFaceVarying);
  EXPECT_EQ(r.type, ValueType::kMatrix);
  EXPECT_EQ(r.array, 3);
  r = resolve_ok(d, "int count");
  EXPECT_EQ(r.type, ValueType::kInt);
  r = resolve_ok(d, "uniform string name");
  EXPECT_EQ(r.type, ValueType::kString);
}

TEST(Declarations, RiDeclare) {
  Declarations d;
  std::string why;
  Declaration r;
  EXPECT_FALSE(d.resolve("Nskin", r, why));
  EXPECT_NE(why.find("Nskin"), std::string::npos) << why;
  ASSERT_TRUE(d.declare("Nskin", "varying normal", why)) << why;
  r = resolve_ok(d, "Nskin");
  EXPECT_EQ(r.name, "Nskin");
  EXPECT_EQ(r.cls, StorageClass::kVarying);
  EXPECT_EQ(r.type, ValueType::kNormal);
  // Without a class: uniform.
  ASSERT_TRUE(d.declare("barbid", "int", why)) << why;
  EXPECT_EQ(resolve_ok(d, "barbid").cls, StorageClass::kUniform);
  // Redeclaring replaces.
  ASSERT_TRUE(d.declare("Nskin", "vertex vector[2]", why)) << why;
  r = resolve_ok(d, "Nskin");
  EXPECT_EQ(r.cls, StorageClass::kVertex);
  EXPECT_EQ(r.type, ValueType::kVector);
  EXPECT_EQ(r.array, 2);
}

TEST(Declarations, Malformed) {
  Declarations d;
  std::string why;
  Declaration r;
  for (const char* bad : {"varying floaty width", "float[0] x", "float[] x", "float[2 x",
                          "float[2]x y", "float[-1] x", "float[2][2] x", "varying uniform float x",
                          "varying float", "bogus", "", "varying x y z"}) {
    why.clear();
    EXPECT_FALSE(d.resolve(bad, r, why)) << bad;
    EXPECT_FALSE(why.empty()) << bad;
  }
  for (auto [name, decl] : {std::pair{"x", "floaty"}, std::pair{"x", "varying"},
                            std::pair{"x", ""}, std::pair{"", "float"},
                            std::pair{"a b", "float"}, std::pair{"x", "varying float y"},
                            std::pair{"x", "float[0]"}}) {
    why.clear();
    EXPECT_FALSE(d.declare(name, decl, why)) << name << " / " << decl;
    EXPECT_FALSE(why.empty());
  }
  // Nothing malformed was declared.
  EXPECT_FALSE(d.resolve("x", r, why));
}

TEST(Declarations, ParseClassType) {
  Declaration d;
  ASSERT_TRUE(ri::parse_class_type("vertex hpoint", d));
  EXPECT_EQ(d.cls, StorageClass::kVertex);
  EXPECT_EQ(d.type, ValueType::kHPoint);
  ASSERT_TRUE(ri::parse_class_type("color[4]", d));
  EXPECT_EQ(d.cls, StorageClass::kUniform);
  EXPECT_EQ(d.array, 4);
  EXPECT_FALSE(ri::parse_class_type("vertex", d));
  EXPECT_FALSE(ri::parse_class_type("point point", d));
  EXPECT_EQ(ri::components(ValueType::kFloat), 1);
  EXPECT_EQ(ri::components(ValueType::kColor), 3);
  EXPECT_EQ(ri::components(ValueType::kNormal), 3);
  EXPECT_EQ(ri::components(ValueType::kHPoint), 4);
  EXPECT_EQ(ri::components(ValueType::kMatrix), 16);
  EXPECT_STREQ(ri::class_name(StorageClass::kFaceVertex), "facevertex");
  EXPECT_STREQ(ri::type_name(ValueType::kNormal), "normal");
}

// Two cubic Bezier curves of 4 and 7 vertices.
struct TwoCurves {
  RtInt nv[2] = {4, 7};
  std::vector<float> P = std::vector<float>(3 * 11);
  float width[5] = {0.1f, 0.05f, 0.2f, 0.15f, 0.1f};
  float Cs[6] = {1, 0, 0, 0, 1, 0};
  float N[15] = {};
  TwoCurves() {
    for (std::size_t i = 0; i < P.size(); ++i) P[i] = float(i) * 0.5f;
    for (int i = 0; i < 5; ++i) N[3 * i + 1] = 1.0f;
  }
  void call(const char* Ptoken = "P") {
    RtToken tokens[] = {const_cast<RtToken>(Ptoken), const_cast<RtToken>("varying float width"),
                        const_cast<RtToken>("uniform color Cs"), const_cast<RtToken>("N")};
    RtPointer params[] = {P.data(), width, Cs, N};
    RiCurvesV(const_cast<RtToken>("cubic"), 2, nv, const_cast<RtToken>("nonperiodic"), 4, tokens,
              params);
  }
};

TEST(CaptureTarget, RecordsCurvesValuesAndCounts) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    TwoCurves c;
    c.call();
  }
  EXPECT_TRUE(cap.errors().empty()) << cap.errors().front();
  EXPECT_EQ(cap.calls(), 1u);
  ASSERT_EQ(cap.curves().size(), 1u);
  const ri::CapturedCurves& k = cap.curves()[0];
  EXPECT_EQ(k.type, "cubic");
  EXPECT_EQ(k.wrap, "nonperiodic");
  EXPECT_EQ(k.nvertices, (std::vector<int>{4, 7}));
  EXPECT_EQ(k.motion_sample, -1);
  ASSERT_EQ(k.params.size(), 4u);
  const ri::CapturedParam* p = k.find("P");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->decl.cls, StorageClass::kVertex);
  ASSERT_EQ(p->values.size(), 33u);
  EXPECT_EQ(p->values[0], 0.0f);
  EXPECT_EQ(p->values[32], 16.0f);
  const ri::CapturedParam* w = k.find("width");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->decl.cls, StorageClass::kVarying);
  EXPECT_EQ(w->values, (std::vector<float>{0.1f, 0.05f, 0.2f, 0.15f, 0.1f}));  // 2 + 3 varying
  const ri::CapturedParam* cs = k.find("Cs");
  ASSERT_NE(cs, nullptr);
  EXPECT_EQ(cs->decl.cls, StorageClass::kUniform);
  EXPECT_EQ(cs->values.size(), 6u);
  EXPECT_EQ(cs->values[4], 1.0f);
  const ri::CapturedParam* n = k.find("N");
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->values.size(), 15u);
  EXPECT_EQ(k.find("Os"), nullptr);
}

/// One Bezier curve with P, width and a normal-valued token.
void one_curve(const char* normal_token) {
  float nskin[6] = {0, 1, 0, 0, 1, 0};
  float P[12] = {0, 0, 0, 0, 0, 1, 0, 0, 2, 0, 0, 3.5f};
  float w[2] = {0.25f, 0.125f};
  RtInt nv[1] = {4};
  RtToken tokens[] = {const_cast<RtToken>("P"), const_cast<RtToken>("width"),
                      const_cast<RtToken>(normal_token)};
  RtPointer params[] = {P, w, nskin};
  RiCurvesV(const_cast<RtToken>("cubic"), 1, nv, const_cast<RtToken>("nonperiodic"), 3, tokens,
            params);
}

TEST(CaptureTarget, RecordsRibText) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    RiAttributeBegin();
    one_curve("varying normal Nskin");
    RiAttributeEnd();
  }
  EXPECT_TRUE(cap.errors().empty()) << cap.errors().front();
  EXPECT_EQ(cap.open_blocks(), 0);
  EXPECT_EQ(cap.calls(), 3u);
  EXPECT_EQ(cap.text(),
            "AttributeBegin\n"
            "  Curves \"cubic\" [4] \"nonperiodic\" \"P\" [0 0 0 0 0 1 0 0 2 0 0 3.5] \"width\" "
            "[0.25 0.125] \"varying normal Nskin\" [0 1 0 0 1 0]\n"
            "AttributeEnd\n");
}

TEST(CaptureTarget, DeclaredTokensResolveAndReachTheRib) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    EXPECT_STREQ(RiDeclare("Nskin", "varying normal"), "Nskin");
    one_curve("Nskin");
  }
  EXPECT_TRUE(cap.errors().empty()) << cap.errors().front();
  ASSERT_EQ(cap.curves().size(), 1u);
  const ri::CapturedParam* n = cap.curves()[0].find("Nskin");
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->decl.cls, StorageClass::kVarying);
  EXPECT_EQ(n->decl.type, ValueType::kNormal);
  EXPECT_EQ(n->values.size(), 6u);
  // The RIB uses the bare token, so it must carry the declaration too, or a
  // renderer reading it meets an undeclared "Nskin".
  const std::string& rib = cap.text();
  const std::size_t declare = rib.find("Declare \"Nskin\" \"varying normal\"\n");
  const std::size_t curves = rib.find("Curves ");
  EXPECT_NE(declare, std::string::npos) << rib;
  EXPECT_LT(declare, curves) << rib;
}

TEST(CaptureTarget, MotionBlocks) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    float times[2] = {0.0f, 0.5f};
    RiMotionBeginV(2, times);
    TwoCurves a, b;
    b.P[0] = 100.0f;
    a.call();
    b.call();
    RiMotionEnd();
  }
  EXPECT_TRUE(cap.errors().empty()) << cap.errors().front();
  ASSERT_EQ(cap.curves().size(), 2u);
  EXPECT_EQ(cap.curves()[0].motion_sample, 0);
  EXPECT_EQ(cap.curves()[1].motion_sample, 1);
  EXPECT_EQ(cap.curves()[1].motion_times, (std::vector<float>{0.0f, 0.5f}));
  EXPECT_EQ(cap.curves()[1].find("P")->values[0], 100.0f);
  EXPECT_EQ(cap.text().rfind("MotionBegin [0 0.5]\n  Curves ", 0), 0u) << cap.text();
}

TEST(CaptureTarget, BasisChangesTheStep) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    RtBasis catmull = {{-0.5f, 1.5f, -1.5f, 0.5f},
                       {1.0f, -2.5f, 2.0f, -0.5f},
                       {-0.5f, 0.0f, 0.5f, 0.0f},
                       {0.0f, 1.0f, 0.0f, 0.0f}};
    RiAttributeBegin();
    RiBasis(catmull, 1, catmull, 1);
    float P[15] = {};
    float w[3] = {1, 1, 1};
    RtInt nv[1] = {5};
    RtToken tokens[] = {const_cast<RtToken>("P"), const_cast<RtToken>("width")};
    RtPointer params[] = {P, w};
    RiCurvesV(const_cast<RtToken>("cubic"), 1, nv, const_cast<RtToken>("nonperiodic"), 2, tokens,
              params);
    RiAttributeEnd();
    // Outside the block the step is 3 again: 5 vertices are wrong.
    RiCurvesV(const_cast<RtToken>("cubic"), 1, nv, const_cast<RtToken>("nonperiodic"), 2, tokens,
              params);
  }
  ASSERT_EQ(cap.curves().size(), 1u);
  EXPECT_EQ(cap.curves()[0].find("width")->values.size(), 3u);
  ASSERT_EQ(cap.errors().size(), 1u);
  EXPECT_NE(cap.errors()[0].find("5 vertices"), std::string::npos) << cap.errors()[0];
}

TEST(CaptureTarget, UnknownToken) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    TwoCurves c;
    c.call("Pfoo");
  }
  ASSERT_EQ(cap.errors().size(), 1u);
  EXPECT_NE(cap.errors()[0].find("Pfoo"), std::string::npos) << cap.errors()[0];
  EXPECT_TRUE(cap.curves().empty());
}

TEST(CaptureTarget, MissingP) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    TwoCurves c;
    c.call("varying float Pz");
  }
  ASSERT_FALSE(cap.errors().empty());
  EXPECT_NE(cap.errors()[0].find("\"P\""), std::string::npos) << cap.errors()[0];
}

TEST(CaptureTarget, UnbalancedAttributeEnd) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    RiAttributeEnd();
    RiAttributeBegin();
  }
  ASSERT_EQ(cap.errors().size(), 1u);
  EXPECT_NE(cap.errors()[0].find("AttributeEnd"), std::string::npos) << cap.errors()[0];
  EXPECT_EQ(cap.open_blocks(), 1);
  EXPECT_EQ(cap.calls(), 2u);
}

TEST(CaptureTarget, MotionBlockWithDifferingRequests) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    float times[2] = {0.0f, 1.0f};
    RiMotionBeginV(2, times);
    TwoCurves a, b;
    b.nv[0] = 7;  // the same totals, different vertex counts per curve
    b.nv[1] = 4;
    a.call();
    b.call();
    RiMotionEnd();
  }
  ASSERT_EQ(cap.errors().size(), 1u) << cap.errors().back();
  EXPECT_NE(cap.errors()[0].find("differ"), std::string::npos) << cap.errors()[0];
}

TEST(CaptureTarget, MotionBlockWithDifferingParameters) {
  CaptureTarget params;
  {
    TargetScope scope(params);
    float times[2] = {0.0f, 1.0f};
    RiMotionBeginV(2, times);
    TwoCurves a, b;
    a.call();
    b.call("varying float Pz");  // another parameter list
    RiMotionEnd();
  }
  bool differ = false;
  for (const std::string& e : params.errors()) differ = differ || e.find("differ") != std::string::npos;
  EXPECT_TRUE(differ) << params.errors().size();
}

TEST(CaptureTarget, MotionBlockWithWrongCount) {
  for (int requests : {1, 3}) {
    CaptureTarget cap;
    {
      TargetScope scope(cap);
      float times[2] = {0.0f, 1.0f};
      RiMotionBeginV(2, times);
      TwoCurves c;
      for (int i = 0; i < requests; ++i) c.call();
      RiMotionEnd();
    }
    ASSERT_EQ(cap.errors().size(), 1u) << requests;
    EXPECT_NE(cap.errors()[0].find(std::to_string(requests) + " requests for 2 times"),
              std::string::npos)
        << cap.errors()[0];
    EXPECT_EQ(cap.open_blocks(), 0);
  }
}

TEST(CaptureTarget, MotionErrors) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    RiMotionEnd();
    float times[2] = {1.0f, 0.0f};
    RiMotionBeginV(2, times);
    RiMotionBeginV(2, times);
  }
  ASSERT_EQ(cap.errors().size(), 4u);
  EXPECT_NE(cap.errors()[0].find("MotionEnd without"), std::string::npos) << cap.errors()[0];
  EXPECT_NE(cap.errors()[1].find("must not decrease"), std::string::npos) << cap.errors()[1];
  EXPECT_NE(cap.errors()[2].find("inside a motion block"), std::string::npos) << cap.errors()[2];
}

TEST(CaptureTarget, NonFiniteValues) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    CaptureTarget cap;
    {
      TargetScope scope(cap);
      TwoCurves c;
      c.P[31] = bad;
      c.call();
    }
    ASSERT_EQ(cap.errors().size(), 1u);
    EXPECT_NE(cap.errors()[0].find("\"P\" value 31 is not finite"), std::string::npos)
        << cap.errors()[0];
    EXPECT_TRUE(cap.curves().empty());
  }
}

TEST(CaptureTarget, BadCurveCounts) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    TwoCurves c;
    c.nv[1] = 5;
    c.call();
  }
  ASSERT_EQ(cap.errors().size(), 1u);
  EXPECT_NE(cap.errors()[0].find("curve 1 has 5 vertices"), std::string::npos) << cap.errors()[0];
}

TEST(CaptureTarget, MalformedDeclare) {
  CaptureTarget cap;
  {
    TargetScope scope(cap);
    RiDeclare("x", "varying floaty");
    RiDeclare("y", "uniform float");
  }
  ASSERT_EQ(cap.errors().size(), 1u);
  EXPECT_NE(cap.errors()[0].find("floaty"), std::string::npos) << cap.errors()[0];
}

TEST(TargetScope, NestsAndRestores) {
  EXPECT_EQ(ri::current(), nullptr);
  // Without a target, calls are ignored.
  RiAttributeBegin();
  RiAttributeEnd();
  CaptureTarget targets[2];
  CaptureTarget& outer = targets[0];
  CaptureTarget& inner = targets[1];
  {
    TargetScope a(outer);
    EXPECT_EQ(ri::current(), &outer);
    {
      TargetScope b(inner);
      EXPECT_EQ(ri::current(), &inner);
      RiAttributeBegin();
    }
    EXPECT_EQ(ri::current(), &outer);
    RiAttributeBegin();
    RiAttributeEnd();
  }
  EXPECT_EQ(ri::current(), nullptr);
  EXPECT_EQ(inner.calls(), 1u);
  EXPECT_EQ(outer.calls(), 2u);
}

TEST(TargetScope, PerThread) {
  CaptureTarget targets[2];
  CaptureTarget& main_target = targets[0];
  CaptureTarget& thread_target = targets[1];
  TargetScope scope(main_target);
  std::thread t([&] {
    EXPECT_EQ(ri::current(), nullptr);
    RiAttributeBegin();  // ignored: this thread has no target
    TargetScope s(thread_target);
    TwoCurves c;
    c.call();
  });
  t.join();
  EXPECT_EQ(main_target.calls(), 0u);
  EXPECT_EQ(thread_target.curves().size(), 1u);
  EXPECT_EQ(ri::current(), &main_target);
}

TEST(CountingTarget, Counts) {
  ri::CountingTarget count;
  {
    TargetScope scope(count);
    TwoCurves c;
    c.P[0] = std::numeric_limits<float>::quiet_NaN();  // not checked
    c.call();
    c.call();
  }
  EXPECT_TRUE(count.errors().empty());
  EXPECT_EQ(count.curves_calls, 2u);
  EXPECT_EQ(count.curves, 4u);
  EXPECT_EQ(count.vertices, 22u);
  EXPECT_EQ(count.values, 2u * (33 + 5 + 6 + 15));
}

TEST(Procedural2, RecordedAsRib) {
  ri::CaptureTarget target;
  RtString dso[] = {const_cast<RtString>("feather_detail")};
  RtString payload[] = {const_cast<RtString>("FD1 \"quoted\"")};
  RtFloat bound[] = {-1, 1, -2, 2, -3, 3.5f};
  RtToken tokens[] = {const_cast<RtToken>("string dsoname"), const_cast<RtToken>("string payload"),
                      const_cast<RtToken>("float[6] bound")};
  RtPointer values[] = {dso, payload, bound};
  {
    TargetScope scope(target);
    RiProcedural2V(RiProc2DynamicLoad, RiSimpleBound, 3, tokens, values);
    RiProcedural2V(RiProc2DynamicLoad, RiDSOBound, 2, tokens, values);
  }
  EXPECT_TRUE(target.errors().empty()) << target.errors().front();
  EXPECT_EQ(target.text(),
            "Procedural2 \"DynamicLoad\" \"SimpleBound\" \"string dsoname\" [\"feather_detail\"] "
            "\"string payload\" [\"FD1 \\\"quoted\\\"\"] \"float[6] bound\" [-1 1 -2 2 -3 3.5]\n"
            "Procedural2 \"DynamicLoad\" \"DSOBound\" \"string dsoname\" [\"feather_detail\"] "
            "\"string payload\" [\"FD1 \\\"quoted\\\"\"]\n");
}

TEST(Procedural2, SimpleBoundReadsTheBoundParameter) {
  RtFloat bound[] = {-1, 1, -2, 2, -3, 3};
  RtToken tokens[] = {const_cast<RtToken>("float[6] bound")};
  RtPointer values[] = {bound};
  RtBound result[2];
  RiSimpleBound(1, tokens, values, result);
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 6; ++i) EXPECT_EQ(result[k][i], bound[i]);
  EXPECT_FALSE(ri::simple_bound(0, tokens, values, result));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(result[0][i], 0.0f);
}

TEST(Procedural2, MisuseIsReported) {
  ri::CaptureTarget target;
  RtFloat bound[] = {0, 1, 0, 1, 0, 1};
  RtToken unknown[] = {const_cast<RtToken>("dsoname")};
  RtToken bounds[] = {const_cast<RtToken>("float[6] bound")};
  RtPointer values[] = {bound};
  RtPointer none[] = {nullptr};
  {
    TargetScope scope(target);
    RiProcedural2V(RiProc2DynamicLoad, RiSimpleBound, 1, unknown, values);  // undeclared
    RiProcedural2V(RiProc2DynamicLoad, RiSimpleBound, 1, bounds, none);     // no values
    RiProcedural2V(RiProc2DynamicLoad, RiSimpleBound, 0, bounds, values);   // no bound
    RiProcedural2V(nullptr, RiSimpleBound, 1, bounds, values);              // not a built-in
  }
  ASSERT_EQ(target.errors().size(), 4u);
  EXPECT_NE(target.errors()[0].find("undeclared token \"dsoname\""), std::string::npos);
  EXPECT_NE(target.errors()[1].find("no values"), std::string::npos);
  EXPECT_NE(target.errors()[2].find("float[6] bound"), std::string::npos);
  EXPECT_NE(target.errors()[3].find("RiProc2DynamicLoad"), std::string::npos);
}

}  // namespace
}  // namespace feathers
