// feathers._core: the Python binding of the payload codec, the expansion,
// the groom, the frame writer, the RIB reader and the baker.
//
// Errors of input (a bad payload, a bad groom, a malformed RIB) are raised as
// ValueError with the message the C++ tools print; errors writing files as
// OSError. Long work (expanding, placing follicles, writing frames, baking)
// runs with the GIL released.
#include "feathers/core/expand.h"
#include "feathers/core/input_error.h"
#include "feathers/core/payload.h"
#include "feathers/core/rib_writer.h"
#include "feathers/core/version.h"
#include "feathers/frames/bake.h"
#include "feathers/frames/frames.h"
#include "feathers/frames/generator.h"
#include "feathers/io/frame_range.h"
#include "feathers/io/groom.h"
#include "feathers/io/output_file.h"
#include "feathers/io/rib_reader.h"
#include "feathers/pattern/pattern.h"
#include "feathers/ri/ri.h"
#include "feathers/solvers/placement.h"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl_bind.h>

#include <dlfcn.h>

#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace py = pybind11;
using namespace feathers;

PYBIND11_MAKE_OPAQUE(std::vector<Feather>)
PYBIND11_MAKE_OPAQUE(std::vector<FeatherPose>)

namespace {

// ----------------------------------------------------------- conversions ---

py::array_t<float> vec3_array(const glm::vec3& v) {
  py::array_t<float> a(3);
  std::memcpy(a.mutable_data(), &v.x, 3 * sizeof(float));
  return a;
}

glm::vec3 to_vec3(const py::handle& h, const char* what) {
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.size() != 3) throw py::value_error(std::string(what) + ": expected 3 numbers");
  const float* d = a.data();
  return {d[0], d[1], d[2]};
}

py::array_t<float> cubic_array(const Cubic3& c) {
  py::array_t<float> a({4, 3});
  float* d = a.mutable_data();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) d[i * 3 + j] = c[std::size_t(i)][j];
  return a;
}

Cubic3 to_cubic(const py::handle& h, const char* what) {
  const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.size() != 12)
    throw py::value_error(std::string(what) + ": expected 4 control points of 3 numbers");
  Cubic3 c;
  const float* d = a.data();
  for (int i = 0; i < 4; ++i) c[std::size_t(i)] = {d[i * 3], d[i * 3 + 1], d[i * 3 + 2]};
  return c;
}

/// The first `count` control barbs of a side, (count, 4, 3).
py::array_t<float> barbs_array(const FeatherPose& p, int side, int count) {
  py::array_t<float> a({py::ssize_t(count), py::ssize_t(4), py::ssize_t(3)});
  float* d = a.mutable_data();
  for (int k = 0; k < count; ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j)
        d[(k * 4 + i) * 3 + j] = p.barbs[std::size_t(side)][std::size_t(k)][std::size_t(i)][j];
  return a;
}

std::string payload_text(const py::object& payload) {
  if (py::isinstance<py::bytes>(payload)) return std::string(payload.cast<py::bytes>());
  if (py::isinstance<py::str>(payload)) return payload.cast<std::string>();
  throw py::type_error("payload: expected str or bytes");
}

/// Decodes or raises ValueError with the DSO's own message.
FeatherSet decode_or_raise(const std::string& text) {
  DecodeResult r;
  {
    py::gil_scoped_release release;
    r = decode_payload(text);
  }
  if (!r.ok) throw py::value_error("bad payload: " + r.error);
  return std::move(r.set);
}

// ------------------------------------------------------------- expansion ---

/// A CurveBatch's arrays as NumPy views into memory the batch keeps alive.
py::dict batch_dict(const std::shared_ptr<Expansion>& owner, const CurveBatch& b) {
  const py::capsule keep(new std::shared_ptr<Expansion>(owner),
                         [](void* p) { delete static_cast<std::shared_ptr<Expansion>*>(p); });
  auto view = [&](const std::vector<float>& v, py::ssize_t cols) {
    const py::ssize_t rows = cols > 1 ? py::ssize_t(v.size()) / cols : py::ssize_t(v.size());
    py::array_t<float> a = cols > 1 ? py::array_t<float>({rows, cols}, v.data(), keep)
                                    : py::array_t<float>({rows}, v.data(), keep);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  };
  py::dict d;
  d["curves"] = b.curves;
  d["segments"] = b.segments;
  d["varying_color"] = b.varying_color;
  py::array_t<int> nvertices(b.curves);
  for (int i = 0; i < b.curves; ++i) nvertices.mutable_data()[i] = b.vertices_per_curve();
  d["nvertices"] = nvertices;
  py::list P, N, Nskin;
  for (const auto& v : b.P) P.append(view(v, 3));
  for (const auto& v : b.N) N.append(view(v, 3));
  for (const auto& v : b.Nskin) Nskin.append(view(v, 3));
  d["P"] = P;
  d["N"] = N;
  d["Nskin"] = Nskin;
  d["width"] = view(b.width, 1);
  d["s"] = view(b.s, 1);
  d["t"] = view(b.t, 1);
  d["Cs"] = view(b.Cs, 3);
  return d;
}

