// A frame range as a job for a render farm's engine. The job is built once,
// whatever the engine, as stages of tasks with their dependencies:
//
// - simulate: one task that runs the groom's dynamics and coherence over the
//   whole range in frame order and saves each frame's state (absent when the
//   groom has neither, or when the states were saved by an earlier run);
// - generate: the range split into chunks of N frames, one task a chunk,
//   writing its frames from the saved states; every chunk waits on the
//   simulation only, so the chunks run in parallel;
// - shadow_<light> (with a render command and shadow passes): one task a
//   frame rendering the light's shadow pass, after the chunk that wrote it;
// - render (with a render command): one task a frame running the user's
//   command on the frame's RIB, after its shadow passes, else its chunk;
// - preview (on request): one task a frame running feather-preview on the
//   frame's RIB, after its chunk.
//
// Each engine then writes the same job in its own language: Slurm as a
// submit script of sbatch calls (a job array a stage, per chunk for the
// stages of one task a frame), OpenCue as a cjsl-1.16 job spec (a layer a
// stage), Tractor as an alfscript (a Task a task, Instance where a second
// task waits on one). Every path in a command is absolute, and every
// command is one program with its arguments, run without a shell, that
// works alone on any node seeing the same file system. A failed task fails
// its dependants and nothing else; since every output is written under a
// temporary name and renamed into place, running the job again completes it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "feathers/frames/generator.h"
#include "feathers/io/groom.h"

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

enum class FarmEngine { kSlurm, kOpenCue, kTractor };

/// "slurm", "opencue" or "tractor"; throws InputError naming the choices
/// otherwise.
FarmEngine parse_farm_engine(const std::string& text);
/// The engine's name as parse_farm_engine reads it.
const char* farm_engine_name(FarmEngine engine);

/// What a piece of a command's argument stands for: text as is, or a value
/// of the task it runs for, filled in by the engine (OpenCue with its frame
/// tokens, the others with the task's own values).
enum class FarmToken {
  kText,    ///< FarmPart::text as is
  kFrames,  ///< the task's frames as a frame range ("1-4", "1-7x2", "1,5,10")
  kFrame,   ///< the task's one frame, padded to 4 digits as in NAME.####.rib
};

struct FarmPart {
  FarmToken token = FarmToken::kText;
  std::string text;  ///< with kText
};

/// One argument of a command, in pieces.
using FarmArg = std::vector<FarmPart>;

/// A stage that a stage waits on.
struct FarmDependency {
  std::size_t stage = 0;  ///< index in FarmJob::stages, always of an earlier stage
  /// Each task waits on the task of that stage holding its frame; else on
  /// all of that stage.
  bool per_frame = false;
};

/// Tasks that run the same command over different frames.
struct FarmStage {
  std::string name;     ///< "simulate", "generate", "shadow_<light>", "render", "preview"
  bool render = false;  ///< a renderer's work (OpenCue's Render layer type, else Util)
  /// The program (an absolute path) and its arguments; the same for every
  /// task but for the tokens.
  std::vector<FarmArg> command;
  /// Each task's frames, in frame order: one task of the whole range for
  /// the simulation, a chunk each for generate, one frame each for the rest.
  std::vector<std::vector<int>> tasks;
  std::vector<FarmDependency> depends;
};

struct FarmJob {
  std::string name;            ///< letters, digits, '_', '-' and '.'
  std::string out_dir;         ///< absolute: the frames' folder, where the job file is written
  std::string working_folder;  ///< absolute: where the tasks run (Slurm's --chdir)
  std::vector<int> frames;     ///< the whole range
  std::size_t chunk = 1;
  std::vector<FarmStage> stages;  ///< in an order where every stage follows those it waits on
  /// OpenCue's spec header; show, shot and user are required there.
  std::string show, shot, user, facility;

  /// The stage named so, or nullptr.
  const FarmStage* stage(const std::string& stage_name) const;
};

