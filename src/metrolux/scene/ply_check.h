#pragma once
// A strict check of a PLY file (Greg Turk's format, as written by the Stanford scanners,
// Blender, MeshLab, Metrolux's own bake) before assimp sees it: assimp 5.2 crashes, asserts,
// hangs or leaks on malformed PLY input, so only files that pass this check reach it.
//
// Checked:
//   header  "ply", one "format ascii|binary_little_endian|binary_big_endian 1.0" line, then only
//           comment / obj_info / element NAME COUNT / property TYPE NAME / property list CTYPE
//           ITYPE NAME lines (known types; integer list count types), every element with at least
//           one property, counts below 2^31, and an exact "end_header" line (CR LF allowed);
//   sizes   the body has at least the bytes the element counts need (binary: the fixed part of
//           every record; ASCII: two bytes per value) before anything is walked;
//   body    every record is walked: binary records must end inside the file; ASCII records are
//           one line each with exactly the values their properties need, integers where the type
//           is an integer, list counts non-negative;
//   faces   in a "face" element the vertex index list (vertex_indices or vertex_index) has at
//           least 3 entries, each in [0, vertex count).
#include <string>
#include <string_view>

namespace metrolux {

// Throws metrolux::Error "PATH: malformed PLY: ..." (or "truncated PLY") naming the line, the
// element and record at fault. `bytes` is the whole file.
void check_ply(const std::string& path, std::string_view bytes);

}  // namespace metrolux
