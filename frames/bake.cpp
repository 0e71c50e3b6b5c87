#include "feathers/frames/bake.h"

#include "feathers/core/rib_writer.h"
#include "feathers/io/procedural2_request.h"
#include "feathers/io/rib_reader.h"
#include "feathers/io/rib_walker.h"
#include "feathers/ri/procedural_host.h"
#include "feathers/ri/ri_stub.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {


class Baker : public RibWalker::Client {
 public:
  Baker(const BakeOptions& options, std::string& out, BakeStats& stats)
      : options_(options), out_(out), rib_(out, options.format), stats_(stats),
        walker_(*this, walker_options(options)) {}

  bool bake(const std::string& path, std::string& error) {
    const bool ok = walker_.walk(path, error);
    stats_.requests = walker_.requests();
    return ok;
  }

 private:
  static RibWalker::Options walker_options(const BakeOptions& options) {
    RibWalker::Options o;
    o.searchpaths = {{"procedural", options.procedural_path}, {"archive", options.archive_path}};
    o.max_depth = options.max_archive_depth;
    return o;
  }

  void on_comment(const RibComment& c, const RibPlace& at) override {
    // The structural header of an inlined archive would be out of place.
    if (at.depth > 0 && c.text.rfind("#", 0) == 0) return;
    rib_.finish();
    if (rib_.format() == RibFormat::kAscii) out_.append(std::size_t(rib_.depth()) * 2, ' ');
    out_ += "#";
    out_ += c.text;
    out_.push_back('\n');
  }

  void copy(const RibRequest& r) {
    rib_.request(r.name);
    for (const RibValue& v : r.args) {
      switch (v.kind) {
        case RibValue::Kind::kNumber: rib_.raw(v.text); break;
        case RibValue::Kind::kString: rib_.str(v.text); break;
        case RibValue::Kind::kNumberArray: {
          std::string a = "[";
          for (std::size_t i = 0; i < v.numbers_text.size(); ++i) {
            if (i) a.push_back(' ');
            a += v.numbers_text[i];
          }
          a.push_back(']');
          rib_.raw(a);
          break;
        }
        case RibValue::Kind::kStringArray: {
          std::vector<const char*> p;
          for (const auto& s : v.strings) p.push_back(s.c_str());
          rib_.strings(p.data(), p.size());
          break;
        }
      }
    }
  }

  void warn(const std::string& file, int line, const std::string& what) {
    stats_.warnings.push_back(file + ":" + std::to_string(line) + ": " + what);
  }

  bool on_request(const RibRequest& r, const RibPlace& at, std::string&) override {
    if (r.name == "Procedural" && r.args.size() == 3 &&
        r.args[0].kind == RibValue::Kind::kString && r.args[0].text == "DynamicLoad" &&
        r.args[1].kind == RibValue::Kind::kStringArray && r.args[1].strings.size() >= 2 &&
        r.args[2].kind == RibValue::Kind::kNumberArray && r.args[2].numbers.size() == 6)
      return expand_procedural(r, at.file);
    if (r.name == "Procedural2") return expand_procedural2(r, at.file);
    copy(r);
    return true;
  }

  // ReadArchive and DelayedReadArchive are inlined, unless asked not to; a
  // DelayedReadArchive inside an attribute block, what it holds checked
  // against its bound.
  Archive on_archive(const RibArchive&, const RibRequest&, const RibPlace&) override {
    return options_.inline_archives ? Archive::kFollow : Archive::kAsRequest;
  }

  void on_archive_missing(const RibArchive& a, const RibRequest& r, const RibPlace& at) override {
    warn(at.file, r.line,
         std::string(a.request_name()) + " \"" + a.name +
             "\": archive not found, request copied as is");
    copy(r);
  }

  void on_archive_begin(const RibArchive& a, const RibRequest&, const RibPlace&) override {
    ++stats_.archives_inlined;
    if (a.delayed) enclosing_.push_back(a.bound);
    rib_.comment(std::string(a.request_name()) + " \"" + a.name + "\"");
    if (a.delayed) rib_.request("AttributeBegin");
  }

  void on_archive_end(const RibArchive& a, const RibRequest&, const RibPlace&) override {
    if (!a.delayed) return;
    enclosing_.pop_back();
    rib_.request("AttributeEnd");
  }

  ri::ProceduralDso* load(const std::string& name, const std::string& file, int line) {
    const std::string& searchpath = walker_.searchpath("procedural");
    const std::string path = ri::find_procedural(name, searchpath);
    if (path.empty()) {
      warn(file, line, "procedural \"" + name + "\" not found on the search path \"" +
                           searchpath + "\", request copied as is");
      return nullptr;
    }
    auto it = dsos_.find(path);
    if (it == dsos_.end()) {
      auto dso = std::make_unique<ri::ProceduralDso>();
      if (!dso->open(path)) {
        warn(file, line, dso->error() + ", request copied as is");
        dso.reset();
      }
      it = dsos_.emplace(path, std::move(dso)).first;
    }
    return it->second.get();
  }