/// What the job is to do. Every path absolute.
struct FarmRequest {
  std::string job_name;
  std::string ribgen;           ///< the ribgen program the tasks run
  std::string preview_program;  ///< feather-preview, for the preview stage
  std::string groom_file;
  std::string working_folder;
  /// The frames' options, written into the generate tasks as ribgen's flags
  /// (out_dir absolute; bake_procedural_path is found by ribgen itself).
  RibgenOptions options;
  int threads = 0;  ///< ribgen's --threads in a chunk; 0: the node's cores
  std::vector<int> frames;
  std::size_t chunk = 1;
  /// A simulation stage when the groom simulates (simulates(groom)); false
  /// when the states are already saved.
  bool simulate = true;
  /// The user's render command, split into words as a POSIX shell would
  /// (quotes and backslashes, no expansion; split_command), every "%s" in it
  /// replaced by the frame's RIB path (and each shadow pass's); empty: no
  /// render stage. Its program is looked up on PATH when a bare name, else
  /// must be an absolute path (as the nodes have it).
  std::string render_command;
  bool preview = false;
  std::string show, shot, user, facility;
};

/// Builds the job. Throws InputError for a bad request: an empty range, a
/// chunk of 0, a job name with other characters, a relative path, a render
/// command that is empty, uses shell syntax or names a program not found,
/// renders or previews of archives only.
FarmJob build_farm_job(const Groom& groom, const FarmRequest& request);

/// Splits a command line into words as a POSIX shell does with quotes
/// ('...', "..." with \" \\ \$ \`, and \ outside quotes) but nothing else:
/// no variables, globs or redirections. Throws InputError, naming `what`,
/// for an unterminated quote or an unquoted | & ; < > ( ) $ ` (which would
/// need a shell: name one explicitly, as in sh -c '...').
std::vector<std::string> split_command(const std::string& line, const std::string& what);

/// frames as ribgen's --frames reads them, runs joined: "1-12", "1-7x2",
/// "1,5,10-20". frames sorted, without repeats.
std::string frame_range_text(const std::vector<int>& frames);

/// The index of the task of `stage` whose frames hold `frame`, or
/// stage.tasks.size() when none does.
std::size_t task_holding(const FarmStage& stage, int frame);

/// An argument with its tokens filled in for one task's frames.
std::string expand(const FarmArg& arg, const std::vector<int>& frames);

/// The job in the engine's language:
/// - Slurm: a POSIX sh script calling sbatch once a stage (a job array for
///   generate, one a chunk for each stage of one task a frame), each with
///   --dependency=afterok (or aftercorr between arrays of the same frames)
///   and --kill-on-invalid-dep=yes, printing each submission's job id;
/// - OpenCue: a cjsl-1.16 spec, a layer a stage (LAYER_ON_LAYER and
///   FRAME_BY_FRAME depends); throws InputError when the range is not one
///   run (a-b or a-bxS), since a chunk's frames are #FRAME_START#-#FRAME_END#;
///   or when show, shot or user is missing;
/// - Tractor: an alfscript Job, a Task a task, waited-on tasks as subtasks
///   (Instance where a second task waits on one).
std::string farm_job_text(const FarmJob& job, FarmEngine engine);

/// The job file's path: OUT/NAME.slurm.sh, OUT/NAME.cue.xml or OUT/NAME.alf.
std::string farm_job_file(const FarmJob& job, FarmEngine engine);

/// Writes the job file atomically (write_file_atomically) and returns its
/// path. Throws InputError naming the file when it cannot be written.
std::string write_farm_job(const FarmJob& job, FarmEngine engine);

/// The engine's client program that submits a job file (sbatch,
/// tractor-spool, python3 with OpenCue's opencue module), searched on PATH;
/// empty when it is not installed.
std::string farm_client(FarmEngine engine);

/// Submits a written job file with the engine's client, whose output (the
/// job ids) goes to standard output. Throws InputError when the client is
/// not installed or the submission fails.
void submit_farm_job(const std::string& job_file, FarmEngine engine);

/// The absolute path of a program found on PATH (or `name` itself when it
/// holds a '/' and exists); empty when none is found.
std::string find_program(const std::string& name);

FEATHERS_NAMESPACE_END
}  // namespace feathers
