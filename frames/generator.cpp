#include "feathers/frames/generator.h"

#include "frame_rib.h"

#include "feathers/core/expand.h"
#include "feathers/core/hash.h"
#include "feathers/core/payload.h"
#include "feathers/core/rib_writer.h"
#include "feathers/core/scratch.h"
#include "feathers/frames/bake.h"
#include "feathers/frames/dynamics_cache.h"
#include "feathers/frames/shading_passes.h"
#include "feathers/io/frame_range.h"
#include "feathers/io/output_file.h"
#include "feathers/pattern/pattern.h"
#include "feathers/pattern/shape.h"
#include "feathers/pattern/tools.h"
#include "feathers/solvers/barb_solver.h"
#include "feathers/solvers/dynamics.h"
#include "feathers/solvers/grooming.h"
#include "feathers/solvers/interpenetration.h"
#include "feathers/solvers/skin_query.h"

#include <glm/geometric.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <map>
#include <thread>
#include <tuple>
#include <chrono>
#include <limits>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <optional>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// A feather system's follicles, split into spatial groups.
struct Generator::System {
  const FeatherSystem* groom = nullptr;
  int index = 0;
  std::vector<Follicle> follicles;
  std::vector<std::vector<int>> groups;  ///< follicle indices
  /// Absolute paths of the system's pattern files, one per variation; empty
  /// without a pattern.
  std::vector<std::string> patterns;
};

namespace {

/// Splits idx at the median of its longest axis until each part has at most
/// `size` follicles; parts come out in a fixed order.
void split_groups(const std::vector<glm::vec3>& pos, std::vector<int> idx, int size,
                  std::vector<std::vector<int>>& out) {
  if (idx.empty()) return;
  if (int(idx.size()) <= size) {
    out.push_back(std::move(idx));
    return;
  }
  Bounds b;
  for (int i : idx) b.add(pos[std::size_t(i)]);
  const glm::vec3 e = b.extent();
  const int axis = e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
  const std::size_t mid = idx.size() / 2;
  std::nth_element(idx.begin(), idx.begin() + std::ptrdiff_t(mid), idx.end(), [&](int a, int c) {
    const float pa = pos[std::size_t(a)][axis], pc = pos[std::size_t(c)][axis];
    return pa < pc || (pa == pc && a < c);
  });
  std::vector<int> lo(idx.begin(), idx.begin() + std::ptrdiff_t(mid));
  std::vector<int> hi(idx.begin() + std::ptrdiff_t(mid), idx.end());
  std::sort(lo.begin(), lo.end());
  std::sort(hi.begin(), hi.end());
  split_groups(pos, std::move(lo), size, out);
  split_groups(pos, std::move(hi), size, out);
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

std::string absolute(const std::string& path) {
  if (!path.empty() && path[0] == '/') return path;
  char buf[PATH_MAX];
  if (!::getcwd(buf, sizeof buf)) return path;
  std::string cwd = buf;
  return path == "." || path.empty() ? cwd : cwd + "/" + path;
}

/// The simulation seed of variation k of a system's pattern.
std::uint64_t pattern_seed(std::uint64_t system_seed, int k) {
  return mix64(mix64(system_seed) ^ std::uint64_t(k));
}

/// The variation (0 .. n-1) a feather takes, from its follicle id alone.
int pattern_variation(std::uint64_t follicle_id, std::size_t n) {
  return int(mix64(follicle_id ^ 0x7061747465726E73ull) % std::uint64_t(n));
}

/// Simulates each variation of the system's pattern (a preset name, or a
/// parameter file relative to the groom's folder) on the system's vane
/// shape, writes NAME.patterns/<system>_<k>.fpat in the output folder
/// (atomically, every run), and returns their absolute paths. With `reuse`,
/// reads the files an earlier run wrote there instead (each must load).
std::vector<std::string> make_patterns(const Groom& groom, const FeatherSystem& fs,
                                       std::size_t index, const std::string& out_dir, bool reuse) {
  if (fs.pattern.empty()) return {};
  const std::string key = groom.path + ": systems[" + std::to_string(index) + "].pattern";
  const std::string folder = absolute(out_dir) + "/" + groom.name + ".patterns";
  const auto path_of = [&](int k) {
    return folder + "/" + fs.name + "_" + std::to_string(k) + ".fpat";
  };
  if (reuse) {
    std::vector<std::string> paths;
    for (int k = 0; k < fs.pattern_variations; ++k) {
      paths.push_back(path_of(k));
      Pattern p;
      std::string error;
      if (!read_pattern_file(paths.back(), p, &error))
        throw InputError(key + ": reusing the pattern files of an earlier run: " + error);
    }
    return paths;
  }
  std::string source = fs.pattern;
  if (pattern_preset_json(source).empty() && source[0] != '/' && !groom.folder.empty())
    source = groom.folder + "/" + source;
  PatternSpec spec;
  std::string error;
  if (!load_pattern_spec(source, spec, &error)) throw InputError(key + ": " + error);
  const PatternShape shape = pattern_shape(fs.vane);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError(folder + ": cannot create the pattern folder: " + ec.message());
  // Variations on the cores there are, one each (a simulation's result does
  // not depend on its thread count).
  const int n = fs.pattern_variations;
  const std::size_t count = static_cast<std::size_t>(n);
  std::vector<std::string> paths(count), errors(count);
  std::atomic<int> next{0};
  const auto work = [&] {
    for (int k = next++; k < n; k = next++) {
      const std::size_t i = std::size_t(k);
      paths[i] = path_of(k);
      try {
        const Pattern p = simulate_pattern(spec.params, shape, pattern_seed(fs.seed, k));
        if (!write_pattern_file(paths[i], p, &errors[i]) && errors[i].empty())
          errors[i] = paths[i] + ": cannot write";
      } catch (const std::exception& e) {
        errors[i] = paths[i] + ": " + e.what();
      }
    }
  };
  const int workers = std::min(n, int(std::max(1u, std::thread::hardware_concurrency())));
  std::vector<std::thread> threads;
  for (int w = 1; w < workers; ++w) threads.emplace_back(work);
  work();
  for (std::thread& t : threads) t.join();
  for (const std::string& e : errors)
    if (!e.empty()) throw InputError(key + ": " + e);
  return paths;
}

void write_bound(RibWriter& rib, const Bounds& b) {
  const float v[6] = {b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z};
  rib.floats(v, 6);
}

/// One batch of feathers as the call options.call asks for.
void write_procedural_call(RibWriter& rib, const RibgenOptions& options, const std::string& payload,
                           const Bounds& b) {
  switch (options.call) {
    case RibgenOptions::Call::kDynamicLoad:
    case RibgenOptions::Call::kRunProgram: {
      const bool run = options.call == RibgenOptions::Call::kRunProgram;
      const char* args[2] = {(run ? options.runprogram : options.dso).c_str(), payload.c_str()};
      rib.request("Procedural").str(run ? "RunProgram" : "DynamicLoad").strings(args, 2);
      write_bound(rib, b);
      return;
    }
    case RibgenOptions::Call::kProcedural2: {
      const char* dso[1] = {options.dso.c_str()};
      const char* data[1] = {payload.c_str()};
      rib.request("Procedural2").str("DynamicLoad");
      rib.str(options.procedural2_dso_bound ? "DSOBound" : "SimpleBound");
      rib.str("string dsoname").strings(dso, 1).str("string payload").strings(data, 1);
      if (!options.procedural2_dso_bound) {
        rib.str("float[6] bound");
        write_bound(rib, b);
      }
      return;
    }
  }
}

/// World-to-camera for RenderMan's left-handed camera space (x right, y up,
/// z forward), as the row-vector matrix Transform takes.
void write_camera(RibWriter& rib, const Groom& g) {
  const glm::vec3 f = glm::normalize(g.camera_look_at - g.camera_position);
  glm::vec3 r = glm::cross(g.camera_up, f);
  r = glm::dot(r, r) > 1e-12f ? glm::normalize(r) : any_perpendicular(f);
  const glm::vec3 u = glm::cross(f, r);
  write_world_to_camera(rib, g.camera_position, r, u, f);
}

/// The beauty image, per RISpec 3.2: Display name type mode; Quantize
/// "rgba" one min max ditheramplitude (8-bit 255 0 255 0.5, 16-bit 65535 0
/// 65535 0.5, float 0 0 0 0: not quantised); Exposure gain gamma, always
/// written (1 1 for a linear image), so that the frame says what it asks
/// for whatever a renderer's own defaults. Options of this frame only: the
/// shadow passes, in files of their own, keep their depth unencoded.
void write_display(RibWriter& rib, const Groom& g, int frame) {
  const DisplaySettings& d = g.display;
  const std::string file = replace_all(replace_all(d.file, "NAME", g.name), "####", frame_digits(frame));
  rib.request("Display").str(file).str(display_driver(d.driver, g.renderer, nullptr)).str(d.mode);
  using Q = DisplaySettings::Quantize;
  const int one = d.quantize == Q::k8Bit ? 255 : d.quantize == Q::k16Bit ? 65535 : 0;
  rib.request("Quantize").str("rgba").num(one).num(0).num(one).num(one > 0 ? 0.5f : 0.0f);
  rib.request("Exposure").num(1.0f).num(d.gamma);
}


/// The skin queries of the motion samples of the last frame a thread wrote,
/// and the generator they belong to: the next frame of the same mesh refits
/// them (SkinQuery::refit: the same answers as new ones) instead of
/// building its topology and hierarchy again.
struct KeptSkins {
  std::uint64_t key = 0;
  std::vector<SkinQuery> skins;
};

/// The text of a frame's group archives (one at a time) and of its main
/// file, kept per thread from one frame to the next: a frame's main file
/// holds the whole skin, megabytes that would otherwise be grown, copied and
/// faulted in again every frame.
struct KeptText {
  std::string group, main;
};

std::uint64_t next_skin_key() {
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1);
}

}  // namespace

