/* The C ABI of feather_detail, the RenderMan procedural primitive DSO. One
 * module carries two ABIs side by side; a renderer uses whichever its RIB
 * names, and both emit the same Ri calls for the same payload and detail.
 *
 * Classic (RISpec 3.2, section 5.7, RiProcDynamicLoad). A renderer meets
 *   Procedural "DynamicLoad" ["feather_detail" "<payload>"] [xmin xmax ymin ymax zmin zmax]
 * and, when the bound reaches the screen, loads feather_detail.so from its
 * procedural search path and calls:
 *
 *   ConvertParameters(payload)  once: decodes the payload (see payload.h)
 *                               into private data; NULL when the payload is
 *                               bad (a message names what and where).
 *   Subdivide(data, detail)     any number of times, from any thread:
 *                               grows the barbs for the bound's raster area
 *                               `detail` (RI_INFINITY: everything) and emits
 *                               them with RiCurves. data is never modified.
 *   Free(data)                  once: releases the data.
 *
 * Procedural2 (RenderMan 21 and later). A renderer meets
 *   Procedural2 "DynamicLoad" "SimpleBound" "string dsoname" ["feather_detail"]
 *       "string payload" ["<payload>"] "float[6] bound" [xmin xmax ymin ymax zmin zmax]
 * or the same with "DSOBound" and no "bound" parameter, and calls:
 *
 *   Bound(n, tokens, values, result)
 *                               for "DSOBound" only: result[0] and result[1],
 *                               the boxes at shutter open and close, are both
 *                               set_bound of the payload (expand.h): the
 *                               union over every motion sample, widths
 *                               included, so each box, and any box a renderer
 *                               interpolates between them, holds what
 *                               Subdivide2 emits at every time of the
 *                               shutter. (Boxes of single samples would hold
 *                               the geometry at those samples only, not
 *                               between them when there are more than two.)
 *                               A bad or missing payload gives two empty
 *                               boxes at the origin, after a message.
 *   Subdivide2(ctx, detail, n, tokens, values)
 *                               any number of times, from any thread:
 *                               decodes the payload, grows and emits exactly
 *                               what ConvertParameters and Subdivide would
 *                               for it, and keeps nothing. ctx is not used.
 *
 * The payload is the parameter whose token is "string payload" (the bare
 * "payload", or "constant string payload", do too), its value an array of
 * one RtString; the first such parameter counts, and the others are
 * ignored. There is no Free: the parameter list is the renderer's, and
 * nothing is kept between calls but pattern files, loaded once per process
 * into a read-only, thread-safe cache. A bad or missing payload renders
 * nothing, after one message.
 *
 * Every entry point catches every exception and reports through the DSO's
 * one message function (a line on standard error, "feather_detail: ...").
 * These five are the library's only exported symbols. Valid C and C++. */
#ifndef FEATHERS_FEATHER_DETAIL_H
#define FEATHERS_FEATHER_DETAIL_H

#include "feathers/ri/ri.h"

#ifdef __cplusplus
extern "C" {
#endif

RtPointer ConvertParameters(RtString paramstr);
RtVoid Subdivide(RtPointer data, RtFloat detail);
RtVoid Free(RtPointer data);

RtVoid Subdivide2(RtContextHandle ctx, RtFloat detail, RtInt n, RtToken const tokens[],
                  RtPointer const values[]);
RtVoid Bound(RtInt n, RtToken const tokens[], RtPointer const values[], RtBound result[2]);

#ifdef __cplusplus
}
#endif

#endif /* FEATHERS_FEATHER_DETAIL_H */
