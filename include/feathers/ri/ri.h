/* The subset of the RenderMan Interface C API (RISpec 3.2) that the feathers
 * project calls, declared once.
 *
 * Types and signatures follow the specification's C binding, so that
 * feather_detail links against whichever host loads it: a renderer's own
 * libri, or the project's stub Ri layer (libfeathers_ri). Nothing here is
 * defined by feather_detail itself.
 *
 * Valid C and C++. */
#ifndef FEATHERS_RI_H
#define FEATHERS_RI_H

#ifdef __cplusplus
extern "C" {
#endif

typedef short RtBoolean;
typedef int RtInt;
typedef float RtFloat;
typedef char* RtToken;
typedef char* RtString;
typedef void* RtPointer;
typedef void RtVoid;
typedef RtFloat RtBasis[4][4];
/** A box: xmin xmax ymin ymax zmin zmax. */
typedef RtFloat RtBound[6];
/** The renderer's context of a Procedural2 call (RenderMan 21 and later);
 * opaque to a plug-in. */
typedef void* RtContextHandle;

/* Procedural2 (RenderMan 21 and later): the subdivide and bound functions of
 * RiProcedural2V. The parameter list is (tokens[i], values[i]) for i < n,
 * each value an array of the token's type ("string payload": RtString[1]). */
typedef RtVoid (*RtProc2SubdivFunc)(RtContextHandle ctx, RtFloat detail, RtInt n,
                                    RtToken const tokens[], RtPointer const values[]);
typedef RtVoid (*RtProc2BoundFunc)(RtInt n, RtToken const tokens[], RtPointer const values[],
                                   RtBound result[2]);

#define RI_NULL ((RtToken)0)
/** The detail a renderer passes when there is no screen ("generate all"). */
#define RI_INFINITY ((RtFloat)1.0e38)

/* Attribute blocks. */
RtVoid RiAttributeBegin(void);
RtVoid RiAttributeEnd(void);

/* The cubic basis and step used by RiCurves "cubic" (v direction). */
RtVoid RiBasis(RtBasis ubasis, RtInt ustep, RtBasis vbasis, RtInt vstep);

/* RiCurves: type "linear" or "cubic"; wrap "periodic" or "nonperiodic".
 * Storage-class sizes, per the specification, for ncurves curves with
 * nvertices[i] vertices each (cubic, nonperiodic, step s):
 *   vertex   = sum nvertices[i]
 *   varying  = sum ((nvertices[i] - 4) / s + 2)   (linear: sum nvertices[i])
 *   uniform  = ncurves
 *   constant = 1 */
RtVoid RiCurvesV(RtToken type, RtInt ncurves, RtInt nvertices[], RtToken wrap, RtInt n,
                 RtToken tokens[], RtPointer params[]);

/* Motion blocks: one request per time inside, all with the same counts. */
RtVoid RiMotionBeginV(RtInt n, RtFloat times[]);
RtVoid RiMotionEnd(void);

/* Declares a token's class and type, e.g. RiDeclare("Nskin", "varying normal"). */
RtToken RiDeclare(const char* name, const char* declaration);

/* Procedural2: a procedural primitive whose subdivide and bound functions
 * take the parameter list. The renderer's built-in ones: RiProc2DynamicLoad
 * loads the DSO named by "string dsoname" and calls its Subdivide2;
 * RiSimpleBound reads the box from "float[6] bound"; RiDSOBound calls the
 * DSO's Bound. */
RtVoid RiProcedural2V(RtProc2SubdivFunc subdivide, RtProc2BoundFunc bound, RtInt n,
                      RtToken const tokens[], RtPointer const values[]);
RtVoid RiProc2DynamicLoad(RtContextHandle ctx, RtFloat detail, RtInt n, RtToken const tokens[],
                          RtPointer const values[]);
RtVoid RiSimpleBound(RtInt n, RtToken const tokens[], RtPointer const values[],
                     RtBound result[2]);
RtVoid RiDSOBound(RtInt n, RtToken const tokens[], RtPointer const values[], RtBound result[2]);

#ifdef __cplusplus
}
#endif

#endif /* FEATHERS_RI_H */
