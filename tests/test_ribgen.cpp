// ribgen end to end: a tiny cache and groom through Generator, the files it
// writes against tests/golden/ribgen/, determinism across threads, and every
// CV the real feather_detail emits inside its procedural's and its group's
// bound for random grooms.
#include "feathers/core/input_error.h"
#include "feathers/core/payload.h"
#include "feathers/frames/bake.h"
#include "feathers/frames/generator.h"
#include "feathers/io/cache.h"
#include "feathers/io/groom.h"
#include "feathers/io/procedural2_request.h"
#include "feathers/io/rib_reader.h"
#include "feathers/pattern/pattern.h"

#include "golden_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace feathers;

const std::string kTiny = std::string(FEATHERS_SOURCE_DIR) + "/tests/data/tiny/tiny.groom.json";
const std::string kBird = std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json";
const std::string kProcedurals = std::string(FEATHERS_BINARY_DIR) + "/dso";

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh folder under the system's temporary folder, removed at the end.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "feathers-ribgen-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() { fs::remove_all(path); }
};

/// The RIB files in a folder (not the simulation states' folder).
std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Simulates when the groom needs it (as ribgen does), then writes frames.
void write(const Generator& gen, const std::vector<int>& frames) {
  if (gen.simulated())
    gen.simulate(std::min(gen.simulation_start(), frames.front()), frames.back());
  for (int f : frames) gen.write_frame(f);
}

RibgenOptions options_for(const fs::path& out) {
  RibgenOptions o;
  o.out_dir = out.string();
  o.archive_searchpath = ".";  // no machine-specific absolute path in the output
  o.bake_procedural_path = kProcedurals;
  return o;
}

/// Writes frames 1 and 2 of the tiny groom with options and compares every
/// file (with archives_only, only the groups' archives) against
/// tests/golden/<folder>/ (rewritten with FEATHERS_UPDATE_GOLDEN=1).
void check_tiny_golden(const RibgenOptions& options, const std::string& folder,
                       bool archives_only = false) {
  const Groom groom = read_groom(kTiny);
  Generator gen(groom, options);
  EXPECT_GT(gen.follicles(), 2u) << "two explicit follicles and a few sampled ones";
  EXPECT_LT(gen.follicles(), 10u);
  write(gen, {1, 2});
  const fs::path out = options.out_dir;
  const fs::path golden = fs::path(FEATHERS_GOLDEN_DIR) / folder;
  const bool update = golden::update_requested();
  std::vector<std::string> names = files_in(out);
  if (archives_only)  // the frames themselves are the classic golden's
    names.erase(std::remove_if(names.begin(), names.end(),
                               [](const std::string& n) { return n.find("_") == std::string::npos; }),
                names.end());
  if (update) {
    fs::remove_all(golden);
    fs::create_directories(golden);
    for (const auto& n : names) fs::copy_file(out / n, golden / n);
    GTEST_SKIP() << "golden files rewritten in " << golden;
  }
  ASSERT_EQ(names, files_in(golden)) << "the files written differ from " << golden;
  for (const auto& n : names) {
    const std::string want = read(golden / n), got = read(out / n);
    if (got == want) continue;
    ADD_FAILURE() << n << " differs from its golden file (FEATHERS_UPDATE_GOLDEN=1 rewrites it):\n"
                  << golden::unified_diff(golden::text_rows(want), golden::text_rows(got),
                                          (golden / n).string(), (out / n).string());
  }
}

TEST(Ribgen, TinyMatchesGolden) {
  TempDir out;
  check_tiny_golden(options_for(out.path), "ribgen");
}

// The archives of the same frames with every feather a Procedural2 call
// ("SimpleBound" with the bound written, and "DSOBound" without), and a
// RunProgram call.
TEST(Ribgen, TinyProcedural2MatchesGolden) {
  TempDir out;
  RibgenOptions o = options_for(out.path);
  o.call = RibgenOptions::Call::kProcedural2;
  check_tiny_golden(o, "ribgen_procedural2", true);
}

TEST(Ribgen, TinyProcedural2DsoBoundMatchesGolden) {
  TempDir out;
  RibgenOptions o = options_for(out.path);
  o.call = RibgenOptions::Call::kProcedural2;
  o.procedural2_dso_bound = true;
  check_tiny_golden(o, "ribgen_procedural2_dsobound", true);
}

