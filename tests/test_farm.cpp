// The farm job: its stages, tasks and dependencies as build_farm_job makes
// them, the words of a render command, frame range text, bad requests, and
// the example's job for each engine against tests/golden/farm/ (paths of an
// imagined studio, so that the files do not depend on this machine).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "feathers/core/input_error.h"
#include "feathers/frames/farm.h"
#include "feathers/io/groom.h"
#include "golden_support.h"

namespace {

using namespace feathers;

const std::string kBird = std::string(FEATHERS_SOURCE_DIR) + "/examples/bird.groom.json";

const Groom& bird() {
  static const Groom g = read_groom(kBird);
  return g;
}

std::vector<int> range(int first, int last) {
  std::vector<int> v;
  for (int f = first; f <= last; ++f) v.push_back(f);
  return v;
}

/// The example's frames 1-12 in chunks of 4, rendered and previewed, at a
/// studio's paths.
FarmRequest example_request() {
  FarmRequest r;
  r.job_name = "bird";
  r.ribgen = "/studio/feathers/bin/ribgen";
  r.preview_program = "/studio/feathers/bin/feather-preview";
  r.groom_file = "/studio/feathers/examples/bird.groom.json";
  r.working_folder = "/studio/shots/bird";
  r.options.out_dir = "/studio/shots/bird/rib";
  r.options.procedural_searchpath = "/studio/feathers/lib/feathers:@";
  r.frames = range(1, 12);
  r.chunk = 4;
  r.render_command = "/opt/pixar/bin/prman -progress %s";
  r.preview = true;
  r.show = "birds";
  r.shot = "s010";
  r.user = "groomer";
  return r;
}

std::vector<std::string> names(const FarmJob& job) {
  std::vector<std::string> v;
  for (const FarmStage& s : job.stages) v.push_back(s.name);
  return v;
}

std::vector<std::string> words(const FarmStage& s, const std::vector<int>& frames) {
  std::vector<std::string> v;
  for (const FarmArg& a : s.command) v.push_back(expand(a, frames));
  return v;
}

TEST(Farm, ExampleStagesAndDependencies) {
  const FarmJob job = build_farm_job(bird(), example_request());
  ASSERT_EQ(names(job), (std::vector<std::string>{"simulate", "generate", "render", "preview"}));
  const FarmStage& sim = job.stages[0];
  const FarmStage& gen = job.stages[1];
  EXPECT_EQ(sim.tasks, (std::vector<std::vector<int>>{range(1, 12)}));
  EXPECT_TRUE(sim.depends.empty());
  EXPECT_EQ(gen.tasks, (std::vector<std::vector<int>>{range(1, 4), range(5, 8), range(9, 12)}));
  ASSERT_EQ(gen.depends.size(), 1u);
  EXPECT_EQ(gen.depends[0].stage, 0u);
  EXPECT_FALSE(gen.depends[0].per_frame) << "every chunk waits on the whole simulation";
  for (std::size_t s = 2; s < 4; ++s) {
    EXPECT_EQ(job.stages[s].tasks.size(), 12u);
    ASSERT_EQ(job.stages[s].depends.size(), 1u);
    EXPECT_EQ(job.stages[s].depends[0].stage, 1u);
    EXPECT_TRUE(job.stages[s].depends[0].per_frame) << "a frame waits on its chunk only";
  }
  EXPECT_EQ(task_holding(gen, 5), 1u);
  EXPECT_EQ(task_holding(gen, 13), 3u);
}

TEST(Farm, CommandsAreAbsoluteAndStandAlone) {
  const FarmJob job = build_farm_job(bird(), example_request());
  EXPECT_EQ(words(job.stages[0], range(1, 12)),
            (std::vector<std::string>{
                "/studio/feathers/bin/ribgen", "/studio/feathers/examples/bird.groom.json",
                "--frames", "1-12", "--out", "/studio/shots/bird/rib", "--simulate-only", "-q"}));
  const std::vector<std::string> chunk = words(job.stages[1], range(5, 8));
  EXPECT_EQ(
      std::vector<std::string>(chunk.begin(), chunk.begin() + 4),
      (std::vector<std::string>{"/studio/feathers/bin/ribgen",
                                "/studio/feathers/examples/bird.groom.json", "--frames", "5-8"}));
  for (const char* flag : {"--reuse-dynamics", "--reuse-patterns", "--procedural-searchpath"})
    EXPECT_NE(std::find(chunk.begin(), chunk.end(), flag), chunk.end()) << flag;
  EXPECT_EQ(words(job.stages[2], {7}),
            (std::vector<std::string>{"/opt/pixar/bin/prman", "-progress",
                                      "/studio/shots/bird/rib/bird.0007.rib"}));
  EXPECT_EQ(words(job.stages[3], {7})[1], "/studio/shots/bird/rib/bird.0007.rib");
}

// A chunk writes its frames with the procedural call the job was asked for.
TEST(Farm, ChunksPassTheProceduralCallOn) {
  struct Case {
    RibgenOptions::Call call;
    bool dso_bound;
    std::vector<std::string> flags;
  };
  for (const Case& c : {Case{RibgenOptions::Call::kDynamicLoad, false, {}},
                        Case{RibgenOptions::Call::kProcedural2, false, {"--procedural2"}},
                        Case{RibgenOptions::Call::kProcedural2, true,
                             {"--procedural2", "--procedural2-bound", "dso"}},
                        Case{RibgenOptions::Call::kRunProgram, false, {"--runprogram"}}}) {
    FarmRequest r = example_request();
    r.options.call = c.call;
    r.options.procedural2_dso_bound = c.dso_bound;
    const std::vector<std::string> chunk = words(build_farm_job(bird(), r).stages[1], range(1, 4));
    std::vector<std::string> got;
    for (std::size_t i = 0; i < chunk.size(); ++i) {
      const std::string& w = chunk[i];
      if (w == "--procedural2" || w == "--runprogram") got.push_back(w);
      if (w == "--procedural2-bound" && i + 1 < chunk.size()) {
        got.push_back(w);
        got.push_back(chunk[i + 1]);
      }
    }
    EXPECT_EQ(got, c.flags);
  }
}

TEST(Farm, ShadowPassesRenderBeforeTheirFrame) {
  FarmRequest r = example_request();
  r.options.shadows = true;
  const FarmJob job = build_farm_job(bird(), r);
  const FarmStage* render = job.stage("render");
  ASSERT_NE(render, nullptr);
  ASSERT_FALSE(render->depends.empty());
  for (const FarmDependency& d : render->depends) {
    const FarmStage& pass = job.stages[d.stage];
    EXPECT_EQ(pass.name.rfind("shadow_", 0), 0u) << pass.name;
    EXPECT_TRUE(d.per_frame);
    ASSERT_EQ(pass.depends.size(), 1u);
    EXPECT_EQ(job.stages[pass.depends[0].stage].name, "generate");
    const std::string light = pass.name.substr(7);
    EXPECT_EQ(words(pass, {3}).back(), "/studio/shots/bird/rib/bird.0003.shadow_" + light + ".rib");
  }
}

TEST(Farm, NoSimulationWithoutDynamicsOrWithSavedStates) {
  Groom still = bird();
  still.solvers.dynamics.enabled = false;
  still.solvers.coherence = false;
  const FarmJob a = build_farm_job(still, example_request());
  EXPECT_EQ(a.stage("simulate"), nullptr);
  EXPECT_TRUE(a.stage("generate")->depends.empty());
  const std::vector<std::string> w = words(*a.stage("generate"), {1});
  EXPECT_EQ(std::find(w.begin(), w.end(), "--reuse-dynamics"), w.end());

  FarmRequest saved = example_request();
  saved.simulate = false;
  const FarmJob b = build_farm_job(bird(), saved);
  EXPECT_EQ(b.stage("simulate"), nullptr);
  const std::vector<std::string> v = words(*b.stage("generate"), {1});
  EXPECT_NE(std::find(v.begin(), v.end(), "--reuse-dynamics"), v.end());
}

TEST(Farm, AShortLastChunk) {
  FarmRequest r = example_request();
  r.frames = range(1, 10);
  const FarmJob job = build_farm_job(bird(), r);
  EXPECT_EQ(job.stage("generate")->tasks,
            (std::vector<std::vector<int>>{range(1, 4), range(5, 8), range(9, 10)}));
}

TEST(Farm, FrameRangeText) {
  EXPECT_EQ(frame_range_text(range(1, 12)), "1-12");
  EXPECT_EQ(frame_range_text({5}), "5");
  EXPECT_EQ(frame_range_text({1, 3, 5, 7}), "1-7x2");
  EXPECT_EQ(frame_range_text({1, 5, 10, 11, 12}), "1,5,10-12");
  EXPECT_EQ(frame_range_text({-3, -2, -1}), "-3--1");
  EXPECT_EQ(frame_range_text({1, 3}), "1,3");
}

TEST(Farm, RenderCommandWords) {
  EXPECT_EQ(split_command("prman -progress %s", "cmd"),
            (std::vector<std::string>{"prman", "-progress", "%s"}));
  EXPECT_EQ(split_command("  a 'b c'  \"d \\\"e\\\"\" f\\ g ''", "cmd"),
            (std::vector<std::string>{"a", "b c", "d \"e\"", "f g", ""}));
  for (const char* bad :
       {"prman %s | tee log", "a; b", "a > b", "echo $HOME", "'open", "\"open", "a 'new\nline'"})
    EXPECT_THROW(split_command(bad, "cmd"), InputError) << bad;
}

TEST(Farm, BadRequestsAreRefused) {
  const auto refused = [](const FarmRequest& r, const std::string& words_expected) {
    try {
      build_farm_job(bird(), r);
      ADD_FAILURE() << "accepted; expected: " << words_expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words_expected), std::string::npos) << e.what();
    }
  };
  FarmRequest r = example_request();
  r.chunk = 0;
  refused(r, "--chunk");
  r = example_request();
  r.job_name = "bird job";
  refused(r, "--job-name");
  r = example_request();
  r.frames.clear();
  refused(r, "no frames");
  r = example_request();
  r.options.out_dir = "rib";
  refused(r, "absolute");
  r = example_request();
  r.render_command = "no-such-renderer-here %s";
  refused(r, "not a program on PATH");
  r = example_request();
  r.render_command = "bin/prman %s";
  refused(r, "absolute");
  r = example_request();
  r.options.archives_only = true;
  refused(r, "not with --archives-only");
  EXPECT_THROW(parse_farm_engine("condor"), InputError);
}

