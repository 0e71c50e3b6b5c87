// The baseline that feather_detail is measured against: the feather
// procedural published with the "Start to Finish Feathers Solution" thesis
// (Newport), written directly and without waste.
//
// What the thesis's DSO does, and this port with it: ConvertParameters reads
// the control barbs from the string into one block of blind data;
// Subdivide walks up the rachis from the first control barb to the last,
// and for each barb interpolates linearly between the control barbs on
// either side of it (each CV relative to its control barb's root) and
// attaches the result to the rachis at the barb's parameter, the root found
// by evaluating the rachis (the Bernstein form, which gives De Casteljau's
// point). The barbs are drawn as tapering cubic RiCurves with a colour.
//
// Written here as a renderer's DSO should be: the payload read with
// std::from_chars and no allocation per token, the arrays kept per thread
// and reused, one RiCurves call per feather (its rachis and its barbs)
// carrying "P", "varying float width" and "uniform color Cs". It emits the
// same barb count per side as feather_detail at full detail (expand.h,
// full_barb_count), at the same rachis parameters, for the first motion
// sample only; there is no frame, level of detail, normal, s, t, skin
// normal or pattern, and no validation beyond what keeps it from reading
// past the end of the payload.
#pragma once

namespace feathers::bench {

/// The port's blind data.
struct PublishedData;

/// Reads a payload (FD1 or FD2, payload.h); null when it cannot.
PublishedData* published_convert(const char* payload);
/// Emits every barb: RiAttributeBegin, RiBasis, one RiCurvesV per feather,
/// RiAttributeEnd.
void published_subdivide(const PublishedData* data);
void published_free(PublishedData* data);
/// The barbs published_subdivide emits (rachises not counted).
long long published_barbs(const PublishedData* data);

}  // namespace feathers::bench
