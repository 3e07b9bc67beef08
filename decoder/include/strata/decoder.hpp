// Strata decoder: header-only C++17 wrapper over the C API in decoder.h.
//
// It adds type safety and nothing else: no heap, no exceptions, no RTTI and no C++ standard
// library header, so it compiles with -ffreestanding -fno-exceptions -fno-rtti -nostdinc++
// just like the decoder itself. Every call is one inline forward to the C function of the
// same name; errors come back as a strata::Status, sizes through references.
//
//   strata::Header h; size_t need = 0, ws_size = 0;
//   if (strata::peek_header(data, size, h, need) != strata::Status::ok) ...;  // need_input: need bytes
//   if (strata::workspace_size(h, ws_size) != strata::Status::ok) ...;
//   void* ws = ...;                               // STRATA_WORKSPACE_ALIGN-aligned, ws_size bytes
//   strata::MeshView<uint32_t> out{positions, h.vertex_count, indices, h.triangle_count};
//   strata::Status s = strata::decode(data, size, ws, ws_size, out);
//   if (strata::is_error(s)) log(strata::status_name(s));   // e_output: out holds the counts needed
#ifndef STRATA_DECODER_HPP
#define STRATA_DECODER_HPP

#include "strata/decoder.h"

namespace strata {

// strata_status as a scoped enum: STRATA_X is Status::x in lower case (STRATA_E_OUTPUT is
// Status::e_output). The values are the C values, so a cast either way is exact.
enum class Status : int32_t {
  ok = STRATA_OK,
  need_input = STRATA_NEED_INPUT,
  level_ready = STRATA_LEVEL_READY,
  end = STRATA_END,
  in_progress = STRATA_IN_PROGRESS,

  e_arg = STRATA_E_ARG,
  e_state = STRATA_E_STATE,
  e_magic = STRATA_E_MAGIC,
  e_version = STRATA_E_VERSION,
  e_corrupt = STRATA_E_CORRUPT,
  e_checksum = STRATA_E_CHECKSUM,
  e_limit = STRATA_E_LIMIT,
  e_workspace = STRATA_E_WORKSPACE,
  e_output = STRATA_E_OUTPUT,
  e_truncated = STRATA_E_TRUNCATED,
  e_unsupported = STRATA_E_UNSUPPORTED,
};

// Values >= 0 report progress, values < 0 are errors (as strata_is_error).
[[nodiscard]] constexpr bool is_error(Status s) noexcept { return static_cast<int32_t>(s) < 0; }

[[nodiscard]] constexpr Status to_status(strata_status s) noexcept { return static_cast<Status>(s); }
[[nodiscard]] constexpr strata_status to_c(Status s) noexcept { return static_cast<strata_status>(s); }

// "STRATA_E_CORRUPT" and so on (strata_status_name). Never null.
[[nodiscard]] inline const char* status_name(Status s) noexcept { return strata_status_name(to_c(s)); }

// The fixed stream header (see strata_header in decoder.h).
using Header = strata_header;

// Parses the stream header: Status::ok, Status::need_input with `need` set to the bytes
// needed (at most STRATA_HEADER_BYTES), or an error. Consumes nothing.
[[nodiscard]] inline Status peek_header(const void* data, size_t size, Header& header, size_t& need) noexcept {
  return to_status(strata_peek_header(data, size, &header, &need));
}

// Exact workspace, in bytes, that decode() needs for this stream.
[[nodiscard]] inline Status workspace_size(const Header& header, size_t& bytes) noexcept {
  return to_status(strata_workspace_size(&header, &bytes));
}

namespace detail {
template <class T> struct is_index { static constexpr bool value = false; };
template <> struct is_index<uint16_t> { static constexpr bool value = true; };
template <> struct is_index<uint32_t> { static constexpr bool value = true; };
}  // namespace detail

// Caller-owned output, typed by its index type (strata_mesh_view with index_size =
// sizeof(Index)). positions: vertex_capacity * 3 floats; indices: triangle_capacity * 3.
// uint16_t indices need a vertex count of at most 65536, else decode() gives e_output.
// vertex_count and triangle_count are outputs: the decoded counts, or on e_output the
// counts that are needed.
template <class Index>
struct MeshView {
  static_assert(detail::is_index<Index>::value, "strata::MeshView: Index must be uint16_t or uint32_t");
  static_assert(sizeof(Index) == 2 || sizeof(Index) == 4, "strata::MeshView: Index must be 2 or 4 bytes");

