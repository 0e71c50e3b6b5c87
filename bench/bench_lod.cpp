// What a renderer pays for the example creature at three distances, with
// feather_detail's level of detail and at full detail.
//
// The example's groom (examples/bird.groom.json, its own solvers) with its
// camera moved along its line of sight: to 0.65 of the groom's distance,
// where the bird fills the frame's width, then 4 and 10 times as far (a
// quarter and a tenth of that size on screen). At each distance frame 1 is written twice, as the
// groom has it and with every system's lod raised to 1e9 barbs per pixel
// (which keeps every barb whatever the detail, as RI_INFINITY does), and
// rendered by feather-preview's library through the real feather_detail.so
// with the skin check on. Printed per distance and mode: the procedurals
// subdivided, the curves they emitted, the preview's seconds (one thread),
// the creature's covered pixels and those where skin shows; and the LOD's
// curves and covered pixels against full detail's. Not a timing benchmark:
// a report, run by bench/run.sh.
//
//   bench_lod [--keep DIR]    (DIR: write the frames and images there)
#include "feathers/frames/generator.h"
#include "feathers/io/groom.h"
#include "feathers/preview/preview.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace feathers;

struct Result {
  std::size_t procedurals = 0, curves = 0, covered = 0, skin = 0;
  double seconds = 0.0;
};

Result run(const fs::path& dir, float distance, bool full) {
  Groom groom = read_groom(std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json");
  groom.camera_position =
      groom.camera_look_at + distance * (groom.camera_position - groom.camera_look_at);
  if (full)
    for (FeatherSystem& s : groom.systems) s.lod = 1e9f;
  fs::create_directories(dir);
  RibgenOptions options;
  options.out_dir = dir.string();
  const Generator gen(groom, options);
  if (gen.simulated()) gen.simulate(gen.simulation_start(), 1);
  gen.write_frame(1);

  preview::PreviewOptions view;
  view.procedural_path = fs::path(FEATHERS_DSO_PATH).parent_path().string();
  view.skin_check = true;
  preview::Image image;
  preview::PreviewStats stats;
  std::string error;
  const auto start = std::chrono::steady_clock::now();
  if (!preview::render_preview(gen.frame_file(1), view, image, stats, error)) {
    std::fprintf(stderr, "bench_lod: %s\n", error.c_str());
    std::exit(1);
  }
  Result r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.procedurals = stats.procedurals;
  r.curves = stats.curves;
  r.covered = stats.covered_pixels;
  r.skin = stats.skin_pixels;
  std::string png;
  preview::encode_png(image, png);
  if (FILE* f = std::fopen((dir / "preview.png").string().c_str(), "wb")) {
    std::fwrite(png.data(), 1, png.size(), f);
    std::fclose(f);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path keep;
  if (argc == 3 && std::strcmp(argv[1], "--keep") == 0) {
    keep = argv[2];
  } else if (argc != 1) {
    std::fprintf(stderr, "usage: bench_lod [--keep DIR]\n");
    return 2;
  }
  std::string tmp = (fs::temp_directory_path() / "bench-lod-XXXXXX").string();
  if (keep.empty() && !::mkdtemp(tmp.data())) {
    std::fprintf(stderr, "bench_lod: cannot make a temporary folder\n");
    return 1;
  }
  const fs::path root = keep.empty() ? fs::path(tmp) : keep;
  std::printf("distance,size,mode,procedurals,curves,preview_s,covered_px,skin_px\n");
  constexpr float kFill = 0.65f;  // of the groom's distance: the bird fills the frame
  const float distances[3] = {kFill, 4.0f * kFill, 10.0f * kFill};
  const char* sizes[3] = {"filling the frame", "a quarter", "a tenth"};
  for (int i = 0; i < 3; ++i) {
    for (const bool full : {false, true}) {
      const std::string name = std::to_string(i) + (full ? "_full" : "_lod");
      const Result r = run(root / name, distances[i], full);
      std::printf("%g,%s,%s,%zu,%zu,%.3f,%zu,%zu\n", distances[i], sizes[i], full ? "full" : "lod",
                  r.procedurals, r.curves, r.seconds, r.covered, r.skin);
      std::fflush(stdout);
    }
  }
  if (keep.empty()) fs::remove_all(root);
  return 0;
}
