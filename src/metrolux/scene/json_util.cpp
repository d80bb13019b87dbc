#include "metrolux/scene/json_util.h"

#include "metrolux/scene/loader_util.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <cstring>

namespace metrolux::json_util {

json parse_file(const std::string& path) {
  std::string text = read_file_bytes(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // nlohmann's message already carries "at line L, column C".
    fail("{}: invalid JSON (malformed): {}", path, e.what());
  } catch (const json::exception& e) {  // e.g. out_of_range 406: a number like 1e400 (found by fuzzing)
    fail("{}: invalid JSON: {}", path, e.what());
  }
}

void type_error(const Where& w, const char* expected, const json& got) {
  fail("{}: key '{}': expected {}, got {} (wrong type)", w.file, w.key, expected, got.type_name());
}

const json& object(const json& v, const Where& w) {
  if (!v.is_object()) type_error(w, "an object", v);
  return v;
}
const json& array(const json& v, const Where& w) {
  if (!v.is_array()) type_error(w, "an array", v);
  return v;
}
double number(const json& v, const Where& w) {
  if (!v.is_number()) type_error(w, "a number", v);
  return v.get<double>();
}
long long integer(const json& v, const Where& w) {
  if (v.is_number_integer()) return v.get<long long>();
  if (v.is_number_float()) {
    double d = v.get<double>();
    if (d == std::floor(d) && std::abs(d) < 9e18) return static_cast<long long>(d);
  }
  type_error(w, "an integer", v);
}
bool boolean(const json& v, const Where& w) {
  if (!v.is_boolean()) type_error(w, "true or false", v);
  return v.get<bool>();
}
std::string string(const json& v, const Where& w) {
  if (!v.is_string()) type_error(w, "a string", v);
  return v.get<std::string>();
}
Vec3 vec3(const json& v, const Where& w) {
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    type_error(w, "an array of 3 numbers", v);
  return {v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
}
Rgb rgb(const json& v, const Where& w) {
  if (v.is_number()) return Rgb(v.get<float>());
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    type_error(w, "a number or an array of 3 numbers", v);
  return {v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
}
void warn_unknown_keys(const json& v, const Where& w, std::initializer_list<const char*> known) {
  for (const auto& item : v.items()) {
    bool found = false;
    for (const char* k : known) found = found || item.key() == k;
    if (!found) log::warn("{}: unknown key '{}' ignored", w.file, (w / item.key()).key);
  }
}

}  // namespace metrolux::json_util
