#include "feathers/io/procedural2_request.h"

#include <algorithm>

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

/// The name a token declares: its last word ("string dsoname": "dsoname").
std::string name_of(const std::string& token) {
  const std::size_t end = token.find_last_not_of(" \t");
  if (end == std::string::npos) return {};
  const std::size_t start = token.find_last_of(" \t", end);
  return token.substr(start == std::string::npos ? 0 : start + 1,
                      end - (start == std::string::npos ? 0 : start + 1) + 1);
}

}  // namespace

bool parse_procedural2(const RibRequest& r, Procedural2Request& out, std::string& why) {
  using Kind = RibValue::Kind;
  const auto& a = r.args;
  if (a.size() < 2 || a[0].kind != Kind::kString || a[1].kind != Kind::kString) {
    why = "Procedural2: expected a subdivide and a bound function name";
    return false;
  }
  out = Procedural2Request{};
  out.subdivide = a[0].text;
  out.bound = a[1].text;
  if (out.subdivide != "DynamicLoad") {
    why = "Procedural2 \"" + out.subdivide + "\": only \"DynamicLoad\" is expanded";
    return false;
  }
  if (out.bound != "SimpleBound" && out.bound != "DSOBound") {
    why = "Procedural2: bound function \"" + out.bound +
          "\", expected \"SimpleBound\" or \"DSOBound\"";
    return false;
  }
  if ((a.size() - 2) % 2 != 0) {
    why = "Procedural2: the parameter list has a token without a value";
    return false;
  }
  for (std::size_t i = 2; i + 1 < a.size(); i += 2) {
    if (a[i].kind != Kind::kString) {
      why = "Procedural2: parameter " + std::to_string((i - 2) / 2) + " has no token";
      return false;
    }
    const std::string& token = a[i].text;
    const RibValue& v = a[i + 1];
    const std::string name = name_of(token);
    switch (v.kind) {
      case Kind::kString:
        out.params.add_strings(token, {v.text});
        if (name == "dsoname") out.dsoname = v.text;
        break;
      case Kind::kStringArray:
        out.params.add_strings(token, v.strings);
        if (name == "dsoname" && !v.strings.empty()) out.dsoname = v.strings[0];
        break;
      case Kind::kNumber:
        out.params.add_floats(token, {float(v.number)});
        break;
      case Kind::kNumberArray: {
        std::vector<float> f(v.numbers.begin(), v.numbers.end());
        if (name == "bound" && f.size() == 6) {
          out.has_box = true;
          std::copy(f.begin(), f.end(), out.box);
        }
        out.params.add_floats(token, std::move(f));
        break;
      }
    }
  }
  if (out.dsoname.empty()) {
    why = "Procedural2: no \"string dsoname\" parameter";
    return false;
  }
  if (out.bound == "SimpleBound" && !out.has_box) {
    why = "Procedural2 \"SimpleBound\": no \"float[6] bound\" parameter";
    return false;
  }
  return true;
}

bool procedural2_box(const Procedural2Request& r, const ri::ProceduralDso& dso, float box[6],
                     std::string& why) {
  if (r.bound == "SimpleBound") {
    std::copy(r.box, r.box + 6, box);
    return true;
  }
  if (!dso.has_bound()) {
    why = "\"" + r.dsoname + "\" has no Bound for \"DSOBound\"";
    return false;
  }
  RtBound result[2] = {{0, 0, 0, 0, 0, 0}, {0, 0, 0, 0, 0, 0}};
  dso.bound(r.params.size(), r.params.tokens(), r.params.values(), result);
  for (int i = 0; i < 3; ++i) {
    box[2 * i] = std::min(result[0][2 * i], result[1][2 * i]);
    box[2 * i + 1] = std::max(result[0][2 * i + 1], result[1][2 * i + 1]);
  }
  return true;
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
