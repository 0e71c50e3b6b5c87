#include "feathers/frames/bake.h"

#include "feathers/io/output_file.h"

#include "feathers/core/rib_writer.h"
#include "feathers/io/procedural2_request.h"
#include "feathers/io/rib_reader.h"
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


class Baker {
 public:
  Baker(const BakeOptions& options, std::string& out, BakeStats& stats)
      : options_(options), out_(out), rib_(out, options.format), stats_(stats),
        procedural_path_(options.procedural_path), archive_path_(options.archive_path) {}

  bool bake(const std::string& path, int depth, std::string& error) {
    std::string text;
    if (!read_file(path, text)) {
      error = path + ": cannot read";
      return false;
    }
    RibReader reader(text, path);
    std::string inner_error;
    const bool ok = reader.read(
        [&](const RibRequest& r) { return request(r, path, depth, inner_error); },
        [&](const RibComment& c) { comment(c, depth); });
    if (!ok) {
      error = inner_error.empty() ? reader.error() : inner_error;
      return false;
    }
    return true;
  }

 private:
  void comment(const RibComment& c, int depth) {
    // The structural header of an inlined archive would be out of place.
    if (depth > 0 && c.text.rfind("#", 0) == 0) return;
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

  bool request(const RibRequest& r, const std::string& file, int depth, std::string& error) {
    ++stats_.requests;
    if (r.name == "Option" && r.args.size() >= 3 && r.args[0].kind == RibValue::Kind::kString &&
        r.args[0].text == "searchpath") {
      for (std::size_t i = 1; i + 1 < r.args.size(); i += 2) {
        const RibValue& key = r.args[i];
        const RibValue& val = r.args[i + 1];
        const std::string* value = val.kind == RibValue::Kind::kString ? &val.text
                                   : (val.kind == RibValue::Kind::kStringArray && !val.strings.empty())
                                       ? &val.strings[0]
                                       : nullptr;
        if (key.kind != RibValue::Kind::kString || !value) continue;
        if (key.text == "procedural" || key.text == "string procedural")
          procedural_path_ = expand_searchpath(*value, options_.procedural_path, procedural_path_);
        if (key.text == "archive" || key.text == "string archive")
          archive_path_ = expand_searchpath(*value, options_.archive_path, archive_path_);
      }
    }
    if (r.name == "Procedural" && r.args.size() == 3 &&
        r.args[0].kind == RibValue::Kind::kString && r.args[0].text == "DynamicLoad" &&
        r.args[1].kind == RibValue::Kind::kStringArray && r.args[1].strings.size() >= 2 &&
        r.args[2].kind == RibValue::Kind::kNumberArray && r.args[2].numbers.size() == 6)
      return expand_procedural(r, file);
    if (r.name == "Procedural2") return expand_procedural2(r, file);
    if (options_.inline_archives && r.name == "ReadArchive" && !r.args.empty() &&
        r.args[0].kind == RibValue::Kind::kString)
      return inline_archive(r, r.args[0].text, nullptr, file, depth, error);
    // Procedural "DelayedReadArchive" ["file"] [bound] (RISpec 3.2, 5.7).
    if (options_.inline_archives && r.name == "Procedural" && r.args.size() == 3 &&
        r.args[0].kind == RibValue::Kind::kString && r.args[0].text == "DelayedReadArchive" &&
        r.args[1].kind == RibValue::Kind::kStringArray && !r.args[1].strings.empty() &&
        r.args[2].kind == RibValue::Kind::kNumberArray && r.args[2].numbers.size() == 6)
      return inline_archive(r, r.args[1].strings[0], &r.args[2].numbers, file, depth, error);
    copy(r);
    return true;
  }

  std::string find_archive(const std::string& name, const std::string& including) const {
    return feathers::find_archive(name, archive_path_, including);
  }

  /// Inlines a ReadArchive, or a DelayedReadArchive (bound given) inside an
  /// attribute block, checking what it holds against its bound.
  bool inline_archive(const RibRequest& r, const std::string& name,
                      const std::vector<double>* bound, const std::string& file, int depth,
                      std::string& error) {
    const std::string what = bound ? "DelayedReadArchive" : "ReadArchive";
    const std::string path = find_archive(name, file);
    if (path.empty()) {
      warn(file, r.line, what + " \"" + name + "\": archive not found, request copied as is");
      copy(r);
      return true;
    }
    if (depth + 1 > options_.max_archive_depth) {
      error = file + ":" + std::to_string(r.line) + ": archives nested deeper than " +
              std::to_string(options_.max_archive_depth) + " (does \"" + name +
              "\" include itself?)";
      return false;
    }
    ++stats_.archives_inlined;
    if (bound) {
      std::array<float, 6> b;
      for (int i = 0; i < 6; ++i) b[std::size_t(i)] = float((*bound)[std::size_t(i)]);
      enclosing_.push_back(b);
    }
    rib_.comment(what + " \"" + name + "\"");
    if (bound) rib_.request("AttributeBegin");
    const bool ok = bake(path, depth + 1, error);
    if (bound) enclosing_.pop_back();
    if (!ok) return false;
    if (bound) rib_.request("AttributeEnd");
    return true;
  }

  ri::ProceduralDso* load(const std::string& name, const std::string& file, int line) {
    const std::string path = ri::find_procedural(name, procedural_path_);
    if (path.empty()) {
      warn(file, line, "procedural \"" + name + "\" not found on the search path \"" +
                           procedural_path_ + "\", request copied as is");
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
  std::string procedural_path_;
  std::string archive_path_;
  std::map<std::string, std::unique_ptr<ri::ProceduralDso>> dsos_;
  std::vector<std::array<float, 6>> enclosing_;  ///< bounds of the archives being inlined
};

}  // namespace

bool bake_rib(const std::string& input_path, const BakeOptions& options, std::string& out,
              BakeStats& stats, std::string& error) {
  Baker baker(options, out, stats);
  return baker.bake(input_path, 0, error);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