Generator::Generator(const Groom& groom, const RibgenOptions& options)
    : groom_(groom), options_(options), skin_key_(next_skin_key()) {
  // The renderer family must have a name for every driver the frames write.
  if (!options_.renderer.empty() && !parse_renderer_family(options_.renderer, groom_.renderer))
    throw InputError("renderer \"" + options_.renderer +
                     "\": expected any, prman, 3delight or aqsis");
  std::string why;
  if (groom_.header.empty() && display_driver(groom_.display.driver, groom_.renderer, &why).empty())
    throw InputError(groom_.path + ": display.driver: " + why);
  const bool shadows = groom_.shadows.enabled || options_.shadows;
  if (shadows &&
      shadow_display(groom_.shadows.deep || options_.deep_shadows, groom_.renderer, &why).driver.empty())
    throw InputError(groom_.path + ": shadows: " + why);
  if (!groom_.obj_sequence.empty())
    cache_ = AnimationCache::obj_sequence(groom_.obj_sequence, groom_.rest_frame);
  else
    cache_ = AnimationCache::pc2(groom_.rest_obj, groom_.pc2);
  const Mesh& mesh = cache_->rest();
  if (mesh.triangles.empty()) throw InputError(groom_.path + ": the cache's mesh has no faces");
  // Follicles are placed on the rest frame's shape.
  Mesh rest = mesh;
  rest.points = cache_->positions(groom_.rest_frame);
  for (std::size_t i = 0; i < groom_.systems.size(); ++i) {
    System s;
    s.groom = &groom_.systems[i];
    s.index = int(i);
    s.patterns = make_patterns(groom_, *s.groom, i, options_.out_dir, options_.reuse_patterns);
    s.follicles = place_follicles(rest, *s.groom, int(i));
    std::vector<glm::vec3> pos;
    pos.reserve(s.follicles.size());
    for (const Follicle& f : s.follicles) pos.push_back(follicle_position(rest, rest.points, f));
    std::vector<int> idx(s.follicles.size());
    std::iota(idx.begin(), idx.end(), 0);
    split_groups(pos, std::move(idx), groom_.group_size, s.groups);
    systems_.push_back(std::move(s));
  }
  // The skin around each follicle, a feather's length across, whose turn
  // coherence and the crease measure take out.
  {
    std::vector<glm::vec3> centres;
    std::vector<float> radii;
    for (const System& sys : systems_)
      for (const Follicle& fol : sys.follicles) {
        centres.push_back(follicle_position(rest, rest.points, fol));
        const GroomValues v = groom_values(*sys.groom, fol.uv);
        radii.push_back(v.length);
        layers_.push_back(v.layer);
      }
    if (!centres.empty()) patches_ = skin_patches(rest.points, centres, radii);
    patch_scales_ = radii;
    rest_roots_ = centres;
    rest_points_ = rest.points;
    rest_normals_ = vertex_normals(mesh, rest_points_);
    // A vertex is bare when the bare map says so at every corner it has.
    if (groom_.bare && mesh.has_uvs() && mesh.polygon_uvs.size() == mesh.polygon_vertices.size()) {
      std::vector<std::uint8_t> any(mesh.points.size(), 0), all(mesh.points.size(), 1);
      for (std::size_t c = 0; c < mesh.polygon_vertices.size(); ++c) {
        const std::size_t v = std::size_t(mesh.polygon_vertices[c]);
        const bool bare = groom_.bare->sample(mesh.uvs[std::size_t(mesh.polygon_uvs[c])]).r >= 0.5f;
        any[v] = 1;
        if (!bare) all[v] = 0;
      }
      bare_vertices_.resize(mesh.points.size());
      for (std::size_t v = 0; v < bare_vertices_.size(); ++v) bare_vertices_[v] = any[v] && all[v];
    }
    if (groom_.solvers.slide) {
      for (const System& sys : systems_)
        for (const Follicle& fol : sys.follicles)
          rest_frames_.push_back(skin_frame(mesh, rest_points_, rest_normals_, fol));
    }
  }
  if (options_.archive_searchpath.empty()) options_.archive_searchpath = absolute(options_.out_dir);
}

