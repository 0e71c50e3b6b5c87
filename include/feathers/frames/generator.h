// ribgen: from an animation cache and a groom to per-frame RIB that a
// RenderMan renderer opens lazily.
//
// For each frame, NAME.####.rib holds the scene header (from the groom, or a
// user header RIB included as is), the skin, and one
// Procedural "DelayedReadArchive" per spatial group of feathers with the
// group's bound. Each group's archive NAME.####.<system>_<group>.rib holds
// one Procedural "DynamicLoad" ["feather_detail" "<payload>"] [bound] per
// feather (or per small batch; or the same payload and bound as a
// Procedural2 or a RunProgram call, RibgenOptions::call), inside an attribute block that binds the
// system's shading; with shadows on, NAME.####.shadow_<light>.rib holds a
// shadow pass per distant or spot light (feathers/frames/shading_passes.h). Every
// bound is feathers::set_bound of what it holds, so it contains everything
// the DSO will emit. Groups are fixed
// on the rest frame (a median split of the follicles' rest positions), so a
// group's feathers stay together as the skin moves.
#pragma once

#include "feathers/core/rib_writer.h"
#include "feathers/io/cache.h"
#include "feathers/io/groom.h"
#include "feathers/io/output_file.h"
#include "feathers/solvers/grooming.h"
#include "feathers/solvers/placement.h"

#include <functional>
#include <memory>
#include <string>
#include <cstdint>
#include <utility>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

struct RibgenOptions {
  std::string out_dir = ".";
  /// The DSO as written in RIB: a bare name resolved on the renderer's
  /// procedural search path, or an absolute path.
  std::string dso = "feather_detail";
  /// How the archives call the expansion of each batch of feathers.
  enum class Call {
    /// Procedural "DynamicLoad" [dso payload] [bound] (RISpec 3.2).
    kDynamicLoad,
    /// Procedural2 "DynamicLoad" "SimpleBound" "string dsoname" [dso]
    /// "string payload" [payload] "float[6] bound" [bound] (RenderMan 21+).
    kProcedural2,
    /// Procedural "RunProgram" [runprogram payload] [bound] (RISpec 3.2).
    kRunProgram,
  };
  Call call = Call::kDynamicLoad;
  /// With kProcedural2: "DSOBound" and no bound parameter (the DSO's Bound
  /// gives the box) instead of "SimpleBound" with the bound written.
  bool procedural2_dso_bound = false;
  /// With kRunProgram: the helper program as written in RIB.
  std::string runprogram = "feather-runprogram";
  /// When set, written as Option "searchpath" "string procedural" [...].
  std::string procedural_searchpath;
  /// Written as Option "searchpath" "string archive" [...] so that the
  /// renderer finds the archives; empty: the absolute output folder.
  std::string archive_searchpath;
  /// Write only the archives and NAME.####.feathers.rib (the
  /// DelayedReadArchive calls), for a studio scene that includes them.
  bool archives_only = false;
  /// Also write NAME.####.baked.rib: every procedural expanded through the
  /// real feather_detail, as flat RIB.
  bool bake = false;
  /// Where feather_detail.so is searched for baking.
  std::string bake_procedural_path;
  /// "rsl", "ris" or "none": replaces the groom's shading.mode; empty: the groom's.
  std::string shading_mode;
  /// "any", "prman", "3delight" or "aqsis": replaces the groom's renderer
  /// (the driver names written, renderer_family.h); empty: the groom's.
  std::string renderer;
  /// Write shadow passes even when the groom's shadows are off.
  bool shadows = false;
  /// Deep shadow maps, even when the groom asks for depth maps.
  bool deep_shadows = false;
  /// The folder the shadow passes write their maps into and the beauty pass
  /// reads them from, as written in the RIB; empty: the absolute output folder.
  std::string shadow_folder;
  /// When set, written as Option "searchpath" "string shader" [...].
  std::string shader_searchpath;
  /// Also measure, for FrameStats: close pairs of expanded barbs and the
  /// skin they cover (close_pairs_*, skin_covered_*), and the turn, twist
  /// and crease measures since the last frame. Costly on large frames.
  bool measure = false;
  /// With measure: the turn, twist and crease measures count only the
  /// follicles whose root on the rest shape lies in the box [region_lo,
  /// region_hi] (e.g. a neck); close pairs count every feather.
  bool measure_region = false;
  glm::vec3 region_lo{0.0f}, region_hi{0.0f};
  /// Read the pattern files NAME.patterns/<system>_<k>.fpat that an earlier
  /// run wrote in the output folder instead of simulating them again (as a
  /// farm's chunks do after its simulation task); each must load.
  bool reuse_patterns = false;
  /// The encoding of every RIB file written (frames, archives, shadow
  /// passes, the baked frame): ASCII or binary (rib_writer.h).
  RibFormat rib_format = RibFormat::kAscii;
  /// gzip-compress every RIB file written; names keep ".rib".
  RibCompression rib_compression = RibCompression::kNone;
};