PatternCache& pattern_cache() {
  static PatternCache cache;
  return cache;
}

thread_local std::vector<std::string>* pattern_warnings = nullptr;

void collect_pattern_warning(const char* what) noexcept {
  try {
    if (pattern_warnings) pattern_warnings->push_back(what);
  } catch (...) {
  }
}

py::dict expand_payload(const py::object& payload, float detail) {
  const FeatherSet set = decode_or_raise(payload_text(payload));
  auto ex = std::make_shared<Expansion>();
  std::vector<std::string> warnings;
  {
    py::gil_scoped_release release;
    // What feather_detail's Subdivide does with the same payload.
    std::vector<const Pattern*> patterns;
    bool colored = false;
    pattern_warnings = &warnings;
    for (const std::string& path : set.patterns)
      patterns.push_back(pattern_cache().get(path, collect_pattern_warning));
    pattern_warnings = nullptr;
    for (const Feather& f : set.feathers)
      if (f.pattern >= 0 && patterns[std::size_t(f.pattern)]) colored = true;
    ExpandOptions options;
    if (colored) {
      options.barb_segments = 4;
      options.varying_color = true;
    }
    expand(set, control_bound(set), std::isfinite(detail) ? detail : 1.0e38f, *ex, options);
    if (colored) apply_patterns(set, patterns, *ex);
  }
  for (const std::string& w : warnings)
    PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1);
  py::dict out;
  out["rachis"] = batch_dict(ex, ex->rachis);
  out["barbs"] = batch_dict(ex, ex->barbs);
  py::list ranges;
  for (const BarbRange& r : ex->ranges) ranges.append(py::make_tuple(r.first, r.left, r.right));
  out["ranges"] = ranges;
  out["times"] = set.times;
  return out;
}

py::tuple bound_tuple(const Bounds& b) {
  return py::make_tuple(b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z);
}

// ----------------------------------------------------------------- groom ---

