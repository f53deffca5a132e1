// FaceGen TRI reader (format FRTRI003, little-endian; see docs/facegen-tri.md): a head mesh with
// texture coordinates and morph targets, all on the same topology.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "iface/base/diagnostics.h"
#include "iface/base/math.h"

namespace iface {

struct TriMorph {
  std::string name;
  bool stat = false;  // a "stat" morph (absolute targets for some vertices) or a "difference" morph
  // The morph applied at full strength: the moved vertices and their new positions.
  std::vector<std::uint32_t> indices;
  std::vector<Vec3> positions;
};

struct TriHead {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<std::array<std::int32_t, 4>> quads;
  std::vector<std::array<float, 2>> uvs;                  // empty when the file has none
  std::vector<std::array<std::int32_t, 3>> triangle_uvs;  // per corner, when uvs present
  std::vector<std::array<std::int32_t, 4>> quad_uvs;
  std::vector<std::pair<std::int32_t, std::string>> labelled_vertices;
  std::vector<TriMorph> morphs;  // difference morphs first, then stat morphs, in file order
  std::size_t difference_morphs = 0;
};

// Parses TRI bytes; problems are errors naming the byte offset. Returns nullptr on error.
// Every count is checked against the bytes that remain before anything is allocated.
std::unique_ptr<TriHead> parseTri(std::string_view bytes, const std::string& name, DiagnosticSink& sink);

}  // namespace iface