TEST(Ribgen, TinyRunProgramMatchesGolden) {
  TempDir out;
  RibgenOptions o = options_for(out.path);
  o.call = RibgenOptions::Call::kRunProgram;
  check_tiny_golden(o, "ribgen_runprogram", true);
}

/// A folder and the procedural call its frames are written with.
using CallForm = std::tuple<const TempDir*, RibgenOptions::Call, bool>;

/// Writes frame 1 of the tiny groom into dir with that call; returns the
/// frame's main file.
std::string write_frame_1(const fs::path& dir, RibgenOptions::Call call, bool dso_bound) {
  RibgenOptions o = options_for(dir);
  o.call = call;
  o.procedural2_dso_bound = dso_bound;
  Generator gen(read_groom(kTiny), o);
  write(gen, {1});
  return gen.frame_file(1);
}

/// Every file of a folder, by name.
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& n : files_in(dir)) m[n] = read(dir / n);
  return m;
}

/// The archives of a folder with every procedural call reduced to its
/// payload and bound, whichever form wrote it.
std::string calls_of(const std::string& archive) {
  std::string out;
  RibReader reader(archive, "archive");
  EXPECT_TRUE(reader.read([&](const RibRequest& r) {
    if (r.name == "Procedural" && r.args.size() == 3) {
      out += r.args[1].strings.at(1) + " |";
      for (const std::string& v : r.args[2].numbers_text) out += " " + v;
      out += "\n";
    } else if (r.name == "Procedural2") {
      Procedural2Request p;
      std::string why;
      EXPECT_TRUE(parse_procedural2(r, p, why)) << why;
      std::string payload;
      for (std::size_t i = 2; i + 1 < r.args.size(); i += 2)
        if (r.args[i].text == "string payload") payload = r.args[i + 1].strings.at(0);
      out += payload + " |";
      if (p.has_box)
        for (std::size_t i = 0; i < r.args.back().numbers_text.size(); ++i)
          out += " " + r.args.back().numbers_text[i];
      out += "\n";
    }
    return true;
  })) << reader.error();
  return out;
}

// The forms differ only in the calls: the same payloads and bounds, and the
// same frame files around them.
TEST(Ribgen, EveryCallFormCarriesTheSamePayloadsAndBounds) {
  TempDir classic, p2, p2dso, run;
  std::map<std::string, std::map<std::string, std::string>> written;
  for (auto [dir, call, dso_bound] : {CallForm{&classic, RibgenOptions::Call::kDynamicLoad, false},
                                      {&p2, RibgenOptions::Call::kProcedural2, false},
                                      {&p2dso, RibgenOptions::Call::kProcedural2, true},
                                      {&run, RibgenOptions::Call::kRunProgram, false}}) {
    write_frame_1(dir->path, call, dso_bound);
    written[dir->path.string()] = contents(dir->path);
  }
  const auto& base = written[classic.path.string()];
  for (const TempDir* d : {&p2, &p2dso, &run}) {
    const auto& other = written[d->path.string()];
    ASSERT_EQ(other.size(), base.size());
    for (const auto& [name, text] : base) {
      const bool archive = name != "tiny.0001.rib";
      if (!archive) {
        EXPECT_EQ(other.at(name), text) << name << ": the frame file does not depend on the form";
        continue;
      }
      std::string expected = calls_of(text), got = calls_of(other.at(name));
      if (d == &p2dso) {  // no bound written: compare the payloads only
        auto strip = [](std::string t) {
          std::string o;
          std::istringstream in(t);
          for (std::string line; std::getline(in, line);) o += line.substr(0, line.find(" |")) + "\n";
          return o;
        };
        expected = strip(expected);
        got = strip(got);
      }
      EXPECT_FALSE(expected.empty()) << name;
      EXPECT_EQ(got, expected) << name;
    }
  }
}

// feather-bake expands Procedural2 calls into what it expands the classic
// ones into: the baked frames are byte for byte the same.
TEST(Ribgen, Procedural2FramesBakeToTheClassicFrames) {
  TempDir classic, p2, p2dso;
  std::vector<std::string> baked;
  for (auto [dir, call, dso_bound] : {CallForm{&classic, RibgenOptions::Call::kDynamicLoad, false},
                                      {&p2, RibgenOptions::Call::kProcedural2, false},
                                      {&p2dso, RibgenOptions::Call::kProcedural2, true}}) {
    const std::string frame = write_frame_1(dir->path, call, dso_bound);
    BakeOptions bo;
    bo.procedural_path = kProcedurals;
    bo.archive_path = dir->path.string();
    std::string text, error;
    BakeStats st;
    ASSERT_TRUE(bake_rib(frame, bo, text, st, error)) << error;
    EXPECT_TRUE(st.warnings.empty()) << st.warnings.front();
    EXPECT_GT(st.procedurals_expanded, 0u);
    EXPECT_EQ(st.procedurals_kept + st.procedurals_failed + st.outside_bound, 0u);
    baked.push_back(text);
  }
  EXPECT_TRUE(baked[1] == baked[0]) << "SimpleBound";
  EXPECT_TRUE(baked[2] == baked[0]) << "DSOBound";
}

