// fuzz_mesh_parsers: the encoder's mesh readers on arbitrary bytes. The first byte picks the
// reader (b % 5: OFF, PLY, OBJ, STL, or detection from the content); the rest goes to
// strata::parse_mesh. strata::MeshError is the documented refusal; anything else escaping is
// a bug (an uncaught exception aborts).
//
// On success (abort on violation): whole triangles and vertices, every index < vertex count,
// every position finite, every attribute either per vertex (components * V values) or per
// corner (3 * T corner indices, each naming a value).
#include <cmath>
#include <cstdint>

#include "fuzz_check.h"
#include "strata/mesh.hpp"

namespace {

void check_attribute(const strata::Attribute& a, size_t V, size_t T) {
  if (!a.present()) {
    FUZZ_CHECK(a.values.empty() && a.corners.empty());
    return;
  }
  FUZZ_CHECK(a.components >= 1 && a.components <= 4);
  FUZZ_CHECK(a.values.size() % (size_t)a.components == 0);
  const size_t n = a.values.size() / (size_t)a.components;
  if (a.per_corner()) {
    FUZZ_CHECK(a.corners.size() == 3 * T);
    for (uint32_t c : a.corners) FUZZ_CHECK(c < n);
  } else {
    FUZZ_CHECK(n == V);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const strata::MeshFormat kFormats[5] = {strata::MeshFormat::OFF, strata::MeshFormat::PLY,
                                                 strata::MeshFormat::OBJ, strata::MeshFormat::STL,
                                                 strata::MeshFormat::Unknown};
  const strata::MeshFormat format = kFormats[data[0] % 5];
  strata::Mesh m;
  strata::LoadReport report;
  try {
    m = strata::parse_mesh(data + 1, size - 1, format, "fuzz", &report);
  } catch (const strata::MeshError&) {
    return 0;
  }
  FUZZ_CHECK(m.positions.size() % 3 == 0 && m.triangles.size() % 3 == 0);
  const size_t V = m.vertex_count(), T = m.triangle_count();
  for (uint32_t i : m.triangles) FUZZ_CHECK(i < V);
  for (float p : m.positions) FUZZ_CHECK(std::isfinite(p));
  check_attribute(m.colors, V, T);
  check_attribute(m.normals, V, T);
  check_attribute(m.uvs, V, T);
  return 0;
}
