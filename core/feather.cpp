#include "feathers/core/feather.h"

#include "feathers/core/expand.h"

#include <cmath>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

static_assert(Limits::kMinRachisLength == 1e-6f, "validate() names the limit");

bool finite_bounded(float v) { return std::isfinite(v) && std::fabs(v) <= Limits::kMaxMagnitude; }

bool finite_bounded(const glm::vec3& v) {
  return finite_bounded(v.x) && finite_bounded(v.y) && finite_bounded(v.z);
}

bool finite_bounded(const Cubic3& c) {
  for (const auto& p : c)
    if (!finite_bounded(p)) return false;
  return true;
}

const char* side_name(int s) { return s == kLeft ? "left" : "right"; }

}  // namespace

std::string validate(const Feather& f, int samples) {
  auto non_negative = [](float v) { return finite_bounded(v) && v >= 0.0f; };
  if (!non_negative(f.barb_density)) return "barb density must be finite and >= 0";
  if (!non_negative(f.barb_width_root) || !non_negative(f.barb_width_tip))
    return "barb widths must be finite and >= 0";
  if (!non_negative(f.rachis_width_root) || !non_negative(f.rachis_width_tip))
    return "rachis widths must be finite and >= 0";
  if (!non_negative(f.color.r) || !non_negative(f.color.g) || !non_negative(f.color.b))
    return "colour components must be finite and >= 0";
  for (int s = 0; s < 2; ++s) {
    const ControlParams& p = f.params[s];
    if (p.count < 2 || p.count > Limits::kMaxControlBarbs)
      return std::string(side_name(s)) + " side needs 2 to " +
             std::to_string(Limits::kMaxControlBarbs) + " control barbs, has " +
             std::to_string(p.count);
    for (int k = 0; k < p.count; ++k) {
      const float t = p.t[k];
      if (!(t >= 0.0f && t <= 1.0f))
        return std::string(side_name(s)) + " control barb " + std::to_string(k) +
               ": rachis parameter must be in [0, 1]";
      if (k > 0 && !(t > p.t[k - 1]))
        return std::string(side_name(s)) + " control barb " + std::to_string(k) +
               ": rachis parameters must be strictly increasing";
    }
  }
  if (int(f.poses.size()) != samples)
    return "has " + std::to_string(f.poses.size()) + " motion samples, the set has " +
           std::to_string(samples);
  for (std::size_t i = 0; i < f.poses.size(); ++i) {
    const FeatherPose& pose = f.poses[i];
    const std::string where = samples > 1 ? " at motion sample " + std::to_string(i) : "";
    if (!finite_bounded(pose.rachis)) return "rachis CVs must be finite" + where;
    if (!finite_bounded(pose.skin_normal)) return "skin normal must be finite" + where;
    if (!(bezier_arc_length(pose.rachis) >= Limits::kMinRachisLength))
      return "rachis is shorter than 1e-6" + where;
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < f.params[s].count; ++k)
        if (!finite_bounded(pose.barbs[s][k]))
          return std::string(side_name(s)) + " control barb " + std::to_string(k) +
                 " CVs must be finite" + where;
  }
  for (int s = 0; s < 2; ++s)
    if (full_barb_count(f, s) < 0)
      return std::string(side_name(s)) + " side would have more than " +
             std::to_string(Limits::kMaxBarbsPerSide) + " barbs (density " +
             std::to_string(f.barb_density) + " times the vane length)";
  return {};
}

std::string validate_pattern_path(std::string_view path) {
  if (path.empty()) return "the path is empty";
  if (path.size() > std::size_t(Limits::kMaxPatternPathLength))
    return "the path is " + std::to_string(path.size()) + " bytes long, at most " +
           std::to_string(Limits::kMaxPatternPathLength);
  for (std::size_t i = 0; i < path.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(path[i]);
    if (c < 0x20 || c == 0x7f)
      return "the path has a control character at byte " + std::to_string(i);
  }
  return {};
}

std::string validate(const FeatherSet& s) {
  if (s.times.empty() || int(s.times.size()) > Limits::kMaxMotionSamples)
    return "needs 1 to " + std::to_string(Limits::kMaxMotionSamples) + " motion samples, has " +
           std::to_string(s.times.size());
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    if (!finite_bounded(s.times[i])) return "motion sample times must be finite";
    if (i > 0 && s.times[i] < s.times[i - 1]) return "motion sample times must not decrease";
  }
  if (!(finite_bounded(s.lod) && s.lod > 0.0f)) return "lod must be finite and > 0";
  if (s.feathers.empty() || int(s.feathers.size()) > Limits::kMaxFeathersPerPayload)
    return "needs 1 to " + std::to_string(Limits::kMaxFeathersPerPayload) + " feathers, has " +
           std::to_string(s.feathers.size());
  if (int(s.patterns.size()) > Limits::kMaxPatternsPerPayload)
    return "names " + std::to_string(s.patterns.size()) + " pattern files, at most " +
           std::to_string(Limits::kMaxPatternsPerPayload);
  for (std::size_t i = 0; i < s.patterns.size(); ++i) {
    const std::string why = validate_pattern_path(s.patterns[i]);
    if (!why.empty()) return "pattern file " + std::to_string(i) + ": " + why;
  }
  long long barb_samples = 0;
  for (const Feather& f : s.feathers) {
    std::string e = validate(f, s.samples());
    if (e.empty() && (f.pattern < -1 || f.pattern >= std::int32_t(s.patterns.size())))
      e = "pattern index " + std::to_string(f.pattern) + " is outside -1 .. " +
          std::to_string(std::int64_t(s.patterns.size()) - 1);
    if (!e.empty()) return "feather " + std::to_string(f.id) + ": " + e;
    barb_samples += (full_barb_count(f, kLeft) + full_barb_count(f, kRight)) *
                    (long long)s.samples();
  }
  if (barb_samples > Limits::kMaxBarbSamplesPerPayload)
    return "the set would grow more than " + std::to_string(Limits::kMaxBarbSamplesPerPayload) +
           " barbs (counting each motion sample)";
  return {};
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