Generator::~Generator() = default;

SkinFrame Generator::follicle_frame(std::size_t n, const Follicle& fol,
                                    const std::vector<glm::vec3>& points,
                                    const std::vector<glm::vec3>& normals) const {
  const SkinFrame local = skin_frame(cache_->rest(), points, normals, fol);
  if (!groom_.solvers.slide || n >= rest_frames_.size()) return local;
  const glm::mat3 r =
      patch_rotation(rest_points_, rest_normals_, points, normals, patches_[n], patch_scales_[n]);
  return slid_frame(local, rest_frames_[n], r);
}

std::vector<glm::vec3> Generator::positions_at(int frame, float offset) const {
  if (offset == 0.0f) return cache_->positions(frame);
  // Between cached frames the skin moves linearly.
  const double t = double(frame) + double(offset);
  const int f0 = int(std::floor(t));
  const float a = float(t - double(f0));
  std::vector<glm::vec3> p0 = cache_->positions(std::max(f0, cache_->first_frame()));
  if (a == 0.0f || f0 + 1 > cache_->last_frame() || f0 < cache_->first_frame()) return p0;
  const std::vector<glm::vec3> p1 = cache_->positions(f0 + 1);
  for (std::size_t i = 0; i < p0.size(); ++i) p0[i] += a * (p1[i] - p0[i]);
  return p0;
}

bool simulates(const Groom& groom) {
  return groom.solvers.dynamics.enabled || groom.solvers.coherence;
}

bool Generator::simulated() const { return simulates(groom_); }

int Generator::simulation_start() const {
  if (!groom_.frames.empty()) return parse_frame_range(groom_.frames).front();
  return cache_->first_frame();
}

std::string Generator::state_file(int frame) const {
  return options_.out_dir + "/" + groom_.name + ".dynamics/" + groom_.name + "." + frame_digits(frame) +
         ".state";
}

void Generator::simulate(int first, int last, const std::function<void(int)>& on_frame) const {
  const Mesh& mesh = cache_->rest();
  const SolverSettings& solvers = groom_.solvers;
  RachisDynamics dynamics(solvers.dynamics);
  std::vector<std::uint64_t> ids;
  std::vector<Cubic3> targets;
  std::vector<float> stiffness;
  std::vector<SkinFrame> previous;  // the coherent frames of the last frame
  std::vector<glm::vec3> previous_patch;  // the normals of the skin around them
  std::error_code ec;
  std::filesystem::create_directories(options_.out_dir + "/" + groom_.name + ".dynamics", ec);
  if (ec) throw InputError(options_.out_dir + ": cannot create the dynamics folder: " + ec.message());
  for (int frame = first; frame <= last; ++frame) {
    const std::vector<glm::vec3> points = cache_->positions(frame);
    const std::vector<glm::vec3> normals = vertex_normals(mesh, points);
    ids.clear();
    targets.clear();
    stiffness.clear();
    std::size_t n = 0;
    for (const System& sys : systems_) {
      for (const Follicle& fol : sys.follicles) {
        SkinFrame skin = follicle_frame(n, fol, points, normals);
        // The frame may turn only so far from the last frame's, carried by
        // the skin around it: a part that turns whole turns its feathers
        // with it, while a crease within the skin is slowed.
        const glm::vec3 patch = patch_normal(normals, patches_[n]);
        if (solvers.coherence && previous.size() > n)
          skin = coherent_frame(carried_frame(previous[n], previous_patch[n], patch), skin,
                                solvers.max_turn);
        if (previous.size() <= n) {
          previous.resize(n + 1);
          previous_patch.resize(n + 1);
        }
        previous_patch[n] = patch;
        previous[n++] = skin;
        const GroomValues v = groom_values(*sys.groom, fol.uv);
        ids.push_back(fol.id);
        targets.push_back(groom_rachis(skin, std::max(v.length, Limits::kMinRachisLength),
                                       v.inclination, v.polar, v.curvature));
        stiffness.push_back(v.stiffness);
      }
    }
    const int steps = frame == first && solvers.dynamics.enabled ? 1 + solvers.preroll : 1;
    for (int k = 0; k < steps; ++k)
      dynamics.step(ids, targets, stiffness, 1.0f / solvers.dynamics.frame_rate);
    dynamics.set_frame(frame);
    save_dynamics(dynamics, state_file(frame));
    if (on_frame) on_frame(frame);
  }
}

std::size_t Generator::follicles() const {
  std::size_t n = 0;
  for (const System& s : systems_) n += s.follicles.size();
  return n;
}

std::vector<std::vector<Follicle>> Generator::follicle_lists() const {
  std::vector<std::vector<Follicle>> out;
  out.reserve(systems_.size());
  for (const System& s : systems_) out.push_back(s.follicles);
  return out;
}

std::string Generator::frame_file(int frame) const {
  return options_.out_dir + "/" + groom_.name + "." + frame_digits(frame) + ".rib";
}

void Generator::Turns::add_to(FrameStats& st) const {
  st.max_rachis_turn_deg = turn;
  st.max_twist_deg = twist;
  st.max_skin_turn_deg = skin_turn;
  st.max_skin_twist_deg = skin_twist;
  st.max_crease_turn_deg = crease;
  st.max_crease_chord_turn_deg = crease_chord;
  st.max_crease_chord_world_turn_deg = crease_chord_world;
  st.creased = creased;
}

