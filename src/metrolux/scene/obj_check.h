#pragma once
// A strict pass over an OBJ's bytes before tinyobjloader sees them (as scene/ply_check.h does for
// assimp): tinyobjloader reads face indices with atoi, so 4294967299 wraps to vertex 3, and it
// triangulates an n-gon by ear clipping in O(n^2) time. Refused, naming the file and line:
//   - a face, line or point index whose magnitude does not fit in 31 bits (overflow);
//   - a face with more than kMaxObjFaceVertices corners, or polygons whose sum of n^2 over the
//     faces of more than 4 corners exceeds kMaxObjPolygonWork (triangulation time).
// Returns the 0-based numbers of the `v` lines holding "nan" or "inf" tokens (tinyobjloader
// reads those as 0; the loader marks them non-finite so clean_mesh drops their triangles).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace metrolux {

inline constexpr size_t kMaxObjFaceVertices = 4096;
inline constexpr uint64_t kMaxObjPolygonWork = uint64_t(1) << 28;  // sum of n^2: 0.66 CPU s measured

struct ObjScan {
  std::vector<size_t> nonfinite_vertices;
  size_t faces = 0;
};

ObjScan check_obj(const std::string& path, std::string_view bytes);

}  // namespace metrolux
