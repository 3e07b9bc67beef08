// The zstd profile on the encoder side: the byte form of a section, recorded while the range
// coder codes it (ConnEncCoder::bytes, common/src/bytecoder.h), and its zstd frame.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "conn.h"

namespace strata {

struct ByteForm {
  std::vector<uint8_t> buf;
  ByteEncoder enc;
  ByteForm() { enc.init(&grow, this); }
  ByteForm(const ByteForm&) = delete;
  ByteForm& operator=(const ByteForm&) = delete;
  void attach(ConnEncCoder& c) { c.bytes = &enc; }
  std::vector<uint8_t> take() {
    buf.resize(enc.pos);
    return std::move(buf);
  }
  static uint8_t* grow(void* ctx, size_t need, size_t* cap) {
    ByteForm* f = (ByteForm*)ctx;
    f->buf.resize(std::max(need, 2 * f->buf.size() + 256));
    *cap = f->buf.size();
    return f->buf.data();
  }
};

// One zstd frame of `raw` at `level` (the content size in the frame header, no checksum: the
// packet's CRC covers it). An empty byte form is an empty section. Throws EncodeError when the
// build has no zstd.
std::vector<uint8_t> zstd_section(const std::vector<uint8_t>& raw, int level);

}  // namespace strata
