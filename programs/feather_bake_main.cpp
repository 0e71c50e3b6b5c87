// feather-bake: expands the feather_detail procedurals of a RIB file into
// flat RIB, through the real DSO, as a renderer would see them.
#include "feathers/core/version.h"
#include "feathers/frames/bake.h"
#include "feathers/io/output_file.h"
#include "feathers/io/paths.h"

#include <CLI/CLI.hpp>


#include <cstdio>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  CLI::App app{
      "Expands every Procedural \"DynamicLoad\" and Procedural2 \"DynamicLoad\" of a RIB file\n"
      "(feather_detail or any other procedural DSO that calls only the Ri requests feathers\n"
      "implements) into flat RIB, subdividing each at the given detail, and checks what each\n"
      "emits against its bound (for Procedural2 \"DSOBound\", the DSO's Bound).\n"
      "ReadArchive and DelayedReadArchive files are inlined.",
      "feather-bake"};
  std::string input, output;
  float detail = 1.0e38f;
  std::string procedural_path;
  std::string archive_path;
  bool strict = false, quiet = false, keep_archives = false;
  app.add_option("input", input, "RIB file to read")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--output", output, "RIB file to write ('-' for standard output)")->required();
  app.add_option("--detail", detail,
                 "detail passed to Subdivide: the bound's area on screen in pixels "
                 "(default RI_INFINITY: every barb)")
      ->check(CLI::PositiveNumber);
  app.add_option("--procedural-path", procedural_path,
                 "colon-separated folders searched for DSOs named in the RIB "
                 "(default: beside this program)");
  app.add_option("--archive-path", archive_path, "colon-separated folders searched for archives");
  app.add_flag("--keep-archives", keep_archives, "copy ReadArchive requests instead of inlining");
  app.add_flag("--strict", strict,
               "exit non-zero when a procedural is not expanded, refuses its payload, makes a "
               "bad Ri call or emits geometry outside its bound");
  app.add_flag("-q,--quiet", quiet, "print no summary");
  app.set_version_flag("--version", std::string("feather-bake ") + FEATHERS_VERSION_STRING);
  CLI11_PARSE(app, argc, argv);

  feathers::BakeOptions options;
  options.detail = detail;
  const std::string here = feathers::executable_folder();
  options.procedural_path =
      procedural_path.empty() ? here + "/../dso:" + here + "/../lib/feathers" : procedural_path;
  options.archive_path = archive_path;
  options.inline_archives = !keep_archives;

  std::string rib, error;
  feathers::BakeStats stats;
  if (!feathers::bake_rib(input, options, rib, stats, error)) {
    std::cerr << "feather-bake: error: " << error << "\n";
    return 1;
  }
  for (const std::string& w : stats.warnings) std::cerr << "feather-bake: warning: " << w << "\n";
  if (output == "-") {
    std::fwrite(rib.data(), 1, rib.size(), stdout);
    if (std::fflush(stdout) != 0) {
      std::cerr << "feather-bake: error: cannot write standard output\n";
      return 1;
    }
  } else if (!feathers::write_file_atomically(output, rib, error)) {
    std::cerr << "feather-bake: error: " << error << "\n";
    return 1;
  }
  if (!quiet)
    std::cerr << "feather-bake: " << input << ": " << stats.procedurals_expanded
              << " procedurals expanded into " << stats.curves << " curves, "
              << stats.procedurals_kept << " kept, " << stats.procedurals_failed << " refused, "
              << stats.archives_inlined << " archives inlined, " << stats.outside_bound
              << " CVs outside their bound\n";
  const bool clean = stats.procedurals_kept == 0 && stats.procedurals_failed == 0 &&
                     stats.outside_bound == 0 && stats.warnings.empty();
  return strict && !clean ? 2 : 0;
}