Generator::Turns Generator::turns_since_last_frame(
    int frame, const std::vector<std::vector<Feather>>& feathers) const {
  const Mesh& mesh = cache_->rest();
  std::vector<Cubic3> before, now;
  std::vector<glm::vec3> before_up, now_up;
  for (std::size_t s = 0; s < systems_.size(); ++s)
    for (const Feather& f : feathers[s]) {
      now.push_back(f.poses[0].rachis);
      now_up.push_back(f.poses[0].skin_normal);
    }
  Turns turns;
  if (frame - 1 < cache_->first_frame()) return turns;
  const std::vector<glm::vec3> p0 = cache_->positions(frame - 1);
  const std::vector<glm::vec3> n0 = vertex_normals(mesh, p0);
  const std::vector<glm::vec3> p1 = cache_->positions(frame);
  const std::vector<glm::vec3> n1 = vertex_normals(mesh, p1);
  std::vector<Cubic3> carried_before;  // as the skin around carried them
  std::vector<glm::vec3> carried_up;
  std::vector<std::uint8_t> inside;  // whether each follicle is measured
  auto measured = [&](std::size_t i) {
    if (!options_.measure_region) return true;
    const glm::vec3& p = rest_roots_[i];
    return glm::all(glm::greaterThanEqual(p, options_.region_lo)) &&
           glm::all(glm::lessThanEqual(p, options_.region_hi));
  };
  if (simulated() && !std::filesystem::exists(state_file(frame - 1))) return turns;
  const RachisDynamics prev =
      simulated() ? load_dynamics(state_file(frame - 1)) : RachisDynamics();
  std::size_t n = 0;
  for (const System& sys : systems_)
    for (const Follicle& fol : sys.follicles) {
      const SkinFrame skin = follicle_frame(n, fol, p0, n0);
      before_up.push_back(skin.normal);
      if (simulated()) {
        const std::size_t i = prev.find(fol.id);
        if (i == RachisDynamics::npos) return Turns{};
        before.push_back(groom_.solvers.dynamics.enabled ? prev.rachis(i) : prev.target(i));
      } else {
        const GroomValues v = groom_values(*sys.groom, fol.uv);
        before.push_back(groom_rachis(skin, v.length, v.inclination, v.polar, v.curvature));
      }
      const bool in = n < now.size() && measured(n);
      inside.push_back(in ? 1 : 0);
      // Beyond the skin around it: the last frame's feather carried by the
      // rotation of that skin, against this frame's.
      if (n < now.size()) {
        const glm::mat3 r =
            patch_rotation(p0, n0, p1, n1, patches_[n], patch_scales_[n]);
        const glm::vec3 t0 = r * bezier_unit_tangent(before.back(), 0.0f);
        const glm::vec3 t1 = bezier_unit_tangent(now[n], 0.0f);
        if (in) turns.skin_turn = std::max(turns.skin_turn, double(degrees_between(t0, t1)));
        carried_before.push_back({before.back()[0], before.back()[0] + t0, before.back()[0] + t0,
                                  before.back()[0] + t0});
        carried_up.push_back(r * skin.normal);
      }
      // In a crease the skin turns more than the skin around it lets it:
      // the rachis turn there, the turn of the skin around it taken out.
      if (in) {
        const glm::vec3 from = patch_normal(n0, patches_[n]), to = patch_normal(n1, patches_[n]);
        const glm::vec3 expected = carried(skin.normal, from, to);
        if (degrees_between(expected, now_up[n]) > groom_.solvers.max_turn) {
          ++turns.creased;
          const glm::vec3 t0 = carried(bezier_unit_tangent(before[n], 0.0f), from, to);
          const glm::vec3 t1 = bezier_unit_tangent(now[n], 0.0f);
          turns.crease = std::max(turns.crease, double(degrees_between(t0, t1)));
          // The whole feather: its chord, root to tip.
          const glm::vec3 c0 = carried(before[n][3] - before[n][0], from, to);
          const glm::vec3 c1 = now[n][3] - now[n][0];
          const float lc = glm::length(c0) * glm::length(c1);
          if (lc > 0.0f && std::isfinite(lc)) {
            turns.crease_chord = std::max(turns.crease_chord, double(degrees_between(c0, c1)));
            // And in the world, the skin's own turn left in.
            turns.crease_chord_world = std::max(
                turns.crease_chord_world, double(degrees_between(before[n][3] - before[n][0], c1)));
          }
        }
      }
      ++n;
    }
  if (before.size() != now.size() || carried_before.size() != now.size()) return turns;
  // Only the measured follicles.
  auto keep = [&](auto& v) {
    std::size_t out = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (inside[i]) v[out++] = v[i];
    v.resize(out);
  };
  keep(before);
  keep(before_up);
  keep(now);
  keep(now_up);
  keep(carried_before);
  keep(carried_up);
  turns.turn = max_turn_degrees_between(before, now);
  turns.twist = max_twist_degrees_between(before, before_up, now, now_up);
  turns.skin_twist = max_twist_degrees_between(carried_before, carried_up, now, now_up);
  return turns;
}

// The stages of a frame (Generator::Frame) and what they pass on.

namespace {

/// Seconds between laps of a frame's stages.
class Stopwatch {
 public:
  /// Seconds since the last lap (or the start).
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - since_).count();
    since_ = now;
    return s;
  }
  /// Seconds since the start.
  double total() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), since_ = start_;
};

/// The skin at each of a frame's motion samples (one without motion blur).
struct Samples {
  std::vector<float> times;  ///< offsets from the frame
  std::vector<std::vector<glm::vec3>> points, normals;
};

/// A frame's feathers: per system, one per follicle.
using Feathers = std::vector<std::vector<Feather>>;

/// The simulated rachises of a frame (dynamics or coherence): those of the
/// frame's state and, between frames (motion samples), interpolated between
/// the states around them. Each state file is read once.
class SimulatedRachises {
 public:
  SimulatedRachises(const Generator& generator, int frame) : generator_(generator), frame_(frame) {}

  /// Follicle id's rachis at frame + offset.
  Cubic3 at(std::uint64_t id, float offset) {
    const double t = double(frame_) + double(offset);
    int f0 = int(std::floor(t));
    float a = float(t - double(f0));
    // Before the simulation began: its first state.
    if (a > 0.0f && !std::filesystem::exists(generator_.state_file(f0))) {
      ++f0;
      a = 0.0f;
    }
    Cubic3 r = rachis(state(f0), id);
    if (a > 0.0f && std::filesystem::exists(generator_.state_file(f0 + 1))) {
      const Cubic3 r1 = rachis(state(f0 + 1), id);
      for (int j = 0; j < 4; ++j) r[std::size_t(j)] += a * (r1[std::size_t(j)] - r[std::size_t(j)]);
    }
    return r;
  }

 private:
  const RachisDynamics& state(int f) {
    auto it = states_.find(f);
    if (it == states_.end()) {
      const std::string file = generator_.state_file(f);
      if (!std::filesystem::exists(file))
        throw InputError(file + ": no simulated state for frame " + std::to_string(f) +
                         " (run ribgen over the frames from " +
                         std::to_string(generator_.simulation_start()) +
                         " without --reuse-dynamics)");
      it = states_.emplace(f, load_dynamics(file)).first;
    }
    return it->second;
  }

  Cubic3 rachis(const RachisDynamics& s, std::uint64_t id) const {
    const std::size_t i = s.find(id);
    if (i == RachisDynamics::npos)
      throw InputError(generator_.state_file(int(s.frame())) + ": follicle " + std::to_string(id) +
                       " is not in the simulated state (the groom changed since: simulate again)");
    return generator_.groom().solvers.dynamics.enabled ? s.rachis(i) : s.target(i);
  }

  const Generator& generator_;
  const int frame_;
  std::map<int, RachisDynamics> states_;
};