TEST(Ribgen, FramesAreIdenticalWhateverTheThreads) {
  const Groom groom = read_groom(kTiny);
  TempDir a, b;
  Generator ga(groom, options_for(a.path));
  Generator gb(groom, options_for(b.path));
  write(ga, {1, 2});
  gb.simulate(1, 2);
  std::thread t2([&] { gb.write_frame(2); });
  std::thread t1([&] { gb.write_frame(1); });
  t1.join();
  t2.join();
  const auto names = files_in(a.path);
  ASSERT_EQ(names, files_in(b.path));
  for (const auto& n : names) EXPECT_EQ(read(a.path / n), read(b.path / n)) << n;
}

/// Groups of at most `size` that halving n by medians makes.
std::size_t median_split_groups(std::size_t n, std::size_t size) {
  return n <= size ? 1 : median_split_groups(n / 2, size) + median_split_groups(n - n / 2, size);
}

TEST(Ribgen, StatsCountWhatWasWritten) {
  const Groom groom = read_groom(kTiny);
  TempDir out;
  Generator gen(groom, options_for(out.path));
  gen.simulate(1, 1);
  const FrameStats s = gen.write_frame(1);
  EXPECT_EQ(s.frame, 1);
  EXPECT_EQ(s.feathers, gen.follicles());
  EXPECT_EQ(s.skipped, 0u);
  EXPECT_EQ(s.procedurals, s.feathers);  // one feather per procedural
  EXPECT_EQ(s.groups, median_split_groups(s.feathers, 2));
  std::size_t archives = 0;
  for (const auto& n : files_in(out.path)) archives += n != "tiny.0001.rib";
  EXPECT_EQ(archives, s.groups);
  std::size_t bytes = 0;
  for (const auto& n : files_in(out.path)) bytes += fs::file_size(out.path / n);
  EXPECT_EQ(s.bytes, bytes);
  const std::string rib = read(out.path / "tiny.0001.rib");
  EXPECT_NE(rib.find("Procedural \"DelayedReadArchive\" [\"tiny.0001.0_0.rib\"]"), std::string::npos);
  EXPECT_NE(rib.find("PointsPolygons"), std::string::npos);
  EXPECT_NE(rib.find("\"facevarying float[2] st\""), std::string::npos);
}

