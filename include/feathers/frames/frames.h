// Writing a range of frames: the simulation pass in frame order, then the
// frames on worker threads, and each frame's statistics as JSON.
#pragma once

#include "feathers/frames/generator.h"

#include <functional>
#include <string>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// One frame's statistics as one line of JSON, keys as FrameStats names
/// them (what ribgen --stats prints).
std::string stats_json(const FrameStats& s);

/// How write_frames() runs a range.
struct FrameRunOptions {
  /// Frames written at once (<= 0: one per core), at most one per frame.
  int threads = 0;
  /// Read the states a simulate() pass saved before, rather than simulating
  /// again (ribgen --reuse-dynamics).
  bool reuse_dynamics = false;
  /// Only the simulation pass: no frame is written (ribgen --simulate-only).
  bool simulate_only = false;
  /// Called after each simulated frame, from the calling thread.
  std::function<void(int frame)> on_simulated;
  /// Called once the simulation pass is done with its first and last frame.
  std::function<void(int first, int last)> on_simulation_done;
  /// Called for each frame in the order of `frames`, as soon as it and those
  /// before it are written, from the calling thread.
  std::function<void(const FrameStats&)> on_frame;
};

/// Writes frames as ribgen does: when the groom simulates (dynamics or
/// coherence) and options.reuse_dynamics is off, one pass in frame order
/// from the simulation's start through the last frame (and the frame after
/// it, for a shutter that closes past the frame) saves the states the
/// frames then read; then the frames are written on options.threads
/// workers. The files do not depend on the thread count. The first frame
/// that fails stops the others from starting; once the running ones end its
/// error is thrown (InputError for bad input). Frames already written stay.
void write_frames(const Generator& generator, const std::vector<int>& frames,
                  const FrameRunOptions& options);


/// The folder of the running executable.
std::string executable_folder();

FEATHERS_NAMESPACE_END
}  // namespace feathers
