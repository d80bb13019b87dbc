#include "metrolux/scene/obj_check.h"

#include "metrolux/util/error.h"

#include <cctype>

namespace metrolux {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// The next whitespace-separated token of `line` from `at`, "" at its end.
std::string_view next_token(std::string_view line, size_t& at) {
  while (at < line.size() && is_space(line[at])) ++at;
  const size_t start = at;
  while (at < line.size() && !is_space(line[at])) ++at;
  return line.substr(start, at - start);
}

bool has_nonfinite_word(std::string_view token) {
  for (size_t i = 0; i + 2 < token.size(); ++i) {
    const char a = char(std::tolower(static_cast<unsigned char>(token[i])));
    const char b = char(std::tolower(static_cast<unsigned char>(token[i + 1])));
    const char c = char(std::tolower(static_cast<unsigned char>(token[i + 2])));
    if ((a == 'n' && b == 'a' && c == 'n') || (a == 'i' && b == 'n' && c == 'f')) return true;
  }
  return false;
}

// Each '/'-separated part of a face corner ("12/4/-3") must be an integer below 2^31 in magnitude.
void check_corner(const std::string& path, size_t line_no, std::string_view corner) {
  size_t start = 0;
  while (start <= corner.size()) {
    size_t end = corner.find('/', start);
    if (end == std::string_view::npos) end = corner.size();
    std::string_view part = corner.substr(start, end - start);
    if (!part.empty() && (part[0] == '-' || part[0] == '+')) part.remove_prefix(1);
    size_t digits = 0;
    uint64_t value = 0;
    while (digits < part.size() && std::isdigit(static_cast<unsigned char>(part[digits]))) {
      value = value * 10 + uint64_t(part[digits] - '0');
      if (value > uint64_t(INT32_MAX))
        fail("{}:{}: malformed OBJ: index '{}' overflows (indices must be below 2^31)", path, line_no,
             std::string(corner.substr(0, 64)));
      ++digits;
    }
    start = end + 1;
  }
}

}  // namespace

ObjScan check_obj(const std::string& path, std::string_view bytes) {
  ObjScan scan;
  uint64_t polygon_work = 0;
  size_t vertex = 0, line_no = 0, pos = 0;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    size_t at = 0;
    const std::string_view key = next_token(line, at);
    if (key == "v") {
      for (std::string_view t = next_token(line, at); !t.empty(); t = next_token(line, at))
        if (has_nonfinite_word(t)) {
          scan.nonfinite_vertices.push_back(vertex);
          break;
        }
      ++vertex;
    } else if (key == "f" || key == "l" || key == "p") {
      size_t corners = 0;
      for (std::string_view t = next_token(line, at); !t.empty(); t = next_token(line, at)) {
        check_corner(path, line_no, t);
        ++corners;
      }
      if (key != "f") continue;
      ++scan.faces;
      if (corners > kMaxObjFaceVertices)
        fail("{}:{}: a face with {} vertices: refused (at most {} per face; split it into smaller polygons)", path,
             line_no, corners, kMaxObjFaceVertices);
      if (corners > 4) polygon_work += uint64_t(corners) * corners;
      if (polygon_work > kMaxObjPolygonWork)
        fail(
            "{}:{}: the polygons up to here have {} (vertices per face)^2 in all, more than the {} the "
            "triangulation is allowed: refused (split the large polygons into triangles or quads)",
            path, line_no, polygon_work, kMaxObjPolygonWork);
    }
  }
  return scan;
}

}  // namespace metrolux