TEST(Farm, OpenCueNeedsOneRunAndItsHeader) {
  FarmRequest r = example_request();
  r.frames = {1, 2, 3, 7};
  EXPECT_THROW(farm_job_text(build_farm_job(bird(), r), FarmEngine::kOpenCue), InputError);
  r = example_request();
  r.frames = {1, 3, 5, 7, 9};
  const std::string spec = farm_job_text(build_farm_job(bird(), r), FarmEngine::kOpenCue);
  EXPECT_NE(spec.find("--frames #FRAME_START#-#FRAME_END#x2 "), std::string::npos);
  EXPECT_NE(spec.find("<range>1-9x2</range>"), std::string::npos);
  r = example_request();
  r.show.clear();
  EXPECT_THROW(farm_job_text(build_farm_job(bird(), r), FarmEngine::kOpenCue), InputError);
}

TEST(Farm, JobFilesBesideTheOutput) {
  const FarmJob job = build_farm_job(bird(), example_request());
  EXPECT_EQ(farm_job_file(job, FarmEngine::kSlurm), "/studio/shots/bird/rib/bird.slurm.sh");
  EXPECT_EQ(farm_job_file(job, FarmEngine::kOpenCue), "/studio/shots/bird/rib/bird.cue.xml");
  EXPECT_EQ(farm_job_file(job, FarmEngine::kTractor), "/studio/shots/bird/rib/bird.alf");
}

/// The example's job file for an engine against tests/golden/farm/.
void check_example(FarmEngine engine) {
  const FarmJob job = build_farm_job(bird(), example_request());
  const std::string file = farm_job_file(job, engine);
  const std::string golden =
      std::string(FEATHERS_GOLDEN_DIR) + "/farm/" + file.substr(file.rfind('/') + 1);
  golden::check_golden(golden, farm_job_text(job, engine), golden::text_rows);
}

TEST(FarmGolden, SlurmMatchesGolden) {
  check_example(FarmEngine::kSlurm);
}
TEST(FarmGolden, OpenCueMatchesGolden) {
  check_example(FarmEngine::kOpenCue);
}
TEST(FarmGolden, TractorMatchesGolden) {
  check_example(FarmEngine::kTractor);
}

}  // namespace
