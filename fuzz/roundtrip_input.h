// The byte format fuzz_roundtrip reads (make_seeds writes it too):
//
//   byte 0   position bits = 8 + b % 9; simplification rounds (EncodeOptions::max_rounds)
//            = (b / 9) % 17
//   byte 1   bit 0: verify (EncodeOptions::verify); bit 1: raw floats;
//            bits 2-4: scale index, bits 5-6: offset index (tables below);
//            bit 7: single resolution (EncodeOptions::progressive = false)
//   byte 2   vertex count = 1 + b % 64; b / 64 picks the contraction phase: 0 the default
//            (--base-triangles 32), 1 base 1, 2 base 4, 3 --preserve-topology
//   coords   3 per vertex. Int8 mode: one signed byte c, coordinate = c * scale + offset.
//            Raw mode: 4 bytes, a little-endian binary32, non-finite values read as 0.
//            Missing bytes read as 0 (so short inputs give duplicated positions).
//   rest     triangles, 3 bytes each (index = b % vertex count), at most kMaxTriangles; a
//            trailing partial triple is ignored. Degenerate, duplicated, non-manifold and
//            oppositely wound triangles all come out of this naturally.
// fuzz_roundtrip_seams reads the same bytes and takes the quotients b / vertex count of the
// triangles' bytes (corner_hi, unused by fuzz_roundtrip) as each triangle's uv chart: per-corner
// uvs with seams between charts (roundtrip.cpp, STRATA_FUZZ_SEAMS).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "strata/mesh.hpp"

namespace fuzz_roundtrip {

constexpr int kMaxVertices = 64;
constexpr size_t kMaxTriangles = 512;
// From unit steps to extents near FLT_MAX and below FLT_MIN.
constexpr float kScales[8] = {1.0f, 1.0f / 64, 1.0f / 4096, 1000.0f, 1e-20f, 1e20f, 1e-38f, 2e36f};
constexpr float kOffsets[4] = {0.0f, 1000.0f, -1e6f, 3e7f};

struct Input {
  strata::Mesh mesh;
  int position_bits = 12;
  int max_rounds = 0;
  bool verify = false;
  bool progressive = true;
  bool preserve_topology = false;
  uint32_t base_triangles = 32;
  std::vector<uint8_t> corner_hi;  // per triangle corner: its byte / vertex count
};

inline Input parse(const uint8_t* data, size_t size) {
  Input in;
  size_t pos = 0;
  auto byte = [&]() -> uint8_t { return pos < size ? data[pos++] : (pos++, 0); };
  const uint8_t b0 = byte();
  in.position_bits = 8 + b0 % 9;
  in.max_rounds = (b0 / 9) % 17;
  const uint8_t flags = byte();
  in.verify = flags & 1;
  in.progressive = !(flags & 0x80);
  const bool raw = flags & 2;
  const float scale = kScales[(flags >> 2) & 7], offset = kOffsets[(flags >> 5) & 3];
  const uint8_t b2 = byte();
  const int nv = 1 + b2 % kMaxVertices;
  const uint32_t bases[3] = {32, 1, 4};
  in.preserve_topology = b2 / 64 == 3;
  in.base_triangles = bases[b2 / 64 < 3 ? b2 / 64 : 0];
  for (int i = 0; i < 3 * nv; ++i) {
    float f;
    if (raw) {
      uint32_t u = 0;
      for (int k = 0; k < 4; ++k) u |= (uint32_t)byte() << (8 * k);
      std::memcpy(&f, &u, 4);
      if (!std::isfinite(f)) f = 0.0f;
    } else {
      f = (float)((int8_t)byte() * (double)scale + offset);
    }
    in.mesh.positions.push_back(f);
  }
  while (pos + 3 <= size && in.mesh.triangle_count() < kMaxTriangles)
    for (int k = 0; k < 3; ++k) {
      in.corner_hi.push_back((uint8_t)(data[pos] / nv));
      in.mesh.triangles.push_back(data[pos++] % nv);
    }
  return in;
}

}  // namespace fuzz_roundtrip