/// The skin queries of a frame's motion samples: those the thread kept from
/// its last frame refit when it was of the same generator (key), else built
/// anew.
const std::vector<SkinQuery>& fit_skins(KeptSkins& kept, std::uint64_t key, const Mesh& mesh,
                                        const Samples& samples) {
  std::vector<SkinQuery>& skins = kept.skins;
  const bool refit = kept.key == key && skins.size() == samples.times.size();
  kept.key = 0;  // none is usable until all are built or refit (either may throw)
  if (!refit) skins.clear();
  for (std::size_t k = 0; k < samples.times.size(); ++k)
    if (refit)
      skins[k].refit(samples.points[k], samples.normals[k]);
    else
      skins.emplace_back(mesh, samples.points[k], samples.normals[k]);
  kept.key = key;
  return skins;
}

/// The barb solver over a frame's feathers, numbered over the systems in
/// order, against the skin of each motion sample. With `memorize`, keeps
/// what it found of each feather and sample for interpenetration, which
/// solves again every feather it moves: the CVs it left where they were are
/// not queried again.
class BarbSolving {
 public:
  /// split: per feather, whether its barbs reach the renderer split for its
  /// system's pattern.
  BarbSolving(const std::vector<SkinQuery>& skins, float skin_offset,
              std::vector<std::uint8_t> split, bool memorize)
      : skins_(skins), skin_offset_(skin_offset), split_(std::move(split)) {
    if (memorize) memos_.resize(split_.size() * skins_.size());
  }

  /// The control barbs of sample k of feather i out of that sample's skin,
  /// at the offset its rachis sets now.
  void solve_sample(Feather& f, std::size_t i, std::size_t k) {
    Feather one = f;
    one.poses = {f.poses[k]};
    solve_barbs(one, skins_[k], offset(f),
                memos_.empty() ? nullptr : &memos_[i * skins_.size() + k]);
    f.poses[k] = one.poses[0];
  }

  /// Every CV the DSO emits of feather i (of sample `only`, or of all) out
  /// of the skin (feathers::solve_emitted); returns the CVs left inside.
  std::size_t solve_emitted(Feather& f, std::size_t i, int only = -1, int sparse = 0) const {
    return feathers::solve_emitted(f, skins_.data(), skins_.size(), offset(f), split_[i] != 0, only,
                                   sparse)
        .inside_after;
  }

  /// The CVs the DSO emits of feather i inside the skin.
  std::size_t count_inside(const Feather& f, std::size_t i) const {
    return count_emitted_inside(f, skins_.data(), skins_.size(), split_[i] != 0);
  }

 private:
  float offset(const Feather& f) const {
    return skin_offset_ * bezier_arc_length(f.poses[0].rachis);
  }

  const std::vector<SkinQuery>& skins_;
  const float skin_offset_;
  const std::vector<std::uint8_t> split_;
  std::vector<BarbSolverMemo> memos_;  ///< per feather and sample
};

/// What the barb solver's first pass left.
struct FirstBarbs {
  /// With measure (else -1): the CVs the DSO emits inside the skin, as groomed.
  long long inside_before = -1;
  /// With interpenetration: per feather, the CVs its emitted solve left inside.
  std::vector<std::size_t> left_inside;
};

/// The barb solver's first pass: every feather's control barbs at every
/// sample; with `emitted` (interpenetration on, which starts from feathers
/// out of the skin as the DSO grows them, so that its layers are not undone
/// by the last word) every CV the DSO emits too. With `measure`, the CVs
/// emitted inside the skin are counted first.
FirstBarbs solve_control_barbs(Feathers& feathers, BarbSolving& solver, bool measure,
                               bool emitted) {
  FirstBarbs out;
  if (measure) out.inside_before = 0;
  std::size_t i = 0;
  for (std::vector<Feather>& system_feathers : feathers)
    for (Feather& f : system_feathers) {
      if (measure) out.inside_before += (long long)solver.count_inside(f, i);
      for (std::size_t k = 0; k < f.poses.size(); ++k) solver.solve_sample(f, i, k);
      if (emitted) out.left_inside.push_back(solver.solve_emitted(f, i));
      ++i;
    }
  return out;
}

/// The last word: every CV the DSO will emit at full detail, interpolated
/// barbs included, out of the skin of its sample; a feather that
/// interpenetration did not move (`moved`, per feather; empty: every
/// feather moved) is as the first pass left it. Returns the CVs left inside.
std::size_t solve_emitted_cvs(Feathers& feathers, const BarbSolving& solver,
                              const FirstBarbs& first, const std::vector<std::uint8_t>& moved) {
  std::size_t inside = 0, i = 0;
  for (std::vector<Feather>& system_feathers : feathers)
    for (Feather& f : system_feathers) {
      inside += i < moved.size() && !moved[i] ? first.left_inside[i] : solver.solve_emitted(f, i);
      ++i;
    }
  return inside;
}

/// Every system's feathers in one list, the systems in order.
std::vector<Feather> all_feathers(const Feathers& feathers) {
  std::vector<Feather> all;
  for (const std::vector<Feather>& system_feathers : feathers)
    all.insert(all.end(), system_feathers.begin(), system_feathers.end());
  return all;
}

/// What interpenetration did.
struct Interpenetrated {
  std::size_t close_before = 0, close_after = 0;  ///< probes too close to a feather on top
  /// Per feather: whether interpenetration moved it (solved its barbs again).
  std::vector<std::uint8_t> moved;
};

/// Interpenetration over the feathers of every system together (layers: per
/// feather, its system's layer), with the barb solver, when on, after every
/// round's moves: a barb turned into the skin comes back out, and the next
/// round lifts the one on top instead.
Interpenetrated interpenetrate(Feathers& feathers, const SolverSettings& solvers,
                               const std::vector<float>& layers, BarbSolving* barbs) {
  std::vector<Feather> all = all_feathers(feathers);
  InterpenetrationOptions io = default_options(all);
  if (solvers.interpenetration_gap > 0.0f) io.gap = solvers.interpenetration_gap;
  io.iterations = solvers.interpenetration_iterations;
  io.sheet_barbs = solvers.interpenetration_sheet_barbs;
  io.layers = layers;
  io.max_lift = solvers.interpenetration_max_lift;
  io.max_barb_turn = solvers.interpenetration_max_barb_turn;
  Interpenetrated out;
  out.moved.assign(all.size(), 0);
  if (barbs)
    io.constrain = [&](Feather& f, std::size_t k) {
      const std::size_t i = std::size_t(&f - all.data());
      out.moved[i] = 1;
      barbs->solve_sample(f, i, k);
      barbs->solve_emitted(f, i, int(k), io.sheet_barbs);
    };
  const InterpenetrationStats is = resolve_interpenetration(all, io);
  out.close_before = is.close_before;
  out.close_after = is.close_after;
  std::size_t i = 0;
  for (std::vector<Feather>& system_feathers : feathers)
    for (Feather& f : system_feathers) f = std::move(all[i++]);
  return out;
}

