#include "feathers/io/rib_walker.h"

#include "feathers/io/output_file.h"

#include <utility>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// The archive a request reads, if it is a well-formed ReadArchive or
/// DelayedReadArchive.
bool archive_of(const RibRequest& r, RibArchive& a) {
  using Kind = RibValue::Kind;
  if (r.name == "ReadArchive" && !r.args.empty() && r.args[0].kind == Kind::kString) {
    a.name = r.args[0].text;
    return true;
  }
  if (r.name == "Procedural" && r.args.size() == 3 && r.args[0].kind == Kind::kString &&
      r.args[0].text == "DelayedReadArchive" && r.args[1].kind == Kind::kStringArray &&
      !r.args[1].strings.empty() && r.args[2].kind == Kind::kNumberArray &&
      r.args[2].numbers.size() == 6) {
    a.name = r.args[1].strings[0];
    a.delayed = true;
    for (std::size_t i = 0; i < 6; ++i) a.bound[i] = float(r.args[2].numbers[i]);
    return true;
  }
  return false;
}

}  // namespace

std::string_view bare_token_name(std::string_view token) {
  const std::size_t space = token.find_last_of(' ');
  return space == std::string_view::npos ? token : token.substr(space + 1);
}

RibWalker::RibWalker(Client& client, Options options)
    : client_(client), options_(std::move(options)), searchpaths_(options_.searchpaths) {}

bool RibWalker::walk(const std::string& path, std::string& error) {
  return read(path, 0, error);
}

const std::string& RibWalker::searchpath(std::string_view key) const {
  static const std::string none;
  const auto it = searchpaths_.find(key);
  return it == searchpaths_.end() ? none : it->second;
}

bool RibWalker::read(const std::string& path, int depth, std::string& error) {
  std::string text;
  if (!read_file(path, text)) {
    error = path + ": cannot read";
    return false;
  }
  const RibPlace at{path, depth};
  RibReader reader(text, path);
  std::string inner;
  const bool ok = reader.read([&](const RibRequest& r) { return take(r, at, inner); },
                              [&](const RibComment& c) { client_.on_comment(c, at); });
  if (!ok) error = inner.empty() ? reader.error() : inner;
  return ok;
}

bool RibWalker::take(const RibRequest& r, const RibPlace& at, std::string& error) {
  ++requests_;
  if (r.name == "Option") set_searchpaths(r);
  RibArchive a;
  if (archive_of(r, a)) {
    const Client::Archive how = client_.on_archive(a, r, at);
    if (how == Client::Archive::kFollow) return follow(a, r, at, error);
    if (how == Client::Archive::kSkip) return true;
  }
  return client_.on_request(r, at, error);
}

void RibWalker::set_searchpaths(const RibRequest& r) {
  using Kind = RibValue::Kind;
  if (r.args.size() < 3 || r.args[0].kind != Kind::kString || r.args[0].text != "searchpath")
    return;
  for (std::size_t i = 1; i + 1 < r.args.size(); i += 2) {
    const RibValue& key = r.args[i];
    const RibValue& val = r.args[i + 1];
    const std::string* value = val.kind == Kind::kString ? &val.text
                               : val.kind == Kind::kStringArray && !val.strings.empty()
                                   ? &val.strings[0]
                                   : nullptr;
    if (key.kind != Kind::kString || !value) continue;
    const std::string name(bare_token_name(key.text));
    const auto def = options_.searchpaths.find(name);
    std::string& path = searchpaths_[name];
    path = expand_searchpath(*value,
                             def == options_.searchpaths.end() ? std::string() : def->second, path);
  }
}

bool RibWalker::follow(RibArchive& a, const RibRequest& r, const RibPlace& at, std::string& error) {
  a.path = find_archive(a.name, searchpath("archive"), at.file);
  if (a.path.empty()) {
    client_.on_archive_missing(a, r, at);
    return true;
  }
  if (at.depth + 1 > options_.max_depth) {
    error = at.where(r.line) + ": archives nested deeper than " +
            std::to_string(options_.max_depth) + " (does \"" + a.name + "\" include itself?)";
    return false;
  }
  client_.on_archive_begin(a, r, at);
  if (!read(a.path, at.depth + 1, error)) return false;
  client_.on_archive_end(a, r, at);
  return true;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