Groom load_groom(const std::string& path) {
  try {
    return read_groom(path);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
}

Groom groom_from_json(const std::string& text, const std::string& folder, const std::string& name) {
  try {
    return parse_groom(text, name, folder);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
}

std::unique_ptr<Generator> make_generator(const Groom& groom, const RibgenOptions& options) {
  try {
    py::gil_scoped_release release;
    return std::make_unique<Generator>(groom, options);
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
}

py::dict follicle_arrays(const Generator& gen) {
  std::vector<std::vector<Follicle>> lists;
  {
    py::gil_scoped_release release;
    lists = gen.follicle_lists();
  }
  std::size_t n = 0;
  for (const auto& l : lists) n += l.size();
  const auto count = static_cast<py::ssize_t>(n);
  py::array_t<int> system{count}, triangle{count};
  py::array_t<std::uint64_t> id{count};
  py::array_t<float> bary({py::ssize_t(n), py::ssize_t(3)}), uv({py::ssize_t(n), py::ssize_t(2)}),
      position({py::ssize_t(n), py::ssize_t(3)});
  const Mesh& mesh = gen.cache().rest();
  std::size_t i = 0;
  for (std::size_t s = 0; s < lists.size(); ++s)
    for (const Follicle& f : lists[s]) {
      system.mutable_data()[i] = int(s);
      triangle.mutable_data()[i] = f.triangle;
      id.mutable_data()[i] = f.id;
      const glm::vec3 p = follicle_position(mesh, mesh.points, f);
      for (int k = 0; k < 3; ++k) {
        bary.mutable_data()[i * 3 + std::size_t(k)] = f.barycentric[k];
        position.mutable_data()[i * 3 + std::size_t(k)] = p[k];
      }
      uv.mutable_data()[i * 2] = f.uv.x;
      uv.mutable_data()[i * 2 + 1] = f.uv.y;
      ++i;
    }
  py::list names;
  for (const FeatherSystem& s : gen.groom().systems) names.append(s.name);
  py::dict d;
  d["systems"] = names;
  d["system"] = system;
  d["id"] = id;
  d["triangle"] = triangle;
  d["barycentric"] = bary;
  d["uv"] = uv;
  d["position"] = position;
  return d;
}

// ---------------------------------------------------------------- frames ---

/// A range being written on C++ threads; Python pulls each frame's
/// statistics in frame order, waiting with the GIL released.
class FrameRun {
 public:
  FrameRun(const Generator& gen, std::vector<int> frames, FrameRunOptions options)
      : frames_(std::move(frames)) {
    options.on_frame = [this](const FrameStats& s) {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(stats_json(s));
      ready_.notify_all();
    };
    thread_ = std::thread([this, &gen, options] {
      std::string error;
      bool input = false;
      try {
        write_frames(gen, frames_, options);
      } catch (const InputError& e) {
        error = e.what();
        input = true;
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "frame writing failed";
      }
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = error;
      input_error_ = input;
      finished_ = true;
      ready_.notify_all();
    });
  }
  ~FrameRun() {
    if (thread_.joinable()) {
      py::gil_scoped_release release;
      thread_.join();
    }
  }
  FrameRun(const FrameRun&) = delete;
  FrameRun& operator=(const FrameRun&) = delete;

  /// The next frame's statistics as JSON, or none when the range is done.
  /// Raises the range's error once the frames before it are handed out.
  py::object next() {
    std::string line;
    {
      py::gil_scoped_release release;
      std::unique_lock<std::mutex> lock(mutex_);
      ready_.wait(lock, [&] { return !queue_.empty() || finished_; });
      if (!queue_.empty()) {
        line = std::move(queue_.front());
        queue_.pop_front();
      }
    }
    if (!line.empty()) return py::str(line);
    {
      py::gil_scoped_release release;
      if (thread_.joinable()) thread_.join();
    }
    if (!error_.empty()) {
      const std::string e = std::move(error_);
      error_.clear();
      if (input_error_) throw py::value_error(e);
      throw std::runtime_error(e);
    }
    return py::none();
  }
  std::size_t size() const { return frames_.size(); }

 private:
  const std::vector<int> frames_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::string> queue_;
  bool finished_ = false;
  std::string error_;
  bool input_error_ = false;
  std::thread thread_;
};

std::vector<int> frame_list(const py::object& frames, const Generator& gen) {
  try {
    if (frames.is_none()) {
      std::string range = gen.groom().frames;
      if (range.empty())
        range = std::to_string(gen.cache().first_frame()) + "-" + std::to_string(gen.cache().last_frame());
      return parse_frame_range(range);
    }
    if (py::isinstance<py::str>(frames)) return parse_frame_range(frames.cast<std::string>());
    if (py::isinstance<py::int_>(frames)) return {frames.cast<int>()};
    return frames.cast<std::vector<int>>();
  } catch (const InputError& e) {
    throw py::value_error(e.what());
  }
}

// ------------------------------------------------------------------- RIB ---

py::object rib_value(const RibValue& v) {
  switch (v.kind) {
    case RibValue::Kind::kNumber:
      return py::float_(v.number);
    case RibValue::Kind::kString:
      return py::str(v.text);
    case RibValue::Kind::kNumberArray:
      return py::cast(v.numbers);
    case RibValue::Kind::kStringArray:
      return py::cast(v.strings);
  }
  return py::none();
}

py::list read_rib_requests(const std::string& path) {
  std::string text, why;
  if (!read_file(path, text, &why)) throw py::value_error(path + ": " + why);
  std::vector<RibRequest> requests;
  std::string error;
  {
    py::gil_scoped_release release;
    RibReader reader(text, path);
    if (!reader.read([&](const RibRequest& r) {
          requests.push_back(r);
          return true;
        }))
      error = reader.error();
  }
  if (!error.empty()) throw py::value_error(error);
  py::list out;
  for (const RibRequest& r : requests) {
    py::list args;
    for (const RibValue& v : r.args) args.append(rib_value(v));
    out.append(py::make_tuple(r.name, args, r.line));
  }
  return out;
}

py::dict bake_file(const std::string& rib, const std::string& out, float detail,
                   const std::string& procedural_path, const std::string& archive_path) {
  BakeOptions options;
  options.detail = std::isfinite(detail) ? detail : 1.0e38f;
  options.procedural_path = procedural_path;
  options.archive_path = archive_path;
  BakeStats stats;
  std::string text, error;
  bool ok = false, written = false;
  {
    py::gil_scoped_release release;
    ok = bake_rib(rib, options, text, stats, error);
    if (ok) written = write_file_atomically(out, text, error);
  }
  if (!ok) throw py::value_error(error);
  if (!written) {
    PyErr_SetString(PyExc_OSError, error.c_str());
    throw py::error_already_set();
  }
  py::dict d;
  d["requests"] = stats.requests;
  d["procedurals_expanded"] = stats.procedurals_expanded;
  d["procedurals_kept"] = stats.procedurals_kept;
  d["procedurals_failed"] = stats.procedurals_failed;
  d["archives_inlined"] = stats.archives_inlined;
  d["curves"] = stats.curves;
  d["outside_bound"] = stats.outside_bound;
  d["warnings"] = stats.warnings;
  return d;
}

/// The baker loads feather_detail.so, whose Ri calls resolve against the
/// process's global symbols, as they do in a renderer. Python loads this
/// module and the libraries it needs locally; the stub Ri layer is made
/// global so that the DSO finds it.
void make_ri_global() {
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&RiCurvesV), &info) && info.dli_fname)
    dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
}

}  // namespace