TEST(Ribgen, MissingFrameNamesTheFile) {
  const Groom groom = read_groom(kTiny);
  TempDir out;
  Generator gen(groom, options_for(out.path));
  try {
    write(gen, {3});
    FAIL() << "frame 3 does not exist";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("skin.0003.obj"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(files_in(out.path).empty()) << "nothing is written for a frame that failed";
}

/// Bakes every frame written into out and checks the bounds.
void expect_bounds_hold(const fs::path& out, const std::vector<int>& frames, const Generator& gen,
                        const std::string& what) {
  for (int frame : frames) {
    BakeOptions bo;
    bo.procedural_path = kProcedurals;
    bo.archive_path = out.string();
    std::string baked, error;
    BakeStats st;
    ASSERT_TRUE(bake_rib(gen.frame_file(frame), bo, baked, st, error)) << what << ": " << error;
    EXPECT_EQ(st.procedurals_kept, 0u) << what;
    EXPECT_EQ(st.procedurals_failed, 0u) << what;
    EXPECT_EQ(st.outside_bound, 0u) << what << ": " << (st.warnings.empty() ? "" : st.warnings[0]);
    EXPECT_GT(st.curves, 0u) << what;
    EXPECT_TRUE(st.warnings.empty()) << what << ": " << st.warnings[0];
  }
}

float uniform(std::mt19937& rng, float lo, float hi) {
  return lo + (hi - lo) * float(rng() >> 8) * (1.0f / 16777216.0f);
}

void randomise(FeatherSystem& s, std::mt19937& rng) {
  s.inclination = uniform(rng, -30.0f, 90.0f);
  s.polar = uniform(rng, -180.0f, 180.0f);
  s.roll = uniform(rng, -60.0f, 60.0f);
  s.curvature = uniform(rng, -90.0f, 180.0f);
  s.barbs = uniform(rng, 2.0f, 80.0f);
  s.barb_width_root = uniform(rng, 0.0f, 0.05f);
  s.barb_width_tip = uniform(rng, 0.0f, 0.05f);
  s.rachis_width_root = uniform(rng, 0.0f, 0.08f);
  s.rachis_width_tip = uniform(rng, 0.0f, 0.08f);
  s.ribbons = rng() & 1;
  s.lod = uniform(rng, 0.25f, 4.0f);
  for (int k = 0; k < s.vane.count; ++k) {
    s.vane.length[std::size_t(k)] = uniform(rng, 0.0f, 0.5f);
    s.vane.angle[std::size_t(k)] = uniform(rng, 0.0f, 120.0f);
    s.vane.curl[std::size_t(k)] = uniform(rng, -60.0f, 60.0f);
    s.vane.lift[std::size_t(k)] = uniform(rng, -30.0f, 30.0f);
  }
}

TEST(RibgenBounds, RandomGroomsOnTheTinySkin) {
  std::mt19937 rng(2024);
  for (int n = 0; n < 12; ++n) {
    Groom groom = read_groom(kTiny);
    for (auto& s : groom.systems) randomise(s, rng);
    groom.feathers_per_procedural = 1 + int(rng() % 3);
    if (n % 2) {  // with motion blur
      groom.shutter_close = uniform(rng, 0.1f, 1.0f);
      groom.motion_samples = 2 + int(rng() % 3);
    }
    TempDir out;
    Generator gen(groom, options_for(out.path));
    write(gen, {1, 2});
    expect_bounds_hold(out.path, {1, 2}, gen, "random groom " + std::to_string(n));
  }
}

TEST(RibgenMotion, ShutterSamplesTheSkinAndTheFeathers) {
  Groom groom = read_groom(kTiny);
  groom.shutter_open = 0.0f;
  groom.shutter_close = 0.5f;
  groom.motion_samples = 3;
  TempDir out;
  Generator gen(groom, options_for(out.path));
  write(gen, {1, 2});
  const std::string rib = read(out.path / "tiny.0001.rib");
  EXPECT_NE(rib.find("Shutter 0 0.5"), std::string::npos);
  EXPECT_NE(rib.find("MotionBegin [0 0.25 0.5]"), std::string::npos);
  const std::string archive = read(out.path / "tiny.0001.0_0.rib");
  EXPECT_NE(archive.find("\"FD1 1 3 0 0.25 0.5 "), std::string::npos) << archive.substr(0, 300);
  // The skin moves between frames 1 and 2, so the samples differ, and every
  // sample stays inside the bounds.
  expect_bounds_hold(out.path, {1}, gen, "motion blur");
  BakeOptions bo;
  bo.procedural_path = kProcedurals;
  bo.archive_path = out.path.string();
  std::string baked, error;
  BakeStats st;
  ASSERT_TRUE(bake_rib(gen.frame_file(1), bo, baked, st, error)) << error;
  EXPECT_NE(baked.find("MotionBegin [0 0.25 0.5]"), std::string::npos);
}

TEST(RibgenBounds, RandomGroomsOnTheExampleCreature) {
  ASSERT_TRUE(fs::exists(kBird)) << kBird;
  std::mt19937 rng(99);
  for (int n = 0; n < 2; ++n) {
    Groom groom = read_groom(kBird);
    for (auto& s : groom.systems) {
      randomise(s, rng);
      s.barbs = uniform(rng, 2.0f, 20.0f);  // keep the bake small
    }
    TempDir out;
    Generator gen(groom, options_for(out.path));
    const int frame = 1 + int(rng() % 8);
    write(gen, {frame});
    expect_bounds_hold(out.path, {frame}, gen, "random groom " + std::to_string(n) + " on the bird");
  }
}

}  // namespace

namespace {

TEST(RibgenSolvers, BarbsEndOutsideTheSkin) {
  Groom groom = read_groom(kBird);
  TempDir out;
  RibgenOptions o = options_for(out.path);
  o.measure = true;
  Generator gen(groom, o);
  gen.simulate(1, 3);
  const FrameStats s = gen.write_frame(3);
  EXPECT_GT(s.cvs_inside_skin_before, 0) << "the example's feathers reach into its skin";
  EXPECT_EQ(s.cvs_inside_skin_after, 0u);
  // Switched off, nothing is counted or moved.
  groom.solvers.barbs = false;
  TempDir off;
  RibgenOptions po = options_for(off.path);
  po.measure = true;
  Generator plain(groom, po);
  plain.simulate(1, 3);
  const FrameStats p = plain.write_frame(3);
  EXPECT_EQ(p.cvs_inside_skin_before, -1) << "not counted with the barb solver off";
  EXPECT_EQ(p.cvs_inside_skin_after, 0u);
  EXPECT_NE(read(out.path / "bird.0003.0_0.rib"), read(off.path / "bird.0003.0_0.rib"));
}

// A thread keeps its skin queries from one frame to the next and refits
// them: a frame written after another is the one a fresh generator writes,
// and a second generator on the same thread does not take the first's.
TEST(RibgenSolvers, KeptSkinsAnswerAsNewOnes) {
  Groom groom = read_groom(kBird);
  TempDir a, b;
  RibgenOptions oa = options_for(a.path), ob = options_for(b.path);
  oa.measure = ob.measure = true;
  Generator ga(groom, oa);
  ga.simulate(1, 4);
  ga.write_frame(2);
  const FrameStats sa = ga.write_frame(4);
  Generator gb(groom, ob);
  gb.simulate(1, 4);
  const FrameStats sb = gb.write_frame(4);
  EXPECT_GT(sb.cvs_inside_skin_before, 0) << "the barb solver has work on frame 4";
  EXPECT_EQ(sa.cvs_inside_skin_before, sb.cvs_inside_skin_before);
  // The same files, but for the folder they name.
  auto text = [](const fs::path& dir, const std::string& n) {
    std::string t = read(dir / n);
    const std::string from = dir.string();
    for (std::size_t at = t.find(from); at != std::string::npos; at = t.find(from, at))
      t.replace(at, from.size(), "OUT");
    return t;
  };
  std::size_t compared = 0;
  for (const std::string& n : files_in(b.path)) {
    if (n.rfind("bird.0004", 0) != 0) continue;
    EXPECT_EQ(text(a.path, n), text(b.path, n)) << n;
    ++compared;
  }
  EXPECT_GT(compared, 2u);
}

TEST(RibgenSolvers, DynamicsStatesLetFramesBeWrittenLaterAndAlone) {
  Groom groom = read_groom(kTiny);
  groom.solvers.dynamics.enabled = true;
  TempDir out;
  Generator gen(groom, options_for(out.path));
  write(gen, {1, 2});
  const std::string frame2 = read(out.path / "tiny.0002.0_0.rib");
  EXPECT_TRUE(fs::exists(gen.state_file(1)));
  EXPECT_TRUE(fs::exists(gen.state_file(2)));
  // Another generator (another machine) writes frame 2 alone from the states.
  Generator later(groom, options_for(out.path));
  fs::remove(out.path / "tiny.0002.0_0.rib");
  later.write_frame(2);
  EXPECT_EQ(read(out.path / "tiny.0002.0_0.rib"), frame2);
  // Without the states, the frame is refused with the file it needs.
  TempDir empty;
  Generator none(groom, options_for(empty.path));
  try {
    none.write_frame(2);
    FAIL() << "no states";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tiny.0002.state"), std::string::npos) << e.what();
  }
}

TEST(RibgenSolvers, InterpenetrationReducesCloseCvs) {
  Groom groom = read_groom(kBird);
  groom.solvers.interpenetration = true;
  for (auto& s : groom.systems) s.barbs = 8.0f;
  TempDir out;
  RibgenOptions o = options_for(out.path);
  o.measure = true;
  Generator gen(groom, o);
  gen.simulate(1, 1);
  const FrameStats s = gen.write_frame(1);
  EXPECT_GT(s.close_probes_before, 0u);
  EXPECT_LT(s.close_probes_after, s.close_probes_before);
  EXPECT_GE(s.close_pairs_before, 0);
  EXPECT_LT(s.close_pairs_after, s.close_pairs_before);
  // The feathers still cover the skin: most of the bird, and nearly as much
  // of it after the feathers give way to each other as before.
  EXPECT_GT(s.skin_covered_before, 0.5);
  EXPECT_LE(s.skin_covered_before, 1.0);
  EXPECT_GT(s.skin_covered_after, s.skin_covered_before - 0.05);
  expect_bounds_hold(out.path, {1}, gen, "interpenetration");
}

}  // namespace

namespace {

/// A flat grid of columns x rows vertices in the xz plane from (x0, 0, z0),
/// `step` apart, u along x and v along z over [0, 1], of quads.
Mesh grid_mesh(int columns, int rows, float x0, float z0, float step) {
  Mesh m;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < columns; ++i) {
      m.points.push_back({x0 + float(i) * step, 0.0f, z0 + float(j) * step});
      m.uvs.push_back({float(i) / float(columns - 1), float(j) / float(rows - 1)});
    }
  for (int j = 0; j + 1 < rows; ++j)
    for (int i = 0; i + 1 < columns; ++i) {
      const int a = j * columns + i;
      m.polygon_sizes.push_back(4);
      for (int v : {a, a + columns, a + columns + 1, a + 1}) {
        m.polygon_vertices.push_back(v);
        m.polygon_uvs.push_back(v);
      }
    }
  return m;
}

/// Frames 1 and 2 of `name` (m, then m with the points `second`) as an OBJ
/// sequence, and its groom: one feather at `uv` of this length and
/// inclination, straight.
fs::path write_two_frames(const fs::path& dir, const std::string& name, const Mesh& m,
                          const std::vector<glm::vec3>& second, const std::string& uv,
                          const std::string& length, const std::string& inclination) {
  write_obj((dir / (name + ".0001.obj")).string(), m, m.points);
  write_obj((dir / (name + ".0002.obj")).string(), m, second);
  const fs::path groom = dir / (name + ".groom.json");
  std::ofstream(groom) << "{\"cache\": {\"obj_sequence\": \"" << name
                       << ".####.obj\"}, \"frames\": \"1-2\", \"name\": \"" << name
                       << "\", \"systems\": [{\"density\": 0, \"follicles\": [" << uv
                       << "], \"length\": " << length << ", \"inclination\": " << inclination
                       << ", \"curvature\": 0, \"barbs\": 4}]}";
  return groom;
}

/// A strip of two quads that folds 90 degrees along its middle between
/// frames 1 and 2, with one feather on the folding half.
fs::path write_crease(const fs::path& dir) {
  const Mesh m = grid_mesh(3, 2, -1.0f, 0.0f, 1.0f);
  std::vector<glm::vec3> folded = m.points;
  for (int j = 0; j < 2; ++j) folded[std::size_t(j * 3 + 2)] = {0.0f, 1.0f, float(j)};
  return write_two_frames(dir, "strip", m, folded, "[0.8, 0.5]", "0.3", "30");
}

TEST(RibgenSolvers, CoherenceKeepsACreaseFromFlickingAFeather) {
  TempDir dir;
  const fs::path groom_path = write_crease(dir.path);
  double turn[2];
  for (int coherent = 0; coherent < 2; ++coherent) {
    Groom groom = read_groom(groom_path.string());
    groom.solvers.coherence = coherent == 1;
    groom.solvers.max_turn = 10.0f;
    TempDir out;
    RibgenOptions o = options_for(out.path);
    o.measure = true;
    Generator gen(groom, o);
    if (gen.simulated()) gen.simulate(1, 2);
    gen.write_frame(1);
    const FrameStats st = gen.write_frame(2);
    EXPECT_EQ(st.creased, 1u) << "the follicle lies in the crease";
    turn[coherent] = st.max_crease_turn_deg;
    EXPECT_NEAR(st.max_crease_chord_turn_deg, st.max_crease_turn_deg, 0.5)
        << "a straight feather's chord turns as its root";
    // The strip around it turns about half as far as the skin under it, so
    // in the world the chord turns by that and the turn beyond it together.
    EXPECT_GT(st.max_crease_chord_world_turn_deg, st.max_crease_chord_turn_deg);
  }
  // The skin under the feather turns 90 degrees and the strip around it (all
  // of it: the patch is a feather's length across, at least 8 vertices)
  // about half as far, so the crease turns the feather some 35 degrees
  // beyond the skin around it.
  EXPECT_GT(turn[0], 30.0);
  EXPECT_LE(turn[1], 10.5) << "coherence turns it at most max_turn beyond the skin around it";
  EXPECT_GE(turn[0], 3.0 * turn[1]);
}

TEST(RibgenSolvers, CoherenceLetsAPartThatTurnsWholeCarryItsFeathers) {
  // The whole strip turns 90 degrees about z in one frame: no crease, and
  // coherence does not hold the feather back.
  TempDir dir;
  const fs::path groom_path = write_crease(dir.path);
  Mesh m = read_obj((dir.path / "strip.0001.obj").string());
  std::vector<glm::vec3> turned = m.points;
  for (glm::vec3& p : turned) p = {-p.y, p.x, p.z};
  write_obj((dir.path / "strip.0002.obj").string(), m, turned);
  Groom groom = read_groom(groom_path.string());
  groom.solvers.max_turn = 10.0f;
  TempDir out;
  RibgenOptions o = options_for(out.path);
  o.measure = true;
  Generator gen(groom, o);
  ASSERT_TRUE(gen.simulated());
  gen.simulate(1, 2);
  gen.write_frame(1);
  const FrameStats st = gen.write_frame(2);
  EXPECT_EQ(st.creased, 0u);
  EXPECT_NEAR(st.max_rachis_turn_deg, 90.0, 0.5);
  EXPECT_LT(st.max_crease_turn_deg, 0.5);
}

/// A flat 5 x 5 grid of skin (xz plane, u along x, v along z) sheared in
/// frame 2, z' = z + 0.6 x, as skin shears where a neck twists; a groom of
/// one feather at its centre, lying along +u.
fs::path write_shear(const fs::path& dir) {
  const Mesh m = grid_mesh(5, 5, -1.0f, -1.0f, 0.5f);
  std::vector<glm::vec3> sheared = m.points;
  for (glm::vec3& p : sheared) p.z += 0.6f * p.x;
  return write_two_frames(dir, "sheet", m, sheared, "[0.5, 0.5]", "0.9", "10");
}

TEST(RibgenSolvers, SlideKeepsAFeatherWithTheShearedSkinAroundIt) {
  TempDir dir;
  const fs::path groom_path = write_shear(dir.path);
  const float pi = 3.14159265358979f;
  FrameStats st[2];
  for (int slide = 0; slide < 2; ++slide) {
    Groom groom = read_groom(groom_path.string());
    groom.solvers.coherence = false;  // its limit would hide the swing
    groom.solvers.slide = slide == 1;
    TempDir out;
    RibgenOptions o = options_for(out.path);
    o.measure = true;
    Generator gen(groom, o);
    ASSERT_FALSE(gen.simulated());
    gen.write_frame(1);
    st[slide] = gen.write_frame(2);
  }
  // The UV frame under the root swings with the sheared +u lines, atan(0.6)
  // (31 degrees); the skin around it turns by its polar rotation, atan(0.3)
  // (16.7 degrees).
  const double local = std::atan(0.6) * 180.0 / pi, around = std::atan(0.3) * 180.0 / pi;
  EXPECT_NEAR(st[0].max_rachis_turn_deg, local, 0.5);
  EXPECT_NEAR(st[0].max_skin_turn_deg, local - around, 0.5);
  // Slid, the feather turns with the skin around it, and not beyond it.
  EXPECT_NEAR(st[1].max_rachis_turn_deg, around, 0.5);
  EXPECT_LT(st[1].max_skin_turn_deg, 0.5);
  EXPECT_LT(st[1].max_skin_twist_deg, 0.5);
}

TEST(RibgenSolvers, MeasureRegionCountsOnlyTheFolliclesInIt) {
  TempDir dir;
  const fs::path groom_path = write_shear(dir.path);
  Groom groom = read_groom(groom_path.string());
  groom.solvers.coherence = false;
  for (int inside = 0; inside < 2; ++inside) {
    TempDir out;
    RibgenOptions o = options_for(out.path);
    o.measure = true;
    o.measure_region = true;
    // The follicle's rest root is the origin.
    o.region_lo = inside ? glm::vec3(-0.1f) : glm::vec3(0.5f);
    o.region_hi = inside ? glm::vec3(0.1f) : glm::vec3(1.0f);
    Generator gen(groom, o);
    gen.write_frame(1);
    const FrameStats st = gen.write_frame(2);
    if (inside)
      EXPECT_GT(st.max_rachis_turn_deg, 20.0);
    else
      EXPECT_EQ(st.max_rachis_turn_deg, 0.0) << "no follicle measured";
    EXPECT_EQ(st.feathers, 1u) << "the region only narrows the measures";
  }
}

// ---------------------------------------------------------------------------
// Pigmentation patterns

/// A quick parameter file: two types, a few cells, no division.
fs::path write_quick_pattern(const fs::path& dir) {
  const fs::path p = dir / "quick.pattern.json";
  std::ofstream(p) << R"({"version": 1, "colors": [[0.9, 0.1, 0.1], [0.1, 0.1, 0.9]],
    "stages": [{"time": 1, "rho": 2, "w_r": 2.0, "w_d": 0.1, "mitosis_time": [1000, 1000],
                "adhesion": [0.5, 0.5], "initial": [10, 10]}]})";
  return p;
}

