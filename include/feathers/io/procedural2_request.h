// A Procedural2 request read from RIB, as feather-bake and the preview
// expand it (RenderMan 21 and later):
//
//   Procedural2 "DynamicLoad" "SimpleBound" "string dsoname" ["feather_detail"]
//       "string payload" ["..."] "float[6] bound" [xmin xmax ymin ymax zmin zmax]
//
// or "DSOBound" in place of "SimpleBound", when the DSO's Bound gives the box.
#pragma once

#include "feathers/io/rib_reader.h"
#include "feathers/ri/procedural_host.h"

#include <string>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct Procedural2Request {
  std::string subdivide;  ///< "DynamicLoad": the only one expanded
  std::string bound;      ///< "SimpleBound" or "DSOBound"
  std::string dsoname;    ///< the "string dsoname" parameter
  /// Every parameter as written (dsoname and bound included): strings as
  /// RtString arrays, numbers as RtFloat arrays, what the DSO receives.
  ri::Procedural2Params params;
  bool has_box = false;  ///< a "float[6] bound" parameter was given
  float box[6] = {0, 0, 0, 0, 0, 0};
};

/// Reads a Procedural2 request's arguments: two names, then pairs of a
/// token and its value (a string, a number or an array of either). False,
/// with why, when it is not that shape, its subdivide function is not
/// "DynamicLoad", its bound function neither "SimpleBound" nor "DSOBound",
/// it lacks "string dsoname", or "SimpleBound" lacks "float[6] bound".
bool parse_procedural2(const RibRequest& r, Procedural2Request& out, std::string& why);

/// The box a renderer would cull the request by: its "float[6] bound" for
/// "SimpleBound"; for "DSOBound" the union of the two boxes the DSO's Bound
/// gives (shutter open and close). False, with why, when the DSO has no
/// Bound.
bool procedural2_box(const Procedural2Request& r, const ri::ProceduralDso& dso, float box[6],
                     std::string& why);

FEATHERS_NAMESPACE_END
}  // namespace feathers