namespace {

/// The feather model: FeatherPose, Feather, FeatherSet.
void bind_model(py::module_& m) {
  py::class_<FeatherPose>(m, "FeatherPose", "The geometry of a feather at one motion sample.")
      .def(py::init<>())
      .def_property(
          "rachis", [](const FeatherPose& p) { return cubic_array(p.rachis); },
          [](FeatherPose& p, const py::object& v) { p.rachis = to_cubic(v, "rachis"); },
          "The rachis' 4 Bezier control points, root first, as a (4, 3) array (a copy: assign "
          "a whole array to change it).")
      .def_property(
          "skin_normal", [](const FeatherPose& p) { return vec3_array(p.skin_normal); },
          [](FeatherPose& p, const py::object& v) { p.skin_normal = to_vec3(v, "skin_normal"); },
          "The unit skin normal at the root.")
      .def(
          "barbs",
          [](const FeatherPose& p, int side, int count) {
            if (side < 0 || side > 1) throw py::value_error("side: 0 (left) or 1 (right)");
            if (count < 0 || count > Limits::kMaxControlBarbs)
              throw py::value_error("count: 0 .. " + std::to_string(Limits::kMaxControlBarbs));
            return barbs_array(p, side, count);
          },
          py::arg("side"), py::arg("count"),
          "The first `count` control barbs of a side (0 left, 1 right) as a (count, 4, 3) array "
          "(a copy).")
      .def(
          "set_barbs",
          [](FeatherPose& p, int side, const py::object& value) {
            if (side < 0 || side > 1) throw py::value_error("side: 0 (left) or 1 (right)");
            const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(value);
            if (!a || a.size() % 12 != 0 || a.size() / 12 > Limits::kMaxControlBarbs)
              throw py::value_error("barbs: expected (count, 4, 3) numbers, count at most " +
                                    std::to_string(Limits::kMaxControlBarbs));
            const float* d = a.data();
            for (py::ssize_t k = 0; k < a.size() / 12; ++k)
              for (int i = 0; i < 4; ++i)
                p.barbs[std::size_t(side)][std::size_t(k)][std::size_t(i)] = {
                    d[(k * 4 + i) * 3], d[(k * 4 + i) * 3 + 1], d[(k * 4 + i) * 3 + 2]};
          },
          py::arg("side"), py::arg("barbs"), "Sets the control barbs of a side from a (count, 4, 3) array.");
  py::bind_vector<std::vector<FeatherPose>>(m, "PoseList");

  py::class_<Feather>(m, "Feather", "One feather of a payload.")
      .def(py::init<>())
      .def_readwrite("id", &Feather::id, "Stable across frames (ribgen's follicle id).")
      .def_readwrite("barb_density", &Feather::barb_density,
                     "Barbs per unit of rachis arc length, per side.")
      .def_readwrite("barb_width_root", &Feather::barb_width_root)
      .def_readwrite("barb_width_tip", &Feather::barb_width_tip)
      .def_readwrite("rachis_width_root", &Feather::rachis_width_root)
      .def_readwrite("rachis_width_tip", &Feather::rachis_width_tip)
      .def_property(
          "color", [](const Feather& f) { return vec3_array(f.color); },
          [](Feather& f, const py::object& v) { f.color = to_vec3(v, "color"); },
          "Base colour, linear RGB (a copy).")
      .def_readwrite("pattern", &Feather::pattern,
                     "Index into the set's patterns, or -1 for none.")
      .def_property(
          "control_params",
          [](const Feather& f) {
            py::list sides;
            for (const ControlParams& p : f.params)
              sides.append(std::vector<float>(p.t.begin(), p.t.begin() + p.count));
            return sides;
          },
          [](Feather& f, const std::vector<std::vector<float>>& sides) {
            if (sides.size() != 2) throw py::value_error("control_params: expected [left, right]");
            for (std::size_t s = 0; s < 2; ++s) {
              if (sides[s].size() > std::size_t(Limits::kMaxControlBarbs))
                throw py::value_error("control_params: at most " +
                                      std::to_string(Limits::kMaxControlBarbs) + " per side");
              f.params[s].count = int(sides[s].size());
              for (std::size_t k = 0; k < sides[s].size(); ++k) f.params[s].t[k] = sides[s][k];
            }
          },
          "Rachis parameters of the control barbs, [left, right] (a copy).")
      .def_readwrite("poses", &Feather::poses, "One FeatherPose per motion sample of the set.")
      .def(
          "control_barbs",
          [](const Feather& f, int side, std::size_t pose) {
            if (side < 0 || side > 1) throw py::value_error("side: 0 (left) or 1 (right)");
            if (pose >= f.poses.size()) throw py::index_error("pose out of range");
            return barbs_array(f.poses[pose], side, f.params[std::size_t(side)].count);
          },
          py::arg("side"), py::arg("pose") = 0,
          "The control barbs of a side at a motion sample, as a (count, 4, 3) array (a copy).")
      .def("validate", [](const Feather& f, int samples) { return validate(f, samples); },
           py::arg("samples"), "Why the feather is not valid for a set of `samples` motion samples, "
                               "or an empty string.");
  py::bind_vector<std::vector<Feather>>(m, "FeatherList");

  py::class_<FeatherSet>(m, "FeatherSet", "Several feathers that travel in one payload.")
      .def(py::init<>())
      .def_readwrite("times", &FeatherSet::times, "Shutter times, one per motion sample.")
      .def_readwrite("ribbons", &FeatherSet::ribbons,
                     "Emit N so that barbs lie in the vane (else they face the camera).")
      .def_readwrite("lod", &FeatherSet::lod,
                     "Barbs per side per pixel of rachis length on screen.")
      .def_readwrite("patterns", &FeatherSet::patterns, "Pattern files the feathers refer to.")
      .def_readwrite("feathers", &FeatherSet::feathers, "The feathers (a live list).")
      .def("validate", [](const FeatherSet& s) { return validate(s); },
           "Why the set is not valid, or an empty string.")
      .def("__len__", [](const FeatherSet& s) { return s.feathers.size(); });
}

/// The payload codec, the expansion and the bound.
void bind_payload(py::module_& m) {
  m.def(
      "decode",
      [](const py::object& payload) { return decode_or_raise(payload_text(payload)); },
      py::arg("payload"), "Decodes a feather_detail payload into a FeatherSet.");
  m.def(
      "encode",
      [](const FeatherSet& set) {
        const std::string why = validate(set);
        if (!why.empty()) throw py::value_error("cannot encode: " + why);
        py::gil_scoped_release release;
        return encode_payload(set);
      },
      py::arg("set"), "Encodes a FeatherSet as the payload string ribgen writes.");
  m.def("expand", &expand_payload, py::arg("payload"), py::arg("detail"),
        "What feather_detail's Subdivide emits for a payload at a detail.");
  m.def(
      "bound",
      [](const py::object& payload) { return bound_tuple(set_bound(decode_or_raise(payload_text(payload)))); },
      py::arg("payload"), "The RIB bound of a payload.");
}

/// The groom.
void bind_groom(py::module_& m) {
  py::class_<Groom>(m, "Groom")
      .def_readonly("path", &Groom::path)
      .def_readonly("folder", &Groom::folder)
      .def_readonly("name", &Groom::name)
      .def_readonly("frames", &Groom::frames)
      .def_readonly("rest_frame", &Groom::rest_frame)
      .def_property_readonly("systems", [](const Groom& g) {
        std::vector<std::string> names;
        for (const FeatherSystem& s : g.systems) names.push_back(s.name);
        return names;
      });
  m.def("load_groom", &load_groom, py::arg("path"));
  m.def("groom_from_json", &groom_from_json, py::arg("text"), py::arg("folder"), py::arg("name"));
}

/// The generator's options, the generator and a range of frames.
void bind_frames(py::module_& m) {
  py::class_<RibgenOptions>(m, "RibgenOptions")
      .def(py::init<>())
      .def_readwrite("out_dir", &RibgenOptions::out_dir)
      .def_readwrite("dso", &RibgenOptions::dso)
      .def_readwrite("procedural_searchpath", &RibgenOptions::procedural_searchpath)
      .def_readwrite("archive_searchpath", &RibgenOptions::archive_searchpath)
      .def_readwrite("archives_only", &RibgenOptions::archives_only)
      .def_readwrite("bake", &RibgenOptions::bake)
      .def_readwrite("bake_procedural_path", &RibgenOptions::bake_procedural_path)
      .def_readwrite("shading_mode", &RibgenOptions::shading_mode)
      .def_readwrite("renderer", &RibgenOptions::renderer)
      .def_property(
          "call",
          [](const RibgenOptions& o) {
            return o.call == RibgenOptions::Call::kProcedural2  ? "procedural2"
                   : o.call == RibgenOptions::Call::kRunProgram ? "runprogram"
                                                                : "dynamicload";
          },
          [](RibgenOptions& o, const std::string& v) {
            if (v == "dynamicload") o.call = RibgenOptions::Call::kDynamicLoad;
            else if (v == "procedural2") o.call = RibgenOptions::Call::kProcedural2;
            else if (v == "runprogram") o.call = RibgenOptions::Call::kRunProgram;
            else throw py::value_error("call: dynamicload, procedural2 or runprogram, not " + v);
          })
      .def_readwrite("procedural2_dso_bound", &RibgenOptions::procedural2_dso_bound)
      .def_readwrite("runprogram", &RibgenOptions::runprogram)
      .def_property(
          "rib_format", [](const RibgenOptions& o) { return std::string(rib_format_name(o.rib_format)); },
          [](RibgenOptions& o, const std::string& v) {
            if (v == "ascii") o.rib_format = RibFormat::kAscii;
            else if (v == "binary") o.rib_format = RibFormat::kBinary;
            else throw py::value_error("rib_format: ascii or binary, not " + v);
          })
      .def_property(
          "rib_compression",
          [](const RibgenOptions& o) { return std::string(rib_compression_name(o.rib_compression)); },
          [](RibgenOptions& o, const std::string& v) {
            if (v == "none") o.rib_compression = RibCompression::kNone;
            else if (v == "gzip") o.rib_compression = RibCompression::kGzip;
            else throw py::value_error("rib_compression: none or gzip, not " + v);
          })
      .def_readwrite("shadows", &RibgenOptions::shadows)
      .def_readwrite("deep_shadows", &RibgenOptions::deep_shadows)
      .def_readwrite("shadow_folder", &RibgenOptions::shadow_folder)
      .def_readwrite("shader_searchpath", &RibgenOptions::shader_searchpath)
      .def_readwrite("measure", &RibgenOptions::measure);

  py::class_<Generator>(m, "Generator")
      .def(py::init(&make_generator), py::arg("groom"), py::arg("options"), py::keep_alive<1, 2>())
      .def("follicle_count", &Generator::follicles)
      .def("follicles", &follicle_arrays)
      .def("frame_file", &Generator::frame_file)
      .def(
          "frames", [](const Generator& g, const py::object& frames) { return frame_list(frames, g); },
          py::arg("frames"));

  py::class_<FrameRun>(m, "FrameRun")
      .def(py::init([](const Generator& gen, const std::vector<int>& frames, int threads,
                       bool reuse_dynamics) {
             FrameRunOptions o;
             o.threads = threads;
             o.reuse_dynamics = reuse_dynamics;
             return std::make_unique<FrameRun>(gen, frames, o);
           }),
           py::arg("generator"), py::arg("frames"), py::arg("threads"), py::arg("reuse_dynamics"),
           py::keep_alive<1, 2>())
      .def("next", &FrameRun::next)
      .def("__len__", &FrameRun::size);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  make_ri_global();
  m.doc() = "The C++ core of the feathers package (use the package, not this module).";
  m.attr("__version__") = FEATHERS_VERSION_STRING;
  m.attr("PAYLOAD_VERSION") = kPayloadVersion;

  bind_model(m);
  bind_payload(m);
  bind_groom(m);
  bind_frames(m);
  m.def("read_rib", &read_rib_requests, py::arg("path"));
  m.def("bake", &bake_file, py::arg("rib"), py::arg("out"), py::arg("detail"),
        py::arg("procedural_path"), py::arg("archive_path"));
}
