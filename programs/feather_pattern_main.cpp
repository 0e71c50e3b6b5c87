// feather-pattern: one pigmentation-pattern simulation from a preset or a
// parameter file, written as an OpenEXR image in feather space and,
// optionally, as a pattern file of cells.
#include "feathers/core/version.h"
#include "feathers/pattern/pattern.h"
#include "feathers/pattern/tools.h"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  CLI::App app{
      "Runs the Clonal Mosaic (MCLONE) simulation of a pigmentation pattern on a feather's\n"
      "rest shape and writes the pattern as an image in feather space: x from the left\n"
      "vane's edge through the rachis to the right vane's edge, y the rachis parameter\n"
      "(tip at the top). Presets: eyespot, stripes, spots (docs/patterns.md).",
      "feather-pattern"};
  std::string input, output, cells;
  std::uint64_t seed = 1;
  int width = 256, height = 512, threads = 1;
  bool quiet = false;
  std::string view = "feather";
  app.add_option("input", input, "preset name (eyespot, stripes, spots) or parameter file (JSON)")
      ->required();
  app.add_option("-o,--output", output, "OpenEXR image to write (half RGBA)")->required();
  app.add_option("--cells", cells, "also write the pattern file (cells) for feather_detail");
  app.add_option("--seed", seed, "variation seed (default 1)");
  app.add_option("--width", width, "image width in pixels (default 256)")->check(CLI::Range(1, 16384));
  app.add_option("--height", height, "image height in pixels (default 512)")->check(CLI::Range(1, 16384));
  app.add_option("--threads", threads, "threads for the relaxation; the result does not depend on it")
      ->check(CLI::Range(1, 256));
  app.add_option("--view", view,
                 "feather: feather space (default); rest: the vane's rest shape seen from +z")
      ->check(CLI::IsMember({"feather", "rest"}));
  app.add_flag("-q,--quiet", quiet, "print no summary");
  app.set_version_flag("--version", std::string("feather-pattern ") + FEATHERS_VERSION_STRING);
  CLI11_PARSE(app, argc, argv);

  using namespace feathers;
  PatternSpec spec;
  std::string error;
  if (!load_pattern_spec(input, spec, &error)) {
    std::fprintf(stderr, "feather-pattern: error: %s\n", error.c_str());
    return 1;
  }
  const auto start = std::chrono::steady_clock::now();
  const PatternShape shape = pattern_shape(spec.vane);
  const Pattern pattern = simulate_pattern(spec.params, shape, seed, threads);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (pattern.cells.empty()) {
    std::fprintf(stderr, "feather-pattern: error: %s: the simulation left no cells\n", input.c_str());
    return 1;
  }
  if (!cells.empty() && !write_pattern_file(cells, pattern, &error)) {
    std::fprintf(stderr, "feather-pattern: error: %s\n", error.c_str());
    return 1;
  }
  const std::vector<float> image = view == "rest"
                                       ? render_pattern_rest_image(pattern, width, height)
                                       : render_pattern_image(pattern, width, height);
  if (!write_pattern_exr(output, image, width, height, &error)) {
    std::fprintf(stderr, "feather-pattern: error: %s\n", error.c_str());
    return 1;
  }
  if (!quiet) {
    std::size_t count[kMaxPatternTypes] = {};
    for (const PatternCell& c : pattern.cells) ++count[c.type];
    std::fprintf(stderr, "feather-pattern: %zu cells (", pattern.cells.size());
    for (std::size_t k = 0; k < pattern.colors.size(); ++k)
      std::fprintf(stderr, "%stype %zu: %zu", k ? ", " : "", k, count[k]);
    std::fprintf(stderr, ") in %.2f s; wrote %s%s%s\n", seconds, output.c_str(),
                 cells.empty() ? "" : " and ", cells.c_str());
  }
  return 0;
}