/// The payloads of the DynamicLoad calls of an archive (paths without quotes
/// or backslashes, as in these tests).
std::vector<std::string> payloads_in(const std::string& archive) {
  std::vector<std::string> out;
  for (std::size_t at = archive.find("\"FD"); at != std::string::npos;
       at = archive.find("\"FD", at + 1)) {
    const std::size_t end = archive.find('"', at + 1);
    out.push_back(archive.substr(at + 1, end - at - 1));
  }
  return out;
}

TEST(RibgenPatterns, EachVariationIsSimulatedOnceAndPayloadsNameItsFile) {
  TempDir work;
  Groom groom = read_groom(kTiny);
  ASSERT_FALSE(groom.systems.empty());
  groom.systems[0].pattern = write_quick_pattern(work.path).string();
  groom.systems[0].pattern_variations = 2;
  TempDir out;
  Generator gen(groom, options_for(out.path));
  write(gen, {1, 2});
  const fs::path folder = out.path / (groom.name + ".patterns");
  for (int k = 0; k < 2; ++k) {
    const fs::path file = folder / (groom.systems[0].name + "_" + std::to_string(k) + ".fpat");
    Pattern p;
    std::string error;
    EXPECT_TRUE(read_pattern_file(file.string(), p, &error)) << error;
  }
  std::map<std::uint64_t, std::string> chosen;  // feather id -> pattern file, over frames
  std::size_t feathers = 0;
  for (int frame : {1, 2}) {
    char name[64];
    std::snprintf(name, sizeof name, "%s.%04d.0_0.rib", groom.name.c_str(), frame);
    const std::vector<std::string> payloads = payloads_in(read(out.path / name));
    ASSERT_FALSE(payloads.empty());
    for (const std::string& text : payloads) {
      const DecodeResult r = decode_payload(text);
      ASSERT_TRUE(r.ok) << r.error;
      ASSERT_EQ(text.rfind("FD2 ", 0), 0u);
      for (const std::string& path : r.set.patterns) {
        EXPECT_EQ(path.rfind(fs::absolute(folder).string(), 0), 0u) << path;
        EXPECT_TRUE(fs::exists(path)) << path;
      }
      for (const Feather& f : r.set.feathers) {
        ASSERT_GE(f.pattern, 0);
        const std::string& path = r.set.patterns[std::size_t(f.pattern)];
        const auto [it, fresh] = chosen.emplace(f.id, path);
        EXPECT_EQ(it->second, path) << "feather " << f.id << " changed its variation";
        feathers += fresh;
      }
    }
  }
  EXPECT_GT(feathers, 0u);
  // The baked frame: barbs split with varying Cs, and every CV in its bound.
  BakeOptions bo;
  bo.procedural_path = kProcedurals;
  bo.archive_path = out.path.string();
  std::string baked, error;
  BakeStats st;
  ASSERT_TRUE(bake_rib(gen.frame_file(1), bo, baked, st, error)) << error;
  EXPECT_NE(baked.find("\"varying color Cs\""), std::string::npos);
  EXPECT_EQ(st.outside_bound, 0u);
  EXPECT_EQ(st.procedurals_failed, 0u);
}

TEST(RibgenPatterns, BadPatternNamesTheGroomFileAndKey) {
  TempDir work;
  for (const std::string& pattern :
       {std::string("no_such_preset"), (work.path / "broken.json").string()}) {
    std::ofstream(work.path / "broken.json") << "{\"version\": 1, \"colours\": []}";
    Groom groom = read_groom(kTiny);
    groom.systems[0].pattern = pattern;
    TempDir out;
    try {
      Generator gen(groom, options_for(out.path));
      ADD_FAILURE() << "no error for pattern " << pattern;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(groom.path), std::string::npos) << what;
      EXPECT_NE(what.find("systems[0].pattern"), std::string::npos) << what;
    }
  }
}

}  // namespace
