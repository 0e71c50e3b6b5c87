// Reading RIB: requests and their arguments.
//
// The reader splits a RIB stream into requests (a name followed by its
// arguments: numbers, strings, and arrays of either) in either encoding of
// RISpec 3.2 appendix C, mixed in one stream as the encoding allows:
//
// - ASCII: '#' starts a comment to the end of the line, strings are
//   double-quoted with backslash escapes (\n \r \t \b \f \\ \" and octal
//   \ooo, and a backslash-newline that continues the line), arrays are in
//   square brackets.
// - Binary (every byte from 0200 up starts a token): integers and fixed-point
//   numbers 0200+4d+w, strings 0220+w and 0240+l, floats 0244 and doubles
//   0245, request codes defined by 0314 and used by 0246, float arrays
//   0310+l, string tokens defined by 0315+w and interpolated by 0317+w.
//   Encoded values may stand inside ASCII brackets (arrays of integers or
//   strings). A binary number's text (RibValue::text, numbers_text) is its
//   shortest round-trip form: a float exactly as the ASCII writer spells it.
//   The reserved bytes (0247-0307, 0321-0377) are errors.
//
// A stream that starts with the gzip magic bytes (037 0213) is inflated
// first, transparently. What a stream may decode to is bounded (max_bytes():
// FEATHERS_MAX_RIB_BYTES, see input_limits.h): the inflated stream, the
// strings of one request, the strings it defines; a stream over it is
// refused with a message, so a gzip bomb or a binary stream interpolating one
// long string over and over cannot exhaust memory.
//
// Errors name the file and, in ASCII, the line ("file:line: what"), in
// binary the byte ("file:byte N: what"; offsets count the inflated stream
// of a gzip file).
#pragma once

#include "feathers/core/version.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

/// One argument of a request.
struct RibValue {
  enum class Kind { kNumber, kString, kNumberArray, kStringArray };
  Kind kind = Kind::kNumber;
  double number = 0.0;
  std::string text;  ///< kString; and the number exactly as written, for kNumber
  std::vector<double> numbers;
  std::vector<std::string> numbers_text;  ///< as written
  std::vector<std::string> strings;
};

struct RibRequest {
  std::string name;
  std::vector<RibValue> args;
  int line = 0;            ///< where the request name stands (ASCII lines before it)
  std::size_t offset = 0;  ///< the byte of the name or code in the (inflated) stream
};

/// A comment, in stream order: "##" structural comments and "#" ones.
struct RibComment {
  std::string text;  ///< without the leading '#'
  int line = 0;
};

class RibReader {
 public:
  using RequestFn = std::function<bool(const RibRequest&)>;
  using CommentFn = std::function<void(const RibComment&)>;

  /// name is used in messages ("scene.rib"). text is ASCII or binary RIB,
  /// or either gzip-compressed; it must outlive the reader.
  RibReader(std::string_view text, std::string name);

  /// Bytes the stream may decode to (see above); by default
  /// FEATHERS_MAX_RIB_BYTES or kMaxRibBytes. Set before read().
  void set_max_bytes(std::size_t n) { max_bytes_ = n; }
  /// Whether the stream was gzip-compressed (known once read() has begun).
  bool compressed() const { return compressed_; }

  /// Calls on_request for every request in order (stop by returning false)
  /// and on_comment for comments. Returns false with error() on a syntax
  /// error, or when on_request returned false.
  bool read(const RequestFn& on_request, const CommentFn& on_comment = {});

  /// "file:line: what" (ASCII), "file:byte N: what" (binary).
  const std::string& error() const { return error_; }

 private:
  /// A binary token, decoded (definitions are taken in and give kNone).
  struct Token {
    enum class Kind { kNone, kRequest, kNumber, kString, kFloatArray } kind = Kind::kNone;
    std::string text;  ///< kRequest: the name; kString: the string; kNumber: as text
    double number = 0.0;
    std::size_t offset = 0;
  };
  bool fail(const std::string& what);
  bool fail_at(std::size_t offset, const std::string& what);
  bool inflate();
  void skip_space_and_comments(std::vector<RibComment>* comments);
  bool read_string(std::string& out);
  bool read_number(double& v, std::string& text);
  bool read_array(RibValue& v);
  bool read_binary(Token& t, RibValue& array);  ///< array: a 0310 float array
  bool read_float_array(std::size_t at, unsigned char code, Token& t, RibValue& array);
  bool read_definition(std::size_t at, unsigned char code);  ///< 0314 and 0315-0316
  bool read_definition_string(std::size_t at, std::string& out);
  bool take(std::size_t at, std::size_t n, const char* what);
  std::uint64_t unsigned_be(std::size_t n);
  bool count_bytes(std::size_t n);

  std::string_view text_;
  std::string name_;
  std::string inflated_;
  std::size_t pos_ = 0;
  int line_ = 1;
  std::string error_;
  std::size_t max_bytes_ = 0;  ///< 0: from the environment
  bool compressed_ = false;
  bool prepared_ = false;  ///< inflate() has run
  std::size_t request_bytes_ = 0;  ///< decoded string bytes of the current request
  std::size_t defined_bytes_ = 0;  ///< bytes held by defined strings
  std::vector<std::string> request_codes_ = std::vector<std::string>(256);
  std::unordered_map<std::uint32_t, std::string> defined_strings_;
};

/// A RIB search path (Option "searchpath") with '@' replaced by `def` (the
/// default path) and '&' by `previous` (the path in force before), empty
/// pieces dropped: "a:@:&" with def "d" and previous "p" is "a:d:p".
std::string expand_searchpath(const std::string& value, const std::string& def,
                              const std::string& previous);

/// Where a ReadArchive or DelayedReadArchive named `name` in the file
/// `including` is found: an absolute name as it is, else the first folder of
/// `searchpath` (colon-separated, already expanded), then ".", then the
/// including file's folder, holding a regular file of that name. Empty when
/// none does.
std::string find_archive(const std::string& name, const std::string& searchpath,
                         const std::string& including);

FEATHERS_NAMESPACE_END
}  // namespace feathers
