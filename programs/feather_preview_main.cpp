// feather-preview: renders a RIB frame through the real feather_detail DSO
// into an OpenEXR image (and a PNG on request), without a RenderMan renderer.
#include "feathers/core/version.h"
#include "feathers/io/output_file.h"
#include "feathers/io/paths.h"
#include "feathers/preview/preview.h"

#include <CLI/CLI.hpp>


#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

int main(int argc, char** argv) {
  CLI::App app{
      "Renders a RIB frame (as ribgen writes it) through the real feather_detail DSO, as a\n"
      "renderer would: DelayedReadArchive opened only when its bound reaches the screen,\n"
      "procedurals subdivided at the detail of their bound's area on screen, curves drawn\n"
      "as shaded ribbons. Writes an OpenEXR image (half RGBA) and, on request, a PNG.",
      "feather-preview"};
  std::string input, exr, png, procedural_path, archive_path, resolution;
  int samples = 0, threads = 1;
  bool quiet = false, skin_check = false;
  app.add_option("input", input, "RIB file to render")->required();
  app.add_option("-o,--output", exr, "OpenEXR image to write")->required();
  app.add_option("--png", png, "also write an 8-bit sRGB PNG");
  app.add_option("--procedural-searchpath", procedural_path,
                 "what '@' means in the RIB's procedural search path: colon-separated folders "
                 "searched for feather_detail.so (default: beside this program)");
  app.add_option("--archive-searchpath", archive_path,
                 "what '@' means in the RIB's archive search path");
  app.add_option("--resolution", resolution, "image size WxH, instead of the RIB's Format");
  app.add_option("--samples", samples,
                 "coverage samples per pixel (default: the RIB's PixelSamples, or 16)")
      ->check(CLI::Range(1, 256));
  app.add_option("--threads", threads, "rasterising threads, 0 for all cores (default 1)")
      ->check(CLI::Range(0, 256));
  app.add_flag("--skin-check", skin_check,
               "draw the skin (every primitive but curves) constant blue, unlit, and print the "
               "share of the creature's pixels (those with a covered sample) where it shows: "
               "more than half of a pixel's covered samples hit skin");
  app.add_flag("-q,--quiet", quiet, "print no summary (the skin check's line is still printed)");
  app.set_version_flag("--version", std::string("feather-preview ") + FEATHERS_VERSION_STRING);
  CLI11_PARSE(app, argc, argv);

  feathers::preview::PreviewOptions options;
  const std::string here = feathers::executable_folder();
  options.procedural_path =
      procedural_path.empty() ? here + "/../dso:" + here + "/../lib/feathers" : procedural_path;
  options.archive_path = archive_path;
  options.samples = samples;
  options.threads = threads;
  options.skin_check = skin_check;
  if (!resolution.empty()) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(resolution.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < 1 ||
        h < 1 || w > 16384 || h > 16384) {
      std::cerr << "feather-preview: error: --resolution: expected WxH (e.g. 1024x768), got \""
                << resolution << "\"\n";
      return 1;
    }
    options.width = w;
    options.height = h;
  }

  const auto start = std::chrono::steady_clock::now();
  feathers::preview::Image image;
  feathers::preview::PreviewStats stats;
  std::string error;
  const bool ok = feathers::preview::render_preview(input, options, image, stats, error);
  for (const std::string& w : stats.warnings)
    std::cerr << "feather-preview: warning: " << w << "\n";
  if (!ok) {
    std::cerr << "feather-preview: error: " << error << "\n";
    return 1;
  }
  std::string data;
  if (!feathers::preview::encode_exr(image, data, error) ||
      !feathers::write_file_atomically(exr, data, error)) {
    std::cerr << "feather-preview: error: " << error << "\n";
    return 1;
  }
  if (!png.empty()) {
    feathers::preview::encode_png(image, data);
    if (!feathers::write_file_atomically(png, data, error)) {
      std::cerr << "feather-preview: error: " << error << "\n";
      return 1;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!quiet) {
    char secs[32];
    std::snprintf(secs, sizeof secs, "%.2f", seconds);
    std::cerr << "feather-preview: " << input << ": " << image.width << "x" << image.height << ", "
              << stats.procedurals << " procedurals subdivided (" << stats.procedurals_culled
              << " off screen), " << stats.archives_opened << " archives read ("
              << stats.archives_culled << " off screen), " << stats.curves << " curves, "
              << stats.triangles << " triangles, " << secs << " s\n";
  }
  if (skin_check) {
    const double covered = double(stats.covered_pixels);
    char line[512];
    std::snprintf(line, sizeof line,
                  "skin check: bare skin shows in %.1f%% of the creature's pixels (%zu of %zu; a "
                  "pixel shows skin when more than half of its covered samples hit skin); on "
                  "average %.1f%% of a creature pixel's covered samples hit skin\n",
                  covered > 0 ? 100.0 * double(stats.skin_pixels) / covered : 0.0,
                  stats.skin_pixels, stats.covered_pixels, 100.0 * stats.skin_sample_fraction);
    std::cerr.flush();
    std::cout << line << std::flush;
  }
  return 0;
}
