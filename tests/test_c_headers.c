/* The public C headers of feather_detail are valid C99: every declaration
 * parses as C, and each entry point has the type a renderer expects.
 *
 * Each comparison sits inside sizeof, which never evaluates its operand, so
 * the functions are type-checked (comparing distinct pointer types is a
 * diagnostic) without being referenced at link time. */
#include "feathers/dso/feather_detail.h"
#include "feathers/ri/ri.h"

#include <stddef.h>

/* The types RiProcDynamicLoad looks up by name (RISpec 3.2, section 5.7). */
typedef RtPointer (*ConvertParametersFn)(RtString paramstr);
typedef RtVoid (*SubdivideFn)(RtPointer data, RtFloat detail);
typedef RtVoid (*FreeFn)(RtPointer data);
/* And those of Procedural2 (RenderMan 21 and later). */
typedef RtVoid (*Subdivide2Fn)(RtContextHandle ctx, RtFloat detail, RtInt n,
                               RtToken const tokens[], RtPointer const values[]);
typedef RtVoid (*BoundFn)(RtInt n, RtToken const tokens[], RtPointer const values[],
                          RtBound result[2]);

int main(void) {
  ConvertParametersFn convert = NULL;
  SubdivideFn subdivide = NULL;
  FreeFn free_data = NULL;
  Subdivide2Fn subdivide2 = NULL;
  BoundFn bound = NULL;
  RtProc2SubdivFunc proc2_subdivide = NULL;
  RtProc2BoundFunc proc2_bound = NULL;
  RtVoid (*procedural2)(RtProc2SubdivFunc, RtProc2BoundFunc, RtInt, RtToken const[],
                        RtPointer const[]) = NULL;
  RtVoid (*attribute_begin)(void) = NULL;
  RtVoid (*attribute_end)(void) = NULL;
  RtVoid (*basis)(RtBasis, RtInt, RtBasis, RtInt) = NULL;
  RtVoid (*curves)(RtToken, RtInt, RtInt[], RtToken, RtInt, RtToken[], RtPointer[]) = NULL;
  RtVoid (*motion_begin)(RtInt, RtFloat[]) = NULL;
  RtVoid (*motion_end)(void) = NULL;
  RtToken (*declare)(const char*, const char*) = NULL;
  size_t checked = 0;
  RtBasis bezier = {{-1, 3, -3, 1}, {3, -6, 3, 0}, {-3, 3, 0, 0}, {1, 0, 0, 0}};
  RtBoolean yes = 1;
  RtInt four = 4;
  RtFloat detail = RI_INFINITY;
  RtToken none = RI_NULL;

  checked += sizeof(convert == ConvertParameters);
  checked += sizeof(subdivide == Subdivide);
  checked += sizeof(free_data == Free);
  checked += sizeof(subdivide2 == Subdivide2);
  checked += sizeof(bound == Bound);
  checked += sizeof(proc2_subdivide == RiProc2DynamicLoad);
  checked += sizeof(proc2_bound == RiSimpleBound);
  checked += sizeof(proc2_bound == RiDSOBound);
  checked += sizeof(procedural2 == RiProcedural2V);
  checked += sizeof(attribute_begin == RiAttributeBegin);
  checked += sizeof(attribute_end == RiAttributeEnd);
  checked += sizeof(basis == RiBasis);
  checked += sizeof(curves == RiCurvesV);
  checked += sizeof(motion_begin == RiMotionBeginV);
  checked += sizeof(motion_end == RiMotionEnd);
  checked += sizeof(declare == RiDeclare);

  /* Nothing is called. */
  if (convert || subdivide || free_data || attribute_begin || attribute_end || basis || curves ||
      motion_begin || motion_end || declare || subdivide2 || bound || proc2_subdivide ||
      proc2_bound || procedural2)
    return 1;
  if (checked != 16 * sizeof(int)) return 2;
  if (bezier[3][0] != 1.0f || yes != 1 || four != 4 || !(detail > 1.0e37f) || none != NULL)
    return 3;
  return 0;
}
