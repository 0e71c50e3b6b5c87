/* The C ABI of feather_detail, the RenderMan procedural primitive DSO
 * (RISpec 3.2, section 5.7, RiProcDynamicLoad).
 *
 * A renderer meets, in RIB,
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
 * These three are the library's only exported symbols. Valid C and C++. */
#ifndef FEATHERS_FEATHER_DETAIL_H
#define FEATHERS_FEATHER_DETAIL_H

#include "feathers/ri.h"

#ifdef __cplusplus
extern "C" {
#endif

RtPointer ConvertParameters(RtString paramstr);
RtVoid Subdivide(RtPointer data, RtFloat detail);
RtVoid Free(RtPointer data);

#ifdef __cplusplus
}
#endif

#endif /* FEATHERS_FEATHER_DETAIL_H */
