// Strata encoder side: the in-memory mesh and the mesh file readers and writers.
// Host C++17 with the STL; errors are reported as strata::MeshError exceptions whose
// message names the file and the line or element ("bunny.ply: vertex 17: NaN coordinate").
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace strata {

// A per-vertex or per-corner attribute (colors, normals, texture coordinates).
struct Attribute {
  int components = 0;            // floats per value (color 3 or 4, normal 3, uv 2)
  std::vector<float> values;     // components floats per value
  // Empty: one value per vertex (values.size() == components * vertex_count()).
  // Otherwise one index per triangle corner (3 per triangle) into values, as OBJ's
  // separate vt/vn indices give; corners that share a position may differ (seams).
  std::vector<uint32_t> corners;
  bool present() const { return components > 0; }
  bool per_corner() const { return !corners.empty(); }
};

struct Mesh {
  std::vector<float> positions;     // 3 floats per vertex
  std::vector<uint32_t> triangles;  // 3 vertex indices per triangle, winding as in the file
  Attribute colors;                 // RGB or RGBA in [0,1]
  Attribute normals;
  Attribute uvs;

  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return triangles.size() / 3; }
};

// What a reader did to the file's content beyond copying it (nothing is dropped silently).
struct LoadReport {
  size_t polygons_triangulated = 0;  // faces with more than 3 corners, fan-triangulated
  size_t welded_vertices = 0;        // STL: corners merged because their positions were identical
  std::vector<std::string> notes;    // human-readable lines, e.g. "ignored 2 lines/segments"
};

class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class MeshFormat { Unknown, OFF, PLY, OBJ, STL };

// Format from the file name's extension (case-insensitive): .off/.coff, .ply, .obj, .stl.
MeshFormat format_from_path(const std::string& path);

// Reads a mesh file. The format comes from the extension, or from the content when the
// extension is unknown. Throws MeshError naming the file and the line or element.
// Refuses, before allocating, headers whose counts cannot fit in the file.
Mesh load_mesh(const std::string& path, LoadReport* report = nullptr);

// Parses a mesh from memory (used by the loader, the tests and the fuzzers).
// `name` is used in error messages.
Mesh parse_mesh(const uint8_t* data, size_t size, MeshFormat format, const std::string& name,
                LoadReport* report = nullptr);

// Writes a mesh; the format comes from the extension (.ply binary little-endian unless
// ascii is set, .obj, .off). Per-vertex colors, normals and uvs are written when present.
// Throws MeshError on I/O failure or an unknown extension.
void save_mesh(const std::string& path, const Mesh& mesh, bool ascii = false);

}  // namespace strata
