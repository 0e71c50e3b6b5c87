// ribgen: per-frame RIB from an animation cache and a groom, or a job that
// has a render farm write them.
#include "feathers/core/version.h"
#include "feathers/frames/farm.h"
#include "feathers/frames/frames.h"
#include "feathers/frames/generator.h"
#include "feathers/io/frame_range.h"
#include "feathers/io/groom.h"
#include "feathers/io/paths.h"
#include "feathers/ri/procedural_host.h"

#include <CLI/CLI.hpp>
#include <glm/vector_relational.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <thread>

namespace {

using namespace feathers;

/// Whether a search path names a folder relative to the working folder
/// ('@' and '&' stand for the default and the previous value).
bool relative_entries(const std::string& path) {
  std::size_t from = 0;
  while (from <= path.size()) {
    const std::size_t colon = std::min(path.find(':', from), path.size());
    const std::string entry = path.substr(from, colon - from);
    if (!entry.empty() && entry[0] != '/' && entry != "@" && entry != "&") return true;
    from = colon + 1;
  }
  return false;
}

/// What ribgen's flags ask of a farm job.
struct FarmFlags {
  std::string engine, render_command, job_name, show, shot, user, facility;
  std::size_t chunk = 10;
  bool preview = false, submit = false;
};

/// Writes the farm job for the frames (and submits it with --submit).
int write_job(const Groom& groom, const std::string& groom_path, const RibgenOptions& options,
              int threads, const std::vector<int>& frames, bool reuse_dynamics, bool quiet,
              const FarmFlags& f) {
  const FarmEngine engine = parse_farm_engine(f.engine);
  const auto from_env = [](const std::string& flag, const char* variable) {
    const char* v = std::getenv(variable);
    return !flag.empty() || !v ? flag : std::string(v);
  };
  FarmRequest r;
  r.job_name = f.job_name;
  const std::string here = executable_folder();
  r.ribgen = here + "/ribgen";
  r.preview_program = here + "/feather-preview";
  if (f.preview && ::access(r.preview_program.c_str(), X_OK) != 0)
    throw InputError("--preview: feather-preview is not beside ribgen (" + r.preview_program + ")");
  r.groom_file = std::filesystem::absolute(groom_path).lexically_normal().string();
  r.working_folder = std::filesystem::current_path().string();
  r.options = options;
  r.options.out_dir = std::filesystem::absolute(options.out_dir).lexically_normal().string();
  r.threads = threads;
  r.frames = frames;
  r.chunk = f.chunk;
  r.simulate = !reuse_dynamics;
  r.render_command = f.render_command;
  r.preview = f.preview;
  r.show = from_env(f.show, "SHOW");
  r.shot = from_env(f.shot, "SHOT");
  r.user = from_env(f.user, "USER");
  r.facility = from_env(f.facility, "FACILITY");
  for (const auto& [flag, path] : {std::pair<const char*, const std::string&>{
                                       "--procedural-searchpath", options.procedural_searchpath},
                                   {"--shader-searchpath", options.shader_searchpath}})
    if (relative_entries(path))
      std::fprintf(stderr,
                   "ribgen: warning: %s '%s' names folders relative to the renderer's working "
                   "folder, which on a farm node is %s (Slurm) or wherever the engine starts "
                   "it; absolute folders are safer\n",
                   flag, path.c_str(), r.working_folder.c_str());
  const FarmJob job = build_farm_job(groom, r);
  const std::string file = write_farm_job(job, engine);
  std::string stages;
  for (const FarmStage& s : job.stages)
    stages += (stages.empty() ? "" : ", ") + s.name + " " + std::to_string(s.tasks.size());
  const std::string how = engine == FarmEngine::kSlurm     ? "sh " + file
                          : engine == FarmEngine::kTractor ? "tractor-spool " + file
                                                           : "OpenCue's opencue.api.launchSpec";
  if (!quiet)
    std::fprintf(stderr, "ribgen: wrote the %s job %s (tasks: %s); submit it with %s or --submit "
                 "(docs/farm.md)\n",
                 farm_engine_name(engine), file.c_str(), stages.c_str(), how.c_str());
  if (f.submit) submit_farm_job(file, engine);
  return 0;
}

std::string clock_text(double seconds) {
  const long s = long(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

/// Every flag of ribgen, as parsed.
struct Flags {
  std::string groom_path, frames_text, out_dir = ".", dso, procedural_searchpath,
      archive_searchpath;
  int threads = 0;
  bool stats = false, bake = false, absolute_dso = false, archives_only = false, quiet = false;
  bool reuse_dynamics = false, measure = false, simulate_only = false, reuse_patterns = false;
  bool procedural2 = false, runprogram = false;
  std::string procedural2_bound;
  std::vector<float> region;
  std::string shading, shadow_folder, shader_searchpath, renderer;
  bool shadows = false, deep_shadows = false;
  std::string rib_format = "ascii", rib_compression = "none";
  FarmFlags farm;
};

/// The input, the output and how feathers are called.
void add_output_flags(CLI::App& app, Flags& f) {
  app.add_option("groom", f.groom_path, "the groom (JSON)")->required()->check(CLI::ExistingFile);
  app.add_option("-f,--frames", f.frames_text,
                 "frames to write: 1-240, 1-240x2, 1,5,10-20 (default: the groom's frames)");
  app.add_option("-o,--out", f.out_dir, "output folder (created when missing)");
  app.add_option("-j,--threads", f.threads, "frames written at once (default: the cores there are)")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--stats", f.stats,
               "print one JSON object per frame on standard output (frame, feathers, skipped, "
               "procedurals, groups, bytes, seconds)");
  app.add_flag("--bake", f.bake,
               "also write NAME.####.baked.rib: every procedural expanded through feather_detail");
  app.add_option("--dso", f.dso, "the DSO as named in the RIB (default: feather_detail)");
  app.add_flag("--absolute-dso", f.absolute_dso,
               "name feather_detail by the absolute path of the one beside this program");
  app.add_flag("--procedural2", f.procedural2,
               "call feather_detail as Procedural2 \"DynamicLoad\" (RenderMan 21 and later) with "
               "\"string dsoname\", \"string payload\" and, for \"SimpleBound\", \"float[6] "
               "bound\" parameters, instead of Procedural \"DynamicLoad\"");
  app.add_option("--procedural2-bound", f.procedural2_bound,
                 "with --procedural2, the bounder: simple (\"SimpleBound\" and the bound "
                 "written, the default) or dso (\"DSOBound\": feather_detail's Bound gives it)")
      ->check(CLI::IsMember({"simple", "dso"}));
  app.add_flag("--runprogram", f.runprogram,
               "call the expansion as Procedural \"RunProgram\" [\"feather-runprogram\" "
               "\"<payload>\"] [bound], for renderers that run a helper program instead of "
               "loading a DSO");
  app.add_option("--procedural-searchpath", f.procedural_searchpath,
                 "write Option \"searchpath\" \"string procedural\" with this value");
  app.add_option("--archive-searchpath", f.archive_searchpath,
                 "the archive search path written in each frame (default: the output folder, "
                 "absolute)");
  app.add_flag("--archives-only", f.archives_only,
               "write only the archives and NAME.####.feathers.rib, for a scene that reads them");
  app.add_option("--rib-format", f.rib_format,
                 "the encoding of every RIB file written: ascii (the default) or binary "
                 "(RISpec 3.2 appendix C: requests by code, floats as IEEE bytes; smaller and "
                 "faster to parse, same requests and values)")
      ->check(CLI::IsMember({"ascii", "binary"}));
  app.add_option("--rib-compression", f.rib_compression,
                 "none (the default) or gzip: every RIB file written gzip-compressed, still "
                 "named .rib (renderers recognise gzip by its first bytes)")
      ->check(CLI::IsMember({"none", "gzip"}));
  app.add_flag("-q,--quiet", f.quiet, "no progress");
}

/// The simulation, the measures, shading and shadows.
void add_frame_flags(CLI::App& app, Flags& f) {
  app.add_flag("--reuse-dynamics", f.reuse_dynamics,
               "write frames from the simulated states already in the output folder (from an "
               "earlier run over the frames before them) instead of simulating again");
  app.add_flag("--reuse-patterns", f.reuse_patterns,
               "read the pattern files an earlier run wrote in the output folder "
               "(NAME.patterns/) instead of simulating them again");
  app.add_flag("--simulate-only", f.simulate_only,
               "only simulate the frames in order, saving the states in NAME.dynamics/ (and the "
               "pattern files), and write no frame: a farm's first task");
  app.add_flag("--measure", f.measure,
               "with --stats, also measure close pairs of expanded barbs (close_pairs_before, "
               "close_pairs_after) and the share of the skin they cover (skin_covered_before, "
               "skin_covered_after), and since the last frame the largest turn and twist of a "
               "feather, absolute and beyond the skin around it (max_rachis_turn_deg, "
               "max_twist_deg, max_skin_turn_deg, max_skin_twist_deg) and in creases "
               "(creased, max_crease_turn_deg, max_crease_chord_turn_deg, "
               "max_crease_chord_world_turn_deg): slow on large frames");
  app.add_option("--measure-region", f.region,
                 "with --measure, the turn, twist and crease measures count only the follicles "
                 "whose root on the rest shape lies in this box: XMIN YMIN ZMIN XMAX YMAX ZMAX")
      ->expected(6);
  app.add_option("--shading", f.shading,
                 "how the feathers, skin and lights are shaded: rsl (Surface \"feather\", the "
                 "default), ris (PxrMarschnerHair, RenderMan 21 and later) or none (the scene's "
                 "own), instead of the groom's shading.mode")
      ->check(CLI::IsMember({"rsl", "ris", "none"}));
  app.add_option("--renderer", f.renderer,
                 "the renderers the frames are for, where they disagree on display and shadow "
                 "driver names: any (the default: names every renderer knows), prman, 3delight "
                 "or aqsis, instead of the groom's renderer (docs/groom.md)")
      ->check(CLI::IsMember({"any", "prman", "3delight", "aqsis"}));
  app.add_flag("--shadows", f.shadows,
               "write a shadow pass per distant or spot light per frame, "
               "NAME.####.shadow_<light>.rib, and bind its map in the frame (RSL)");
  app.add_flag("--deep-shadows", f.deep_shadows,
               "with shadows, deep shadow maps (\"deepshad\") instead of depth maps");
  app.add_option("--shadow-folder", f.shadow_folder,
                 "the folder of the shadow maps as written in the RIB (default: the output "
                 "folder, absolute)");
  app.add_option("--shader-searchpath", f.shader_searchpath,
                 "write Option \"searchpath\" \"string shader\" with this value (where the "
                 "compiled feather and feather_skin shaders are)");
}

/// The farm job's flags, in a group of their own in --help.
void add_farm_flags(CLI::App& app, FarmFlags& farm) {
  const char* farm_group = "Farm (docs/farm.md)";
  app.add_option("--farm", farm.engine,
                 "write no frame but a job for this farm engine beside the output: "
                 "NAME.slurm.sh (slurm), NAME.cue.xml (opencue) or NAME.alf (tractor), with a "
                 "simulation task, the frames in chunks, and render and preview tasks; "
                 "docs/farm.md")
      ->group(farm_group);
  app.add_option("--chunk", farm.chunk, "with --farm, frames per chunk task (default 10)")
      ->group(farm_group);
  app.add_option("--render-cmd", farm.render_command,
                 "with --farm, a render task per frame running this command, every %s replaced "
                 "by the frame's RIB (and before it each shadow pass's), e.g. 'prman %s'; no "
                 "shell (name one: sh -c '...')")
      ->group(farm_group);
  app.add_flag("--preview", farm.preview,
               "with --farm, a task per frame rendering NAME.####.preview.exr and .png with "
               "feather-preview")
      ->group(farm_group);
  app.add_option("--job-name", farm.job_name,
                 "with --farm, the job's name (letters, digits, _ - .): NAME of the job file")
      ->group(farm_group);
  app.add_flag("--submit", farm.submit,
               "with --farm, submit the job with the engine's client (sbatch, tractor-spool, "
               "OpenCue's python3 opencue) and print its job ids")
      ->group(farm_group);
  app.add_option("--show", farm.show, "with --farm opencue, the show (default: $SHOW)")
      ->group(farm_group);
  app.add_option("--shot", farm.shot, "with --farm opencue, the shot (default: $SHOT)")
      ->group(farm_group);
  app.add_option("--user", farm.user, "with --farm opencue, the user (default: $USER)")
      ->group(farm_group);
  app.add_option("--facility", farm.facility,
                 "with --farm opencue, the facility (default: $FACILITY, else none)")
      ->group(farm_group);
}

/// The combinations of flags that make no sense; throws InputError naming
/// the flag.
void check_flags(const CLI::App& app, const Flags& f) {
  if (f.farm.engine.empty()) {
    for (const char* flag : {"--chunk", "--render-cmd", "--preview", "--job-name", "--submit",
                             "--show", "--shot", "--user", "--facility"})
      if (app.count(flag)) throw InputError(std::string(flag) + ": only with --farm");
  } else {
    parse_farm_engine(f.farm.engine);
    if (f.farm.job_name.empty()) throw InputError("--farm: name the job with --job-name");
    if (f.farm.chunk < 1) throw InputError("--chunk: a chunk holds at least 1 frame");
    for (const auto& [flag, on] : {std::pair<const char*, bool>{"--stats", f.stats},
                                   {"--measure", f.measure}, {"--simulate-only", f.simulate_only}})
      if (on)
        throw InputError(std::string(flag) +
                         ": not with --farm (the job's tasks write the frames)");
  }
  if (f.simulate_only && f.reuse_dynamics)
    throw InputError("--simulate-only: not with --reuse-dynamics (there would be nothing to do)");
  if (f.procedural2 && f.runprogram)
    throw InputError("--procedural2: not with --runprogram (each feather is called one way)");
  if (!f.procedural2_bound.empty() && !f.procedural2)
    throw InputError("--procedural2-bound: only with --procedural2");
  if (f.runprogram && f.bake)
    throw InputError("--bake: not with --runprogram (baking loads feather_detail.so; write "
                     "the frames with DynamicLoad or Procedural2 to bake them)");
}

/// The generator's options from the flags; throws InputError for a bad
/// --measure-region or a missing DSO.
RibgenOptions options_from(const Flags& f) {
  RibgenOptions options;
  if (f.procedural2) options.call = RibgenOptions::Call::kProcedural2;
  if (f.runprogram) options.call = RibgenOptions::Call::kRunProgram;
  options.procedural2_dso_bound = f.procedural2_bound == "dso";
  options.out_dir = f.out_dir;
  options.procedural_searchpath = f.procedural_searchpath;
  options.archive_searchpath = f.archive_searchpath;
  options.archives_only = f.archives_only;
  options.bake = f.bake;
  options.measure = f.measure;
  if (!f.region.empty()) {
    if (!f.measure) throw InputError("--measure-region: only with --measure");
    for (float v : f.region)
      if (!std::isfinite(v)) throw InputError("--measure-region: the box must be finite numbers");
    options.measure_region = true;
    options.region_lo = {f.region[0], f.region[1], f.region[2]};
    options.region_hi = {f.region[3], f.region[4], f.region[5]};
    if (!glm::all(glm::lessThanEqual(options.region_lo, options.region_hi)))
      throw InputError("--measure-region: each minimum must be at most its maximum");
  }
  options.shading_mode = f.shading;
  options.renderer = f.renderer;
  options.shadows = f.shadows;
  options.deep_shadows = f.deep_shadows;
  options.shadow_folder = f.shadow_folder;
  options.shader_searchpath = f.shader_searchpath;
  options.reuse_patterns = f.reuse_patterns;
  options.rib_format = f.rib_format == "binary" ? RibFormat::kBinary : RibFormat::kAscii;
  options.rib_compression =
      f.rib_compression == "gzip" ? RibCompression::kGzip : RibCompression::kNone;
  const std::string here = executable_folder();
  options.bake_procedural_path = here + "/../dso:" + here + "/../lib/feathers";
  if (!f.dso.empty()) options.dso = f.dso;
  if (f.absolute_dso) {
    const std::string found = ri::find_procedural("feather_detail", options.bake_procedural_path);
    if (found.empty()) throw InputError("--absolute-dso: feather_detail.so is not beside ribgen");
    options.dso = std::filesystem::absolute(found).lexically_normal().string();
  }
  return options;
}

/// The progress of a range on standard error (and the stats lines on
/// standard output), as write_frames reports it.
FrameRunOptions progress(const Flags& f, std::size_t frame_count, std::size_t& reported,
                         std::size_t& feathers, std::chrono::steady_clock::time_point& t0) {
  FrameRunOptions run;
  run.threads = f.threads;
  run.reuse_dynamics = f.reuse_dynamics;
  run.simulate_only = f.simulate_only;
  const bool tty = ::isatty(2), quiet = f.quiet, stats = f.stats;
  if (!quiet) {
    run.on_simulated = [tty](int frame) {
      if (!tty)
        std::fprintf(stderr, "ribgen: simulated frame %d\n", frame);
      else
        std::fprintf(stderr, "\rribgen: simulating frame %d ", frame);
    };
    run.on_simulation_done = [tty, &t0](int first, int last) {
      std::fprintf(stderr, "%sribgen: simulated frames %d to %d in %.2f s\n", tty ? "\n" : "",
                   first, last,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      t0 = std::chrono::steady_clock::now();
    };
  }
  // Reported in frame order, as frames complete.
  run.on_frame = [=, &reported, &feathers, &t0](const FrameStats& s) {
    ++reported;
    feathers += s.feathers;
    if (stats) std::printf("%s\n", stats_json(s).c_str());
    if (quiet) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double left = elapsed / double(reported) * double(frame_count - reported);
    if (tty) {
      const int width = 30, filled = int(width * reported / frame_count);
      std::fprintf(stderr, "\r[%s%s] %zu/%zu frames, %.0f feathers/s, %s left ",
                   std::string(std::size_t(filled), '#').c_str(),
                   std::string(std::size_t(width - filled), '.').c_str(), reported, frame_count,
                   elapsed > 0 ? double(feathers) / elapsed : 0.0, clock_text(left).c_str());
    } else {
      std::fprintf(stderr, "ribgen: frame %d: %zu feathers, %zu bytes, %.3f s (%zu/%zu)\n",
                   s.frame, s.feathers, s.bytes, s.seconds, reported, frame_count);
    }
  };
  return run;
}

/// What to do next, once the frames are written.
void print_next_steps(const Groom& groom, const Generator& gen, const Flags& f,
                      const std::vector<int>& frames) {
  std::fprintf(stderr, "ribgen: wrote %zu frames to %s, from %s to %s\n", frames.size(),
               f.out_dir.c_str(), gen.frame_file(frames.front()).c_str(),
               gen.frame_file(frames.back()).c_str());
  if (f.archives_only) return;
  const std::string where =
      f.procedural_searchpath.empty()
          ? std::string("put the folder holding feather_detail.so on the renderer's "
                        "procedural search path")
          : "the frames search \"" + f.procedural_searchpath +
                "\" for feather_detail.so, relative to the renderer's working folder";
  std::fprintf(stderr,
               "ribgen: render with any RenderMan renderer, e.g. prman %s; %s; compile "
               "the shaders %s and %s from shaders/ onto its shader search path "
               "(docs/shading.md)\n",
               gen.frame_file(frames.front()).c_str(), where.c_str(),
               groom.skin_surface.c_str(), groom.feather_surface.c_str());
}

/// Writes the frames of the flags' range (or only simulates them); the
/// exit status.
int write_range(const Groom& groom, const RibgenOptions& options, const Flags& f) {
  Generator gen(groom, options);
  std::string range = f.frames_text.empty() ? groom.frames : f.frames_text;
  if (range.empty())
    range = std::to_string(gen.cache().first_frame()) + "-" + std::to_string(gen.cache().last_frame());
  const std::vector<int> frames = parse_frame_range(range);

  if (f.simulate_only && !gen.simulated()) {
    if (!f.quiet)
      std::fprintf(stderr,
                   "ribgen: the groom has neither dynamics nor coherence: nothing to simulate\n");
    return 0;
  }
  if (!f.quiet) {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    const int workers = std::max(1, std::min(int(frames.size()), f.threads > 0 ? f.threads : int(cores)));
    std::fprintf(stderr, "ribgen: %s: %zu follicles, %zu frames, %d threads, into %s\n",
                 f.groom_path.c_str(), gen.follicles(), frames.size(), workers, f.out_dir.c_str());
  }
  std::size_t reported = 0, feathers = 0;
  auto t0 = std::chrono::steady_clock::now();
  const FrameRunOptions run = progress(f, frames.size(), reported, feathers, t0);
  std::string failure;
  try {
    write_frames(gen, frames, run);
  } catch (const std::exception& e) {
    failure = e.what();
  }
  if (f.stats) std::fflush(stdout);
  if (!f.quiet && ::isatty(2) && reported > 0) std::fprintf(stderr, "\n");
  if (!failure.empty()) {
    std::fprintf(stderr, "ribgen: error: %s\n", failure.c_str());
    return 1;
  }
  if (!f.simulate_only && !f.quiet) print_next_steps(groom, gen, f, frames);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Writes per-frame RIB for a feathered creature: NAME.####.rib with the scene and one\n"
      "DelayedReadArchive per group of feathers, each archive holding a Procedural\n"
      "\"DynamicLoad\" call to feather_detail per feather (or Procedural2 with --procedural2,\n"
      "or Procedural \"RunProgram\" to feather-runprogram with --runprogram). docs/groom.md\n"
      "describes the groom.\n"
      "With --farm, writes instead a job that a render farm (Slurm, OpenCue, Tractor) runs:\n"
      "a simulation, chunks of frames, renders and previews (docs/farm.md).",
      "ribgen"};
  Flags f;
  add_output_flags(app, f);
  add_frame_flags(app, f);
  add_farm_flags(app, f.farm);
  app.set_version_flag("--version", std::string("ribgen ") + FEATHERS_VERSION_STRING);
  CLI11_PARSE(app, argc, argv);

  try {
    check_flags(app, f);
    const Groom groom = read_groom(f.groom_path);
    const RibgenOptions options = options_from(f);
    std::error_code ec;
    std::filesystem::create_directories(f.out_dir, ec);
    if (ec) throw InputError(f.out_dir + ": cannot create the output folder: " + ec.message());
    if (f.farm.engine.empty()) return write_range(groom, options, f);
    const std::string range = f.frames_text.empty() ? groom.frames : f.frames_text;
    if (range.empty()) throw InputError("--farm: name the frames with --frames (the groom has none)");
    return write_job(groom, f.groom_path, options, f.threads, parse_frame_range(range),
                     f.reuse_dynamics, f.quiet, f.farm);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ribgen: error: %s\n", e.what());
    return 1;
  }
}
