// Helpers for the tests that load feather_detail.so with dlopen, as a
// renderer does, with the stub Ri layer underneath: the loaded DSO, capture
// of what one Subdivide or Subdivide2 emits, Bound, ownership of converted data, and capture of
// the process's standard error (where the DSO reports bad payloads).
#pragma once

#include "feathers/ri/procedural_host.h"
#include "feathers/ri/ri_stub.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace dsotest {

namespace ri = feathers::ri;

/// The DSO, loaded once per process. Check is_open() (and error()) first.
inline const ri::ProceduralDso& dso() {
  struct Loaded {
    ri::ProceduralDso dso;
    Loaded() { dso.open(FEATHERS_DSO_PATH); }
  };
  static const Loaded loaded;
  return loaded.dso;
}

/// What one Subdivide call emitted, as recorded by a CaptureTarget.
struct Emission {
  std::string rib;
  std::vector<ri::CapturedCurves> curves;
  std::vector<std::string> errors;
  int open_blocks = 0;
  std::size_t calls = 0;

  /// Total number of curves over every RiCurves call.
  std::size_t curve_count() const {
    std::size_t n = 0;
    for (const auto& c : curves) n += c.nvertices.size();
    return n;
  }
};

/// What call() emits on the calling thread, into a fresh capture.
template <class Call>
Emission capture(Call call) {
  ri::CaptureTarget target;
  {
    ri::TargetScope scope(target);
    call();
  }
  Emission e;
  e.rib = target.text();
  e.curves = target.curves();
  e.errors = target.errors();
  e.open_blocks = target.open_blocks();
  e.calls = target.calls();
  return e;
}

/// Subdivides data at detail on the calling thread with a fresh capture.
inline Emission subdivide(RtPointer data, RtFloat detail) {
  return capture([&] { dso().subdivide(data, detail); });
}

/// Subdivide2 of a parameter list at detail on the calling thread with a
/// fresh capture.
inline Emission subdivide2(const ri::Procedural2Params& params, RtFloat detail) {
  return capture([&] { dso().subdivide2(detail, params.size(), params.tokens(), params.values()); });
}

/// The parameter list ribgen --procedural2 writes for a payload: dsoname,
/// payload and a bound (any: the DSO does not read it).
inline ri::Procedural2Params procedural2_params(const std::string& payload,
                                               const char* token = "string payload") {
  ri::Procedural2Params p;
  p.add_strings("string dsoname", {"feather_detail"});
  p.add_strings(token, {payload});
  p.add_floats("float[6] bound", {-1, 1, -1, 1, -1, 1});
  return p;
}

/// Subdivide2 of a payload, passed as ribgen --procedural2 writes it.
inline Emission render2(const std::string& payload, RtFloat detail) {
  return subdivide2(procedural2_params(payload), detail);
}

/// What the DSO's Bound gives for a payload (shutter open, close).
struct BoundPair {
  RtBound open, close;
};
inline BoundPair bound_of(const std::string& payload) {
  const ri::Procedural2Params p = procedural2_params(payload);
  RtBound result[2];
  dso().bound(p.size(), p.tokens(), p.values(), result);
  BoundPair b;
  for (int i = 0; i < 6; ++i) {
    b.open[i] = result[0][i];
    b.close[i] = result[1][i];
  }
  return b;
}

/// Owns what ConvertParameters returned; frees it (when not NULL) on scope exit.
class Converted {
 public:
  explicit Converted(const char* payload) : data_(dso().convert(payload)) {}
  explicit Converted(const std::string& payload) : Converted(payload.c_str()) {}
  ~Converted() {
    if (data_) dso().free(data_);
  }
  Converted(const Converted&) = delete;
  Converted& operator=(const Converted&) = delete;

  RtPointer get() const { return data_; }

 private:
  RtPointer data_;
};

/// ConvertParameters, one Subdivide at detail, Free.
inline Emission render(const std::string& payload, RtFloat detail) {
  const Converted data(payload);
  return subdivide(data.get(), detail);
}

/// Redirects file descriptor 2 to a temporary file for the object's lifetime
/// (or until finish()), so that what is written to stderr, by this process
/// or the DSO, can be read back.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    file_ = std::tmpfile();
    saved_ = ::dup(2);
    if (file_ && saved_ >= 0) ok_ = ::dup2(::fileno(file_), 2) >= 0;
  }
  ~StderrCapture() { finish(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;

  /// Whether the redirection is in place.
  bool ok() const { return ok_; }

  /// Restores stderr and returns what was written to it meanwhile.
  std::string finish() {
    if (done_) return text_;
    done_ = true;
    std::fflush(stderr);
    if (saved_ >= 0) {
      ::dup2(saved_, 2);
      ::close(saved_);
    }
    if (file_) {
      std::rewind(file_);
      char buf[4096];
      std::size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, file_)) > 0) text_.append(buf, n);
      std::fclose(file_);
    }
    return text_;
  }

 private:
  std::FILE* file_ = nullptr;
  int saved_ = -1;
  bool ok_ = false;
  bool done_ = false;
  std::string text_;
};

/// The lines of text, without their '\n' (a last line without one counts).
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) nl = text.size();
    out.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  return out;
}

}  // namespace dsotest