/// The skin that the coverage measure counts: its vertices that are not
/// bare and not inside the skin (buried in another shell of it, as where a
/// wing's root sinks into the body), at the first sample; and how far a
/// vane covers it: the longest rachis.
struct Coverage {
  std::vector<glm::vec3> points, normals;
  float reach = 0.0f;
};

/// skin: the first sample's query, or null to build one. bare: per vertex,
/// whether the groom's bare map marks it (empty: none).
Coverage coverage(const Mesh& mesh, const Samples& samples, const SkinQuery* skin,
                  const std::vector<std::uint8_t>& bare, const Feathers& feathers) {
  Coverage c;
  for (const std::vector<Feather>& system_feathers : feathers)
    for (const Feather& f : system_feathers)
      if (!f.poses.empty())
        c.reach = std::max(c.reach, glm::length(f.poses[0].rachis[3] - f.poses[0].rachis[0]));
  std::optional<SkinQuery> own;
  if (!skin) skin = &own.emplace(mesh, samples.points[0], samples.normals[0]);
  for (std::size_t i = 0; i < samples.points[0].size(); ++i) {
    if (i < bare.size() && bare[i]) continue;
    if (skin->inside(samples.points[0][i])) continue;
    c.points.push_back(samples.points[0][i]);
    c.normals.push_back(samples.normals[0][i]);
  }
  return c;
}

/// The measures on the vanes (measure_vanes): barb segments piercing
/// another feather's vane, and the fraction of the counted skin covered.
struct Vanes {
  long long close_pairs = 0;
  double covered = 0.0;
};

Vanes vane_measures(const Feathers& feathers, const Coverage& c) {
  const VaneMeasures m = measure_vanes(all_feathers(feathers), c.points, c.normals, c.reach);
  return {(long long)m.close_pairs,
          c.points.empty() ? 0.0 : double(m.covered) / double(c.points.size())};
}

/// What solving a frame found, FrameStats' fields of the same names.
struct Solved {
  long long cvs_inside_skin_before = -1;
  std::size_t cvs_inside_skin_after = 0;
  std::size_t close_probes_before = 0, close_probes_after = 0;
  Vanes before{-1, -1.0}, after{-1, -1.0};
  double seconds_barbs = 0.0, seconds_interpenetration = 0.0, seconds_measure = 0.0;

  void add_to(FrameStats& st) const {
    st.cvs_inside_skin_before = cvs_inside_skin_before;
    st.cvs_inside_skin_after = cvs_inside_skin_after;
    st.close_probes_before = close_probes_before;
    st.close_probes_after = close_probes_after;
    st.close_pairs_before = before.close_pairs;
    st.skin_covered_before = before.covered;
    st.close_pairs_after = after.close_pairs;
    st.skin_covered_after = after.covered;
    st.seconds_barbs = seconds_barbs;
    st.seconds_interpenetration = seconds_interpenetration;
    st.seconds_measure += seconds_measure;
  }
};

/// One spatial group of a system's feathers, in batches: each batch one
/// procedural call, of at most the groom's feathers_per_procedural
/// feathers, naming only the pattern variations its feathers use.
struct Group {
  const FeatherSystem* system = nullptr;
  int system_index = 0;
  std::size_t index = 0;  ///< of the group in its system
  std::vector<FeatherSet> batches;
};

/// A frame's groups, systems in order, and the feathers in them.
struct Grouped {
  std::vector<Group> groups;
  std::size_t feathers = 0;  ///< feathers in the batches
  std::size_t skipped = 0;   ///< feathers refused (validate): in none
};

/// A frame's archives as written: the DelayedReadArchive call of each (but
/// of a group with nothing in it) and what they hold.
struct Archives {
  std::string calls;  ///< RIB text
  Bounds bound;       ///< of every feather, every sample
  std::size_t procedurals = 0, groups = 0, bytes = 0;
};

/// A file of the frame as written.
struct Written {
  std::string path;
  std::size_t bytes = 0;
};

}  // namespace

class Generator::Frame {
 public:
  Frame(const Generator& generator, int frame)
      : g_(generator),
        frame_(frame),
        mesh_(generator.cache_->rest()),
        stem_(generator.groom_.name + "." + frame_digits(frame)),
        mode_(shading_mode(generator.groom_, generator.options_)),
        maps_(shadow_maps(generator.groom_, generator.options_, frame)) {}

  /// The skin at the frame's motion samples, spread evenly over the groom's
  /// shutter.
  Samples sample_skin() const;
  /// Every feather of the frame, groomed at every sample (on the simulated
  /// rachises when the groom simulates), so that solvers can see them all.
  Feathers groom(const Samples& samples) const;
  /// Solves the feathers in place, each solver when the groom has it on:
  /// the barb solver, interpenetration; with RibgenOptions::measure, the
  /// measures on the vanes before and after.
  Solved solve(const Samples& samples, Feathers& feathers) const;
  /// The feathers into their systems' spatial groups, and each group into
  /// batches; a feather that validate() refuses is skipped.
  Grouped group(Feathers&& feathers, const Samples& samples) const;
  /// Writes each group's archive (text: scratch for it) and makes the calls
  /// that open them.
  Archives write_archives(const Grouped& grouped, std::string& text) const;
  /// Writes NAME.####.rib (text: scratch for it): the frame header, or the
  /// groom's header RIB, the skin and the calls; with archives_only,
  /// NAME.####.feathers.rib, the calls alone.
  Written write_main(const Samples& samples, const Archives& archives, std::size_t feathers,
                     std::string& text) const;
  /// Writes the shadow passes, if any; returns the bytes written.
  std::size_t write_shadows(const Samples& samples, const Archives& archives) const;
  /// Writes NAME.####.baked.rib, the main file with every procedural
  /// expanded; returns the bytes written.
  std::size_t bake(const std::string& main_path) const;

 private:
  /// One group's archive text: its feathers' shading binding and a
  /// procedural call per batch; returns the group's bound.
  Bounds encode(const Group& group, std::string& text) const;
  /// Before WorldBegin: the image, the camera and the shutter; then the lights.
  void write_header(RibWriter& rib, const Samples& samples) const;
  /// The skin at every sample, with its st when the mesh has UVs.
  void write_skin(RibWriter& rib, const Samples& samples) const;

  const Generator& g_;
  const int frame_;
  const Mesh& mesh_;
  const std::string stem_;  ///< NAME.####
  /// Shading (shading_passes.h): the binding in each archive, the lights and
  /// the shadow passes, whose camera is fitted to everything the frame holds.
  const ShadingMode mode_;
  const std::vector<ShadowMap> maps_;
};