struct FrameStats {
  int frame = 0;
  std::size_t feathers = 0;     ///< feathers written
  std::size_t skipped = 0;      ///< feathers refused (e.g. zero length): not written
  std::size_t procedurals = 0;  ///< procedural calls (DynamicLoad, Procedural2 or RunProgram)
  std::size_t groups = 0;       ///< DelayedReadArchive calls
  std::size_t bytes = 0;        ///< bytes written for the frame, all files
  double seconds = 0.0;  ///< the whole frame, of which:
  double seconds_groom = 0.0;             ///< the skin and the groomed feathers of every sample
  double seconds_barbs = 0.0;             ///< the barb solver (before interpenetration)
  double seconds_interpenetration = 0.0;  ///< interpenetration, with the barb solver it calls
  double seconds_measure = 0.0;           ///< the measures of RibgenOptions::measure
  // The solvers (zero when switched off).
  /// With the barb solver on, the CVs feather_detail emits at full detail
  /// (solve_emitted: rachis CVs 1..3 and every barb CV but its root,
  /// interpolated barbs included, every motion sample) inside the skin of
  /// their sample, as written, after every solver (0 unless the solver gave
  /// up on some); with RibgenOptions::measure also (else -1) the same count
  /// as groomed, before any solver.
  long long cvs_inside_skin_before = -1;
  std::size_t cvs_inside_skin_after = 0;
  std::size_t close_probes_before = 0;  ///< interpenetration probes too close to a feather on top
  std::size_t close_probes_after = 0;
  /// With RibgenOptions::measure (else -1): barb segments piercing another
  /// feather's vane (count_close_pairs), before and after interpenetration.
  long long close_pairs_before = -1;
  long long close_pairs_after = -1;
  /// With measure (else -1): the fraction of the skin's vertices that see a
  /// vane along their normal within the longest rachis (count_covered, at
  /// the first motion sample), before and after interpenetration, of the
  /// vertices that can be seen: not bare (Groom::bare) and not inside the
  /// skin (buried in another shell of it).
  double skin_covered_before = -1.0;
  double skin_covered_after = -1.0;
  double max_rachis_turn_deg = 0.0;        ///< with measure: the largest turn of a rachis root since the last frame
  double max_twist_deg = 0.0;              ///< with measure: the largest twist of a feather about its rachis since the last frame
  /// With measure: the largest turn of a rachis root, and the largest twist
  /// of a feather about its rachis, since the last frame beyond those of the
  /// skin around it (patch_rotation carries the last frame's feather): how
  /// far feathers swing or roll on the skin rather than move with it.
  double max_skin_turn_deg = 0.0;
  double max_skin_twist_deg = 0.0;
  /// With measure: the follicles in the creased region (whose skin normal
  /// turned more than the coherence limit beyond the turn of the skin around
  /// them since the last frame) and the largest turn of their rachis roots
  /// beyond that of the skin around them.
  std::size_t creased = 0;
  double max_crease_turn_deg = 0.0;
  /// With measure: the same for the whole feather, its chord from root to
  /// tip, which the dynamics' inertia holds back where the follicle holds
  /// the root.
  double max_crease_chord_turn_deg = 0.0;
  /// With measure: the largest turn of that chord in the world, the skin's
  /// own turn left in: what inertia holds back when the skin jerks.
  double max_crease_chord_world_turn_deg = 0.0;
};