  float* positions = nullptr;
  uint32_t vertex_capacity = 0;
  Index* indices = nullptr;
  uint32_t triangle_capacity = 0;
  uint32_t vertex_count = 0;    // out
  uint32_t triangle_count = 0;  // out
  float* parent_positions = nullptr;  // optional: geomorph starts (strata_mesh_view)
  uint32_t first_new_vertex = 0;      // out
  // Optional attributes and their geomorph starts (strata_mesh_view; STRATA_FLAG_COLORS ...).
  float* colors = nullptr;
  float* normals = nullptr;
  float* uvs = nullptr;
  float* parent_colors = nullptr;
  float* parent_normals = nullptr;
  float* parent_uvs = nullptr;
  uint32_t* source_vertices = nullptr;  // optional: per output vertex, its stream vertex (seams)
};

namespace detail {
template <class Index>
inline strata_mesh_view to_c(const MeshView<Index>& m) noexcept {
  strata_mesh_view v{};
  v.positions = m.positions;
  v.vertex_capacity = m.vertex_capacity;
  v.indices = m.indices;
  v.index_size = static_cast<uint32_t>(sizeof(Index));
  v.triangle_capacity = m.triangle_capacity;
  v.vertex_count = m.vertex_count;
  v.triangle_count = m.triangle_count;
  v.parent_positions = m.parent_positions;
  v.colors = m.colors;
  v.normals = m.normals;
  v.uvs = m.uvs;
  v.parent_colors = m.parent_colors;
  v.parent_normals = m.parent_normals;
  v.parent_uvs = m.parent_uvs;
  v.source_vertices = m.source_vertices;
  return v;
}
template <class Index>
inline void from_c(const strata_mesh_view& v, MeshView<Index>& m) noexcept {
  m.vertex_count = v.vertex_count;
  m.triangle_count = v.triangle_count;
  m.first_new_vertex = v.first_new_vertex;
}
}  // namespace detail

// One-shot decode of a whole stream into `out` (strata_decode). The workspace must be
// aligned to STRATA_WORKSPACE_ALIGN and at least workspace_size() bytes.
template <class Index>
[[nodiscard]] inline Status decode(const void* data, size_t size, void* workspace, size_t workspace_bytes,
                                   MeshView<Index>& out) noexcept {
  strata_mesh_view v = detail::to_c(out);
  const strata_status s = strata_decode(data, size, workspace, workspace_bytes, &v);
  detail::from_c(v, out);
  return to_status(s);
}

// As decode(), and also copies the quantized positions out (3 uint16_t per vertex, for
// dequantizing in a shader; strata_decode_quantized). `quantized` may be null.
template <class Index>
[[nodiscard]] inline Status decode_quantized(const void* data, size_t size, void* workspace, size_t workspace_bytes,
                                             MeshView<Index>& out, uint16_t* quantized) noexcept {
  strata_mesh_view v = detail::to_c(out);
  const strata_status s = strata_decode_quantized(data, size, workspace, workspace_bytes, &v, quantized);
  detail::from_c(v, out);
  return to_status(s);
}

// Decodes up to a level, or the finest level a prefix completes (strata_decode_ex).
template <class Index>
[[nodiscard]] inline Status decode_level(const void* data, size_t size, void* workspace, size_t workspace_bytes,
                                         uint32_t max_level, bool allow_partial, MeshView<Index>& out,
                                         uint32_t* level_reached = nullptr) noexcept {
  strata_mesh_view v = detail::to_c(out);
  strata_decode_options o{max_level, allow_partial ? 1u : 0u};
  strata_decode_result r{};
  const strata_status s = strata_decode_ex(data, size, workspace, workspace_bytes, &o, &v, nullptr, &r);
  detail::from_c(v, out);
  if (level_reached) *level_reached = r.level;
  return to_status(s);
}

// The streaming decoder (strata_decoder_*), over caller memory: no constructor can fail and
// the destructor does nothing.
class StreamDecoder {
 public:
  [[nodiscard]] static Status workspace_size(const Header& header, size_t& bytes) noexcept {
    return to_status(strata_decoder_workspace_size(&header, &bytes));
  }
  [[nodiscard]] Status init(void* workspace, size_t workspace_bytes, const Header& header) noexcept {
    return to_status(strata_decoder_init(workspace, workspace_bytes, &header, &d_));
  }
  // Accepts up to size bytes; `used` says how many.
  [[nodiscard]] Status feed(const void* data, size_t size, size_t& used) noexcept {
    return to_status(strata_decoder_feed(d_, data, size, &used));
  }
  // level_ready (export now), need_input, end, or an error.
  [[nodiscard]] Status step() noexcept { return to_status(strata_decoder_step(d_)); }
  // At most about max_ops units of work (>= 1): Status::in_progress when a packet is left half
  // decoded (strata_decoder_step_budget).
  [[nodiscard]] Status step(uint32_t max_ops) noexcept { return to_status(strata_decoder_step_budget(d_, max_ops)); }
  template <class Index>
  [[nodiscard]] Status export_level(MeshView<Index>& out, uint16_t* quantized = nullptr) noexcept {
    strata_mesh_view v = detail::to_c(out);
    const strata_status s = strata_decoder_export(d_, &v, quantized);
    detail::from_c(v, out);
    return to_status(s);
  }
  [[nodiscard]] Status progress(strata_progress& p) const noexcept { return to_status(strata_decoder_progress(d_, &p)); }
  [[nodiscard]] Status reset() noexcept { return to_status(strata_decoder_reset(d_)); }

 private:
  strata_decoder* d_ = nullptr;
};

}  // namespace strata

#endif  // STRATA_DECODER_HPP
