// Walking a RIB file as a renderer reads it: its requests in order, with the
// archives it names read in their place.
//
// The walker reads a file with RibReader and hands each request to its
// client. It follows the two requests that read another file where they
// stand (RISpec 3.2, 5.7), when the client asks it to:
//
//   ReadArchive "name"
//   Procedural "DelayedReadArchive" ["name"] [xmin xmax ymin ymax zmin zmax]
//
// The name is looked up with find_archive() on the archive search path in
// force. It keeps the search paths that Option "searchpath" sets, for every
// key ("archive", "procedural", "texture", ...; a key given with its type,
// "string archive", counts as its bare name): a value's '@' stands for the
// key's default path and '&' for the path in force before
// (expand_searchpath()). Search paths are global state: an archive that sets
// one sets it for the rest of the walk.
//
// Errors, which stop the walk: a file that cannot be read ("FILE: cannot
// read"), malformed RIB (RibReader's "FILE:LINE: what"), archives nested
// deeper than max_depth ("FILE:LINE: archives nested deeper than N (does
// \"NAME\" include itself?)", FILE:LINE the innermost request), and whatever
// the client stops it with. An archive that is not found is the client's to
// report (Client::on_archive_missing), and the walk goes on.
//
// Not thread-safe: one walk at a time, on one thread, per walker.
#pragma once

#include "feathers/core/version.h"
#include "feathers/io/rib_reader.h"

#include <array>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// Where a request stands: the file it was read from (as found on the
/// search path, or as given for the first) and how many archives deep
/// (0: the file the walk began with).
struct RibPlace {
  std::string file;
  int depth = 0;
  /// "FILE:LINE", for messages about the request on that line.
  std::string where(int line) const { return file + ":" + std::to_string(line); }
};

/// A ReadArchive or DelayedReadArchive request.
struct RibArchive {
  std::string name;                 ///< as written in the RIB
  bool delayed = false;             ///< Procedural "DelayedReadArchive"
  std::array<float, 6> bound = {};  ///< delayed only: its bound, object space
  std::string path;                 ///< where it was found; empty when not found
  /// "ReadArchive" or "DelayedReadArchive".
  const char* request_name() const { return delayed ? "DelayedReadArchive" : "ReadArchive"; }
};

class RibWalker {
 public:
  /// What the walk hands its requests to. Only on_request and
  /// on_archive_missing must be given.
  class Client {
   public:
    /// How an archive request is taken.
    enum class Archive {
      kFollow,     ///< the archive's file is read in its place
      kSkip,       ///< nothing is done with it
      kAsRequest,  ///< handed to on_request as any other request
    };
    virtual ~Client() = default;
    /// Every request read, but the archive requests followed or skipped.
    /// Return false, with error ("FILE:LINE: what"), to stop the walk.
    virtual bool on_request(const RibRequest& r, const RibPlace& at, std::string& error) = 0;
    /// Every comment, in stream order with the requests.
    virtual void on_comment(const RibComment& c, const RibPlace& at) {
      (void)c;
      (void)at;
    }
    /// An archive request, before it is looked for (a.path is empty yet).
    virtual Archive on_archive(const RibArchive& a, const RibRequest& r, const RibPlace& at) {
      (void)a;
      (void)r;
      (void)at;
      return Archive::kFollow;
    }
    /// An archive to follow that is not found on the search path (nor
    /// beside the file naming it). The walk goes on after the request.
    virtual void on_archive_missing(const RibArchive& a, const RibRequest& r,
                                    const RibPlace& at) = 0;
    /// Just before the archive's file (a.path) is read, and just after it
    /// was read whole; at is where the request stands. on_archive_end is
    /// not called when reading it failed.
    virtual void on_archive_begin(const RibArchive& a, const RibRequest& r, const RibPlace& at) {
      (void)a;
      (void)r;
      (void)at;
    }
    virtual void on_archive_end(const RibArchive& a, const RibRequest& r, const RibPlace& at) {
      (void)a;
      (void)r;
      (void)at;
    }
  };

  struct Options {
    /// What '@' stands for in Option "searchpath", per bare key
    /// ({"archive", ...}, {"procedural", ...}); also each key's path before
    /// the RIB sets one. A key not listed has the empty default.
    std::map<std::string, std::string, std::less<>> searchpaths;
    /// Archives nested deeper than this are an error (a file including
    /// itself, directly or not).
    int max_depth = 16;
  };

  /// The client must outlive the walker.
  RibWalker(Client& client, Options options);

  /// Walks the file at path. False with error (see above) when the walk
  /// stopped; requests before the error were handed on.
  bool walk(const std::string& path, std::string& error);

  /// The search path in force for a bare key ("archive", "procedural",
  /// "texture"): its default until the RIB sets one. Empty for a key with
  /// neither.
  const std::string& searchpath(std::string_view key) const;

  /// Requests read so far, in every file (the archive requests too).
  std::size_t requests() const { return requests_; }

 private:
  bool read(const std::string& path, int depth, std::string& error);
  bool take(const RibRequest& r, const RibPlace& at, std::string& error);
  void set_searchpaths(const RibRequest& r);
  bool follow(RibArchive& a, const RibRequest& r, const RibPlace& at, std::string& error);

  Client& client_;
  Options options_;
  std::map<std::string, std::string, std::less<>> searchpaths_;
  std::size_t requests_ = 0;
};

/// The bare name of a parameter token: "string archive" is "archive",
/// "uniform float Kd" is "Kd", "Kd" is itself.
std::string_view bare_token_name(std::string_view token);

FEATHERS_NAMESPACE_END
}  // namespace feathers
