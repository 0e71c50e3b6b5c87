// Writing a range of frames: the simulation pass, the workers, the
// statistics line.
#include "feathers/frames/frames.h"

#include "feathers/core/input_error.h"
#include "feathers/frames/generator.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

std::string stats_json(const FrameStats& s) {
  char buf[2048];
  std::snprintf(buf, sizeof buf,
                "{\"frame\": %d, \"feathers\": %zu, \"skipped\": %zu, \"procedurals\": %zu, "
                "\"groups\": %zu, \"bytes\": %zu, \"seconds\": %.6f, \"seconds_groom\": %.6f, "
                "\"seconds_barbs\": %.6f, \"seconds_interpenetration\": %.6f, \"seconds_measure\": %.6f, "
                "\"cvs_inside_skin_before\": %lld, \"cvs_inside_skin_after\": %zu, "
                "\"close_probes_before\": %zu, \"close_probes_after\": %zu, "
                "\"close_pairs_before\": %lld, \"close_pairs_after\": %lld, "
                "\"skin_covered_before\": %.4f, \"skin_covered_after\": %.4f, "
                "\"max_rachis_turn_deg\": %.4f, \"max_twist_deg\": %.4f, \"max_skin_turn_deg\": %.4f, "
                "\"max_skin_twist_deg\": %.4f, \"creased\": %zu, "
                "\"max_crease_turn_deg\": %.4f, \"max_crease_chord_turn_deg\": %.4f, "
                "\"max_crease_chord_world_turn_deg\": %.4f}",
                s.frame, s.feathers, s.skipped, s.procedurals, s.groups, s.bytes, s.seconds,
                s.seconds_groom, s.seconds_barbs, s.seconds_interpenetration, s.seconds_measure,
                s.cvs_inside_skin_before, s.cvs_inside_skin_after, s.close_probes_before,
                s.close_probes_after, s.close_pairs_before, s.close_pairs_after,
                s.skin_covered_before, s.skin_covered_after,
                s.max_rachis_turn_deg, s.max_twist_deg, s.max_skin_turn_deg, s.max_skin_twist_deg,
                s.creased, s.max_crease_turn_deg, s.max_crease_chord_turn_deg,
                s.max_crease_chord_world_turn_deg);
  return buf;
}

void write_frames(const Generator& gen, const std::vector<int>& frames,
                  const FrameRunOptions& options) {
  if (frames.empty()) return;
  // Dynamics and coherence make each frame depend on the one before: one
  // pass in frame order first, whose states the frames then read.
  if (gen.simulated() && !options.reuse_dynamics) {
    const Groom& groom = gen.groom();
    const int first = std::min(gen.simulation_start(), *std::min_element(frames.begin(), frames.end()));
    int last = *std::max_element(frames.begin(), frames.end());
    if (groom.motion_blur() && groom.shutter_close > 0.0f && last + 1 <= gen.cache().last_frame())
      ++last;
    gen.simulate(first, last, options.on_simulated);
    if (options.on_simulation_done) options.on_simulation_done(first, last);
  }
  if (options.simulate_only) return;

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int workers =
      std::max(1, std::min(int(frames.size()), options.threads > 0 ? options.threads : int(cores)));
  std::mutex mutex;
  std::condition_variable ready;
  std::map<std::size_t, FrameStats> done;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  auto work = [&] {
    while (!failed) {
      const std::size_t i = next++;
      if (i >= frames.size()) return;
      try {
        FrameStats s = gen.write_frame(frames[i]);
        std::lock_guard<std::mutex> lock(mutex);
        done[i] = s;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failed) error = std::current_exception();
        failed = true;
      }
      ready.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < workers; ++t) pool.emplace_back(work);

  // Report in frame order, as frames complete. A callback that throws stops
  // the workers as a failed frame does.
  std::size_t reported = 0;
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (reported < frames.size() && !failed) {
      ready.wait(lock, [&] { return failed || done.count(reported); });
      while (done.count(reported)) {
        const FrameStats s = done[reported];
        done.erase(reported);
        ++reported;
        if (!options.on_frame) continue;
        lock.unlock();
        try {
          options.on_frame(s);
        } catch (...) {
          lock.lock();
          if (!failed) error = std::current_exception();
          failed = true;
          break;
        }
        lock.lock();
      }
    }
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
