// Pattern parameters from JSON, the named presets, the feather-space image
// and safe file output: what ribgen and feather-pattern need around the
// pattern library (feathers_pattern_tools; the DSO does not link it).
//
// No exception leaves any function here: errors are returned as text naming
// the file and the key.
//
// Feather space (the image): x runs from the left vane's edge (column 0)
// through the rachis (the middle) to the right vane's edge; y is the rachis
// parameter, 1 (the tip) on the top row and 0 on the bottom row. Pixels
// outside [t_first, t_last] have alpha 0.
#pragma once

#include "feathers/core/vane.h"
#include "feathers/pattern/mclone.h"
#include "feathers/pattern/pattern.h"

#include <string>
#include <string_view>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// What a parameter file or preset describes: the simulation and the vane
/// shape it runs on (VaneShape's defaults unless the file has "vane").
struct PatternSpec {
  PatternParams params;
  VaneShape vane;
};

/// Parses a parameter file's text (docs/patterns.md lists every key). False
/// with *error as "SOURCE: KEY: what" for bad JSON, an unknown key, a wrong
/// type or a value out of range.
bool parse_pattern_spec(std::string_view json, const std::string& source, PatternSpec& spec,
                        std::string* error);

/// The preset names: "eyespot", "stripes", "spots".
std::vector<std::string> pattern_preset_names();

/// The JSON text of a preset (in the parameter-file format), empty if unknown.
std::string_view pattern_preset_json(const std::string& name);

/// A preset or, when name is not one, a parameter file read from disk.
bool load_pattern_spec(const std::string& preset_or_file, PatternSpec& spec, std::string* error);

/// The pattern in feather space, width x height RGBA floats, row 0 on top.
std::vector<float> render_pattern_image(const Pattern& p, int width, int height);

/// The pattern on the vane's upper face in rest space, seen from +z (x to
/// the right, the tip on top; the vane fills the image's height), width x
/// height RGBA floats, row 0 on top, alpha 0 outside the vane.
std::vector<float> render_pattern_rest_image(const Pattern& p, int width, int height);

/// Writes the image as half-float RGBA OpenEXR, atomically (temporary file
/// renamed into place; nothing is left under path on failure).
bool write_pattern_exr(const std::string& path, const std::vector<float>& rgba, int width,
                       int height, std::string* error);

/// Writes encode_pattern(p) atomically.
bool write_pattern_file(const std::string& path, const Pattern& p, std::string* error);

FEATHERS_NAMESPACE_END
}  // namespace feathers