Samples Generator::Frame::sample_skin() const {
  const Groom& groom = g_.groom_;
  Samples s;
  s.times = {0.0f};
  if (groom.motion_blur()) {
    s.times.clear();
    const int n = groom.motion_samples;
    for (int k = 0; k < n; ++k)
      s.times.push_back(groom.shutter_open +
                        (groom.shutter_close - groom.shutter_open) * float(k) / float(n - 1));
  }
  for (float t : s.times) {
    s.points.push_back(g_.positions_at(frame_, t));
    s.normals.push_back(vertex_normals(mesh_, s.points.back()));
  }
  return s;
}

Feathers Generator::Frame::groom(const Samples& samples) const {
  std::optional<SimulatedRachises> simulated;
  if (g_.simulated()) simulated.emplace(g_, frame_);
  Feathers feathers(g_.systems_.size());
  std::size_t follicle = 0;  // over the systems, in order
  for (std::size_t s = 0; s < g_.systems_.size(); ++s) {
    const System& sys = g_.systems_[s];
    feathers[s].reserve(sys.follicles.size());
    for (const Follicle& fol : sys.follicles) {
      Feather f;
      for (std::size_t k = 0; k < samples.times.size(); ++k) {
        const SkinFrame skin =
            g_.follicle_frame(follicle, fol, samples.points[k], samples.normals[k]);
        Cubic3 rachis;
        if (simulated) rachis = simulated->at(fol.id, samples.times[k]);
        Feather fk = groom_feather(*sys.groom, fol, skin, simulated ? &rachis : nullptr);
        if (k == 0)
          f = std::move(fk);
        else
          f.poses.push_back(fk.poses[0]);
      }
      ++follicle;
      feathers[s].push_back(std::move(f));
    }
  }
  return feathers;
}

Solved Generator::Frame::solve(const Samples& samples, Feathers& feathers) const {
  const SolverSettings& solvers = g_.groom_.solvers;
  const bool measure = g_.options_.measure;
  Stopwatch clock;
  Solved out;
  ScratchLease<KeptSkins> kept;
  std::optional<BarbSolving> barbs;
  FirstBarbs first;
  if (solvers.barbs) {
    std::vector<std::uint8_t> split;
    for (std::size_t s = 0; s < feathers.size(); ++s)
      split.insert(split.end(), feathers[s].size(), g_.systems_[s].patterns.empty() ? 0 : 1);
    barbs.emplace(fit_skins(kept.get(), g_.skin_key_, mesh_, samples), solvers.skin_offset,
                  std::move(split), solvers.interpenetration);
    first = solve_control_barbs(feathers, *barbs, measure, solvers.interpenetration);
    out.cvs_inside_skin_before = first.inside_before;
  }
  out.seconds_barbs = clock.lap();
  Coverage skin;
  if (measure) {
    skin = coverage(mesh_, samples, barbs ? &kept.get().skins[0] : nullptr, g_.bare_vertices_,
                    feathers);
    out.before = vane_measures(feathers, skin);
    out.seconds_measure += clock.lap();
  }
  Interpenetrated moves;
  if (solvers.interpenetration) {
    moves = interpenetrate(feathers, solvers, g_.layers_, barbs ? &*barbs : nullptr);
    out.close_probes_before = moves.close_before;
    out.close_probes_after = moves.close_after;
    out.seconds_interpenetration = clock.lap();
  }
  if (barbs) {
    out.cvs_inside_skin_after = solve_emitted_cvs(feathers, *barbs, first, moves.moved);
    out.seconds_barbs += clock.lap();
  }
  if (measure) {
    out.after = vane_measures(feathers, skin);
    out.seconds_measure += clock.lap();
  }
  return out;
}

Grouped Generator::Frame::group(Feathers&& feathers, const Samples& samples) const {
  Grouped out;
  for (const System& sys : g_.systems_) {
    const FeatherSystem& fs = *sys.groom;
    for (std::size_t g = 0; g < sys.groups.size(); ++g) {
      Group group;
      group.system = &fs;
      group.system_index = sys.index;
      group.index = g;
      auto batch = [&] {
        FeatherSet set;
        set.times = samples.times;
        set.ribbons = fs.ribbons;
        set.lod = fs.lod;
        return set;
      };
      FeatherSet set = batch();
      // Per variation: its index in set.patterns.
      std::vector<int> pattern_slot(sys.patterns.size(), -1);
      auto flush = [&] {
        if (set.feathers.empty()) return;
        group.batches.push_back(std::move(set));
        set = batch();
        std::fill(pattern_slot.begin(), pattern_slot.end(), -1);
      };
      for (int fi : sys.groups[g]) {
        Feather& f = feathers[std::size_t(sys.index)][std::size_t(fi)];
        if (!validate(f, int(samples.times.size())).empty()) {
          ++out.skipped;
          continue;
        }
        // The payload names only the variations its feathers use.
        if (!sys.patterns.empty()) {
          const std::size_t variation = std::size_t(pattern_variation(f.id, sys.patterns.size()));
          int& slot = pattern_slot[variation];
          if (slot < 0) {
            slot = int(set.patterns.size());
            set.patterns.push_back(sys.patterns[variation]);
          }
          f.pattern = slot;
        }
        set.feathers.push_back(std::move(f));
        ++out.feathers;
        if (int(set.feathers.size()) >= g_.groom_.feathers_per_procedural) flush();
      }
      flush();
      out.groups.push_back(std::move(group));
    }
  }
  return out;
}

Bounds Generator::Frame::encode(const Group& group, std::string& text) const {
  const FeatherSystem& fs = *group.system;
  Bounds bound;
  RibWriter rib(text, g_.options_.rib_format);
  rib.header();
  rib.comment("feathers of system \"" + fs.name + "\", group " + std::to_string(group.index) +
              ", frame " + std::to_string(frame_));
  const bool bound_shading = write_feather_binding(rib, g_.groom_, fs, mode_);
  for (const FeatherSet& set : group.batches) {
    const Bounds b = set_bound(set);
    bound.add(b);
    write_procedural_call(rib, g_.options_, encode_payload(set), b);
  }
  if (bound_shading) rib.request("AttributeEnd");
  return bound;
}

Archives Generator::Frame::write_archives(const Grouped& grouped, std::string& text) const {
  const RibgenOptions& options = g_.options_;
  Archives out;
  RibWriter calls(out.calls, options.rib_format);
  for (const Group& group : grouped.groups) {
    text.clear();
    const Bounds bound = encode(group, text);
    out.procedurals += group.batches.size();
    if (bound.empty()) continue;
    out.bound.add(bound);
    const std::string archive = stem_ + "." + std::to_string(group.system_index) + "_" +
                                std::to_string(group.index) + ".rib";
    std::size_t bytes = 0;
    std::string error;
    if (!write_rib_file(options.out_dir + "/" + archive, text, options.rib_compression, bytes,
                        error))
      throw InputError(error);
    out.bytes += bytes;
    // A studio scene that reads the calls sets no search path of ours: name
    // the archive absolutely there.
    const std::string where =
        options.archives_only ? absolute(options.out_dir) + "/" + archive : archive;
    const char* name[1] = {where.c_str()};
    calls.request("Procedural").str("DelayedReadArchive").strings(name, 1);
    write_bound(calls, bound);
    ++out.groups;
  }
  calls.finish();
  return out;
}