class Generator {
 public:
  /// Opens the cache, places the follicles on the rest frame and groups
  /// them. Throws InputError for bad input.
  Generator(const Groom& groom, const RibgenOptions& options);
  ~Generator();

  /// Writes one frame's files. Thread-safe: frames may be written
  /// concurrently, and the output does not depend on the order. Throws
  /// InputError for a bad cache frame; files are renamed into place only
  /// when complete.
  FrameStats write_frame(int frame) const;

  std::size_t follicles() const;
  /// The follicles of each system, systems in the groom's order.
  std::vector<std::vector<Follicle>> follicle_lists() const;

  /// simulates(groom()): then simulate() must have run over the frames
  /// before write_frame().
  bool simulated() const;
  /// Runs the simulation in frame order from `first` to `last`, saving the
  /// state of each frame to NAME.dynamics/NAME.####.state in the output
  /// folder (atomically), so that frames can then be written in any order,
  /// or later, or on other machines. on_frame is called after each frame.
  void simulate(int first, int last, const std::function<void(int)>& on_frame = {}) const;
  /// The first frame a simulation starts from: the first of the groom's
  /// frames, else the cache's first frame.
  int simulation_start() const;
  std::string state_file(int frame) const;
  const AnimationCache& cache() const { return *cache_; }
  const Groom& groom() const { return groom_; }
  /// The name of a frame's main file.
  std::string frame_file(int frame) const;

 private:
  struct System;
  /// One frame's stages, from the skin at the frame's times to the files
  /// (generator.cpp); write_frame() runs them in order.
  class Frame;
  /// Skin positions at frame + offset, linear between cached frames.
  std::vector<glm::vec3> positions_at(int frame, float offset) const;
  /// From the last frame to these feathers, in degrees: the largest turn
  /// of a rachis root; the largest twist of a feather about its rachis
  /// (max_twist_degrees_between); and in the creased region, the follicles
  /// whose skin normal turned more than max_turn beyond the turn of the skin
  /// around them (patches_), the largest turn of a rachis root beyond it.
  struct Turns {
    double turn = 0.0, twist = 0.0, crease = 0.0, crease_chord = 0.0, crease_chord_world = 0.0;
    double skin_turn = 0.0, skin_twist = 0.0;  ///< the turn and twist beyond the skin around
    std::size_t creased = 0;
    /// Into FrameStats' max_*_deg and creased.
    void add_to(FrameStats& st) const;
  };
  Turns turns_since_last_frame(int frame, const std::vector<std::vector<Feather>>& feathers) const;
  /// The skin frame of follicle n (systems in order) on a shape of the
  /// mesh: skin_frame, slid with the skin around it (slid_frame) when the
  /// groom's solvers.slide is on.
  SkinFrame follicle_frame(std::size_t n, const Follicle& fol, const std::vector<glm::vec3>& points,
                           const std::vector<glm::vec3>& normals) const;

  Groom groom_;
  RibgenOptions options_;
  /// Per follicle (systems in order): the rest vertices around it
  /// (skin_patches, a feather's length across).
  std::vector<std::vector<std::uint32_t>> patches_;
  std::vector<float> patch_scales_;  ///< per follicle: its feather's length
  std::vector<float> layers_;        ///< per follicle: its feather's layer (FeatherSystem::layer)
  std::vector<glm::vec3> rest_roots_;  ///< per follicle: its root on the rest shape
  /// The rest shape (groom's rest_frame) with its vertex normals, and each
  /// follicle's skin frame on it.
  std::vector<glm::vec3> rest_points_, rest_normals_;
  std::vector<SkinFrame> rest_frames_;
  /// Per vertex of the mesh: whether the groom's bare map marks it (at every
  /// UV it has); empty without a bare map. The coverage measure leaves them out.
  std::vector<std::uint8_t> bare_vertices_;
  std::unique_ptr<AnimationCache> cache_;
  std::vector<System> systems_;
  /// This generator's own number (none shares it), which the skin queries
  /// a thread keeps from one frame to the next are kept under.
  std::uint64_t skin_key_ = 0;
};

/// Whether the groom's frames depend on the ones before them (dynamics or
/// coherence), so that a simulation must run over the frames in order first.
bool simulates(const Groom& groom);

FEATHERS_NAMESPACE_END
}  // namespace feathers
