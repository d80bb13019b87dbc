#pragma once
// Typed access to nlohmann::json values for the scene-file readers: every accessor takes the
// file and the key path ("meshes[0].transform.scale") so a wrong type throws Error naming both.
#include "metrolux/math/vec.h"
#include "metrolux/util/bound.h"

#include <nlohmann/json.hpp>

#include <initializer_list>
#include <string>

namespace metrolux::json_util {

using nlohmann::json;

struct Where {
  const std::string& file;
  std::string key;
  Where operator/(const std::string& child) const { return {file, key.empty() ? child : key + "." + child}; }
  Where operator[](size_t i) const { return {file, key + "[" + std::to_string(i) + "]"}; }
};

// Parses the file as JSON; throws Error "<file>: invalid JSON: ... at line L, column C" etc.
json parse_file(const std::string& path);

[[noreturn]] void type_error(const Where& w, const char* expected, const json& got);
const json& object(const json& v, const Where& w);
const json& array(const json& v, const Where& w);
// A number (always finite: the parser refuses 1e400).
double number(const json& v, const Where& w);
// A number that is finite as the 32-bit float it becomes (1e39 is not): throws "... overflow".
float real(const json& v, const Where& w);
// real() within `range` (util/bound.h); throws naming the key, the value and the range.
float real_in(const json& v, const Where& w, const Bound<float>& range);
// An integer (an integral number; 2^63 and above refused as overflow, never wrapped).
long long integer(const json& v, const Where& w);
// integer() within [lo, hi], checked in 64 bits before any narrowing (2^32 + 16 is not 16).
long long integer_in(const json& v, const Where& w, long long lo, long long hi);
bool boolean(const json& v, const Where& w);
std::string string(const json& v, const Where& w);
// An array of exactly 3 numbers, each finite as a float (real()).
Vec3 vec3(const json& v, const Where& w);
// A number (grey) or an array of 3 numbers, each finite as a float (real()).
Rgb rgb(const json& v, const Where& w);
// Logs one warning per key of the object `v` not in `known`.
void warn_unknown_keys(const json& v, const Where& w, std::initializer_list<const char*> known);

}  // namespace metrolux::json_util
