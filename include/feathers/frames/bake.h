// Baking: expanding the procedurals of a RIB stream into flat RIB.
//
// feather-bake reads a scene, copies every request through the project's
// RibWriter, and replaces each Procedural "DynamicLoad" whose DSO it can load
// with what the DSO emits when subdivided at the given detail, captured by
// the stub Ri layer exactly as a renderer would receive it. ReadArchive and
// DelayedReadArchive files are read and inlined. Everything the DSO emits is
// checked against the bound written in the RIB.
#pragma once

#include "feathers/core/rib_writer.h"
#include "feathers/core/version.h"

#include <cstddef>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct BakeOptions {
  /// Detail passed to Subdivide (RI_INFINITY: everything).
  float detail = 1.0e38f;
  /// Where bare DSO names are searched ('@' in a RIB searchpath stands for it).
  std::string procedural_path;
  /// Where archives are searched before the including file's folder.
  std::string archive_path;
  /// Archives nested deeper than this are an error (a file including itself).
  int max_archive_depth = 16;
  /// Inline ReadArchive / DelayedReadArchive contents.
  bool inline_archives = true;
  /// The encoding of the baked RIB (the input may be either).
  RibFormat format = RibFormat::kAscii;
};

struct BakeStats {
  std::size_t requests = 0;
  std::size_t procedurals_expanded = 0;
  std::size_t procedurals_kept = 0;   ///< DSO not found or not loadable: copied as is
  std::size_t procedurals_failed = 0; ///< the DSO refused the payload
  std::size_t archives_inlined = 0;
  std::size_t curves = 0;
  /// CVs the DSO emitted outside the RIB bound of their Procedural, or of a
  /// DelayedReadArchive holding it (counted once per bound they leave).
  std::size_t outside_bound = 0;
  std::vector<std::string> warnings;  ///< "file:line: what"
};

/// Bakes the RIB file at input_path into out. False with error ("file:line:
/// what") on unreadable or malformed input; warnings go to stats.
bool bake_rib(const std::string& input_path, const BakeOptions& options, std::string& out,
              BakeStats& stats, std::string& error);

FEATHERS_NAMESPACE_END
}  // namespace feathers
