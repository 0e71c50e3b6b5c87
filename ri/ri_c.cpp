// The Ri* C entry points of the stub layer: each forwards to the calling
// thread's current Target, and is ignored when there is none.
#include "feathers/ri/ri_stub.h"

using feathers::ri::current;

#define FEATHERS_RI_API extern "C" __attribute__((visibility("default")))

FEATHERS_RI_API RtVoid RiAttributeBegin(void) {
  if (auto* t = current()) t->AttributeBegin();
}

FEATHERS_RI_API RtVoid RiAttributeEnd(void) {
  if (auto* t = current()) t->AttributeEnd();
}

FEATHERS_RI_API RtVoid RiBasis(RtBasis ubasis, RtInt ustep, RtBasis vbasis, RtInt vstep) {
  if (auto* t = current()) t->Basis(ubasis, ustep, vbasis, vstep);
}

FEATHERS_RI_API RtVoid RiCurvesV(RtToken type, RtInt ncurves, RtInt nvertices[], RtToken wrap,
                                 RtInt n, RtToken tokens[], RtPointer params[]) {
  if (auto* t = current()) t->Curves(type, ncurves, nvertices, wrap, n, tokens, params);
}

FEATHERS_RI_API RtVoid RiMotionBeginV(RtInt n, RtFloat times[]) {
  if (auto* t = current()) t->MotionBegin(n, times);
}

FEATHERS_RI_API RtVoid RiMotionEnd(void) {
  if (auto* t = current()) t->MotionEnd();
}

FEATHERS_RI_API RtToken RiDeclare(const char* name, const char* declaration) {
  if (auto* t = current()) t->Declare(name, declaration);
  return const_cast<RtToken>(name);
}

FEATHERS_RI_API RtVoid RiProcedural2V(RtProc2SubdivFunc subdivide, RtProc2BoundFunc bound, RtInt n,
                                      RtToken const tokens[], RtPointer const values[]) {
  if (auto* t = current()) t->Procedural2(subdivide, bound, n, tokens, values);
}

// The built-in Procedural2 functions: their addresses name them to
// RiProcedural2V, which records the call rather than running it. The stub
// loads no DSO for a nested procedural, so RiProc2DynamicLoad and RiDSOBound
// do nothing (RiDSOBound gives empty boxes); RiSimpleBound reads the
// "float[6] bound" parameter.
FEATHERS_RI_API RtVoid RiProc2DynamicLoad(RtContextHandle, RtFloat, RtInt, RtToken const[],
                                          RtPointer const[]) {}

FEATHERS_RI_API RtVoid RiSimpleBound(RtInt n, RtToken const tokens[], RtPointer const values[],
                                     RtBound result[2]) {
  feathers::ri::simple_bound(n, tokens, values, result);
}

FEATHERS_RI_API RtVoid RiDSOBound(RtInt, RtToken const[], RtPointer const[], RtBound result[2]) {
  if (!result) return;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 6; ++i) result[k][i] = 0.0f;
}
