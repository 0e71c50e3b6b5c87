// The Ri* C entry points of the stub layer: each forwards to the calling
// thread's current Target, and is ignored when there is none.
#include "feathers/ri_stub.h"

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