void Generator::Frame::write_header(RibWriter& rib, const Samples& samples) const {
  const Groom& groom = g_.groom_;
  write_display(rib, groom, frame_);
  rib.request("Format").num(groom.width).num(groom.height).num(groom.pixel_aspect);
  rib.request("PixelSamples").num(float(groom.pixel_samples)).num(float(groom.pixel_samples));
  rib.request("ShadingRate").num(groom.shading_rate);
  if (samples.times.size() > 1)
    rib.request("Shutter").num(samples.times.front()).num(samples.times.back());
  write_render_options(rib, mode_);
  rib.request("Projection").str("perspective").str("fov").floats(&groom.fov, 1);
  write_camera(rib, groom);
  rib.request("WorldBegin");
  write_lights(rib, groom, mode_, maps_);
}

void Generator::Frame::write_skin(RibWriter& rib, const Samples& samples) const {
  const std::vector<float>& times = samples.times;
  rib.request("AttributeBegin");
  rib.comment("the skin");
  rib.request("Color");
  write_vec(rib, g_.groom_.skin_color);
  write_skin_binding(rib, g_.groom_, mode_);
  std::vector<float> st_values;
  if (mesh_.has_uvs() && mesh_.polygon_uvs.size() == mesh_.polygon_vertices.size()) {
    // RenderMan's t runs down the texture: t = 1 - v.
    for (int ui : mesh_.polygon_uvs) {
      const glm::vec2 uv = mesh_.uvs[std::size_t(ui)];
      st_values.insert(st_values.end(), {uv.x, 1.0f - uv.y});
    }
  }
  if (times.size() > 1) rib.request("MotionBegin").floats(times.data(), times.size());
  for (std::size_t k = 0; k < times.size(); ++k) {
    std::vector<float> P, N;
    for (const auto& p : samples.points[k]) P.insert(P.end(), {p.x, p.y, p.z});
    for (const auto& n : samples.normals[k]) N.insert(N.end(), {n.x, n.y, n.z});
    rib.request("PointsPolygons").ints(mesh_.polygon_sizes.data(), mesh_.polygon_sizes.size());
    rib.ints(mesh_.polygon_vertices.data(), mesh_.polygon_vertices.size());
    rib.str("P").floats(P.data(), P.size());
    rib.str("varying normal N").floats(N.data(), N.size());
    if (!st_values.empty())
      rib.str("facevarying float[2] st").floats(st_values.data(), st_values.size());
  }
  if (times.size() > 1) rib.request("MotionEnd");
  rib.request("AttributeEnd");
}

Written Generator::Frame::write_main(const Samples& samples, const Archives& archives,
                                     std::size_t feathers, std::string& text) const {
  const Groom& groom = g_.groom_;
  const RibgenOptions& options = g_.options_;
  text.clear();
  {
    RibWriter rib(text, options.rib_format);
    rib.header();
    rib.comment(groom.name + " frame " + std::to_string(frame_) + ": " + std::to_string(feathers) +
                " feathers in " + std::to_string(archives.groups) + " groups");
    if (options.archives_only) {
      rib.verbatim(archives.calls);
    } else {
      write_frame_begin(rib, options, frame_);
      if (!groom.header.empty()) {
        std::string header;
        std::string why;
        if (!read_file(groom.header, header, &why))
          throw InputError(groom.path + ": header: cannot read " + groom.header + ": " + why);
        rib.verbatim(header);
      } else {
        write_header(rib, samples);
      }
      if (groom.skin) write_skin(rib, samples);
      rib.request("AttributeBegin");
      rib.comment("the feathers");  // each archive binds its system's shading
      rib.splice(archives.calls);
      rib.request("AttributeEnd");
      rib.request("WorldEnd");
      rib.request("FrameEnd");
    }
  }
  Written out;
  out.path = options.out_dir + "/" + stem_ + (options.archives_only ? ".feathers.rib" : ".rib");
  std::string error;
  if (!write_rib_file(out.path, text, options.rib_compression, out.bytes, error))
    throw InputError(error);
  return out;
}

std::size_t Generator::Frame::write_shadows(const Samples& samples,
                                            const Archives& archives) const {
  if (maps_.empty()) return 0;
  ShadowScene scene;
  scene.mesh = &mesh_;
  if (g_.groom_.skin) scene.skin_points = &samples.points[0];
  scene.calls = archives.calls;
  for (const std::vector<glm::vec3>& points : samples.points)
    for (const glm::vec3& p : points) scene.bound.add(p);
  scene.bound.add(archives.bound);
  return write_shadow_passes(g_.groom_, g_.options_, frame_, maps_, scene);
}

std::size_t Generator::Frame::bake(const std::string& main_path) const {
  const RibgenOptions& options = g_.options_;
  BakeOptions bo;
  bo.procedural_path = options.bake_procedural_path;
  bo.archive_path = options.out_dir;
  bo.format = options.rib_format;
  std::string baked, error;
  BakeStats bs;
  if (!bake_rib(main_path, bo, baked, bs, error)) throw InputError(error);
  if (bs.procedurals_kept || bs.procedurals_failed || bs.outside_bound)
    throw InputError(main_path + ": baking failed: " +
                     (bs.warnings.empty() ? std::string("see messages") : bs.warnings.front()));
  std::size_t bytes = 0;
  if (!write_rib_file(options.out_dir + "/" + stem_ + ".baked.rib", baked, options.rib_compression,
                      bytes, error))
    throw InputError(error);
  return bytes;
}

FrameStats Generator::write_frame(int frame) const {
  Stopwatch clock;
  FrameStats st;
  st.frame = frame;
  const Frame stages(*this, frame);
  const Samples samples = stages.sample_skin();
  Feathers feathers = stages.groom(samples);
  st.seconds_groom = clock.lap();
  if (options_.measure) {  // how far rachis roots turned since the last frame
    turns_since_last_frame(frame, feathers).add_to(st);
    st.seconds_measure += clock.lap();
  }
  stages.solve(samples, feathers).add_to(st);
  const Grouped grouped = stages.group(std::move(feathers), samples);
  st.feathers = grouped.feathers;
  st.skipped = grouped.skipped;
  ScratchLease<KeptText> text;
  const Archives archives = stages.write_archives(grouped, text.get().group);
  st.procedurals = archives.procedurals;
  st.groups = archives.groups;
  st.bytes = archives.bytes;
  const Written main = stages.write_main(samples, archives, st.feathers, text.get().main);
  st.bytes += main.bytes;
  st.bytes += stages.write_shadows(samples, archives);
  if (options_.bake && !options_.archives_only) st.bytes += stages.bake(main.path);
  st.seconds = clock.total();
  return st;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