  /// Counts CVs outside the box, each grown by its curve's half-width.
  std::size_t outside(const ri::CapturedCurves& c, const float bound[6]) const {
    const ri::CapturedParam* P = c.find("P");
    const ri::CapturedParam* width = c.find("width");
    const ri::CapturedParam* cw = c.find("constantwidth");
    if (!P) return 0;
    std::size_t bad = 0, vertex = 0, varying = 0;
    for (std::size_t i = 0; i < c.nvertices.size(); ++i) {
      const std::size_t nv = std::size_t(c.nvertices[i]);
      const std::size_t nvar = c.type == "cubic" ? (nv - 4) / 3 + 2 : nv;
      float w = cw && !cw->values.empty() ? cw->values[0] : 1.0f;  // RISpec's default width
      if (width) {
        w = 0.0f;
        for (std::size_t k = varying; k < varying + nvar && k < width->values.size(); ++k)
          w = std::max(w, width->values[k]);
      }
      const float h = 0.5f * w;
      for (std::size_t v = vertex; v < vertex + nv && 3 * v + 2 < P->values.size(); ++v)
        for (int a = 0; a < 3; ++a) {
          const float x = P->values[3 * v + std::size_t(a)];
          if (x - h < bound[2 * a] || x + h > bound[2 * a + 1]) {
            ++bad;
            break;
          }
        }
      vertex += nv;
      varying += nvar;
    }
    return bad;
  }

  /// The request copied as is, counted as kept, with why.
  bool keep(const RibRequest& r, const std::string& file, const std::string& why) {
    if (!why.empty()) warn(file, r.line, why + ", request copied as is");
    ++stats_.procedurals_kept;
    copy(r);
    return true;
  }

  /// Procedural "DynamicLoad" ["dso" "payload"] [bound]: the classic ABI.
  bool expand_procedural(const RibRequest& r, const std::string& file) {
    const std::string& name = r.args[1].strings[0];
    const std::string& payload = r.args[1].strings[1];
    ri::ProceduralDso* dso = load(name, file, r.line);
    if (!dso) return keep(r, file, "");
    if (!dso->has_classic())
      return keep(r, file, "\"" + name + "\" has no ConvertParameters, Subdivide and Free");
    ri::CaptureTarget capture(options_.format);
    {
      ri::TargetScope scope(capture);
      RtPointer data = dso->convert(payload.c_str());
      if (!data) {
        ++stats_.procedurals_failed;
        warn(file, r.line, "\"" + name + "\" refused its payload; nothing rendered for it");
        return true;
      }
      dso->subdivide(data, options_.detail);
      dso->free(data);
    }
    float bound[6];
    for (int i = 0; i < 6; ++i) bound[i] = float(r.args[2].numbers[std::size_t(i)]);
    emit_captured(capture, bound, name, "Procedural's", file, r.line);
    return true;
  }

  /// Procedural2 "DynamicLoad" "SimpleBound"|"DSOBound" params: Subdivide2,
  /// checked against the bound the request names or the DSO's Bound gives.
  bool expand_procedural2(const RibRequest& r, const std::string& file) {
    Procedural2Request p;
    std::string why;
    if (!parse_procedural2(r, p, why)) return keep(r, file, why);
    ri::ProceduralDso* dso = load(p.dsoname, file, r.line);
    if (!dso) return keep(r, file, "");
    if (!dso->has_procedural2()) return keep(r, file, "\"" + p.dsoname + "\" has no Subdivide2");
    float bound[6];
    if (!procedural2_box(p, *dso, bound, why)) return keep(r, file, why);
    ri::CaptureTarget capture(options_.format);
    {
      ri::TargetScope scope(capture);
      dso->subdivide2(options_.detail, p.params.size(), p.params.tokens(), p.params.values());
    }
    if (capture.calls() == 0) {
      ++stats_.procedurals_failed;
      warn(file, r.line, "\"" + p.dsoname + "\" emitted nothing (a bad payload?)");
      return true;
    }
    emit_captured(capture, bound, p.dsoname, p.bound == "DSOBound" ? "DSO's Bound" : "Procedural2's",
                  file, r.line);
    return true;
  }

  /// Writes what a procedural emitted into the flat RIB, re-indented, after
  /// checking every CV against its bound and those of the archives around.
  void emit_captured(ri::CaptureTarget& capture, const float bound[6], const std::string& name,
                     const std::string& whose, const std::string& file, int line) {
    ++stats_.procedurals_expanded;
    for (const std::string& e : capture.errors())
      warn(file, line, "\"" + name + "\" made a bad Ri call: " + e);
    std::size_t bad = 0, bad_archive = 0;
    for (const ri::CapturedCurves& c : capture.curves()) {
      stats_.curves += c.nvertices.size();
      bad += outside(c, bound);
      for (const auto& b : enclosing_) bad_archive += outside(c, b.data());
    }
    if (bad) {
      stats_.outside_bound += bad;
      warn(file, line, "\"" + name + "\" emitted " + std::to_string(bad) + " CVs outside the " +
                           whose + " bound");
    }
    if (bad_archive) {
      stats_.outside_bound += bad_archive;
      warn(file, line, "\"" + name + "\" emitted " + std::to_string(bad_archive) +
                           " CVs outside the bound of the DelayedReadArchive holding it");
    }
    // Re-indented to the current nesting (in binary, as it is).
    rib_.splice(capture.text());
  }

  const BakeOptions& options_;
  std::string& out_;
  RibWriter rib_;
  BakeStats& stats_;
  RibWalker walker_;
  std::map<std::string, std::unique_ptr<ri::ProceduralDso>> dsos_;
  std::vector<std::array<float, 6>> enclosing_;  ///< bounds of the archives being inlined
};

}  // namespace

bool bake_rib(const std::string& input_path, const BakeOptions& options, std::string& out,
              BakeStats& stats, std::string& error) {
  Baker baker(options, out, stats);
  return baker.bake(input_path, error);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
