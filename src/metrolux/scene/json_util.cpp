#include "metrolux/scene/json_util.h"

#include "metrolux/scene/loader_util.h"
#include "metrolux/util/checked.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <cmath>
#include <cstring>
#include <limits>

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
float real(const json& v, const Where& w) {
  const double d = number(v, w);
  if (!finite_as_float(d))
    fail("{}: key '{}': {} is not finite as a 32-bit float (overflow: |value| must be at most {:g})", w.file, w.key,
         v.dump(), double(std::numeric_limits<float>::max()));
  return static_cast<float>(d);
}
float real_in(const json& v, const Where& w, const Bound<float>& range) {
  const float f = real(v, w);
  if (!range.contains(f))
    fail("{}: key '{}': {} is out of range (must be in {})", w.file, w.key, v.dump(), range.text());
  return f;
}
long long integer(const json& v, const Where& w) {
  if (v.is_number_unsigned()) {
    if (const auto i = checked_cast<long long>(v.get<uint64_t>())) return *i;
    fail("{}: key '{}': {} is too large (overflow: integers must be below 2^63)", w.file, w.key, v.dump());
  }
  if (v.is_number_integer()) return v.get<long long>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (const auto i = checked_cast<long long>(d)) return *i;
    if (d == std::floor(d))
      fail("{}: key '{}': {} is too large (overflow: integers must be below 2^63)", w.file, w.key, v.dump());
  }
  type_error(w, "an integer", v);
}
long long integer_in(const json& v, const Where& w, long long lo, long long hi) {
  const long long i = integer(v, w);
  if (i < lo || i > hi)
    fail("{}: key '{}': {} is out of range (must be an integer in [{}, {}])", w.file, w.key, i, lo, hi);
  return i;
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
  return {real(v[0], w), real(v[1], w), real(v[2], w)};
}
Rgb rgb(const json& v, const Where& w) {
  if (v.is_number()) return Rgb(real(v, w));
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    type_error(w, "a number or an array of 3 numbers", v);
  return {real(v[0], w), real(v[1], w), real(v[2], w)};
}
void warn_unknown_keys(const json& v, const Where& w, std::initializer_list<const char*> known) {
  for (const auto& item : v.items()) {
    bool found = false;
    for (const char* k : known) found = found || item.key() == k;
    if (!found) log::warn("{}: unknown key '{}' ignored", w.file, (w / item.key()).key);
  }
}

}  // namespace metrolux::json_util
