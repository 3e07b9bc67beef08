// The encoder's owner of a DynMesh (common/src/dynmesh.h): the arrays as vectors, copyable,
// the pointers rebound after every copy or move. The simplification and the level coder
// (the decoder's mirror) both keep their mesh in one.
#pragma once

#include <cstdint>
#include <vector>

#include "dynmesh.h"

namespace strata {

struct MeshStore {
  DynMesh m{};
  std::vector<uint32_t> tri, corner_next, vfirst, layer, cnext;
  std::vector<uint16_t> q;

  MeshStore() = default;
  MeshStore(const MeshStore& o)
      : m(o.m), tri(o.tri), corner_next(o.corner_next), vfirst(o.vfirst), layer(o.layer), cnext(o.cnext), q(o.q) {
    bind();
  }
  MeshStore& operator=(MeshStore&& o) noexcept {
    m = o.m;
    tri = std::move(o.tri);
    corner_next = std::move(o.corner_next);
    vfirst = std::move(o.vfirst);
    layer = std::move(o.layer);
    cnext = std::move(o.cnext);
    q = std::move(o.q);
    bind();
    return *this;
  }
  MeshStore& operator=(const MeshStore&) = delete;

  // Capacities vcap/tcap, the first tris.size()/3 triangles in place, every corner list built.
  // layer and cnext (vcap entries each) and q (3 * vcap) keep what the caller put there.
  void init(uint32_t vcap, uint32_t tcap, uint32_t vcount, const std::vector<uint32_t>& tris) {
    tri.assign(3 * (size_t)tcap, 0);
    std::copy(tris.begin(), tris.end(), tri.begin());
    corner_next.assign(3 * (size_t)tcap, kNone);
    vfirst.assign(vcap, kNone);
    layer.resize(vcap, 0);
    cnext.resize(vcap, kNone);
    q.resize(3 * (size_t)vcap, 0);
    m.vcap = vcap;
    m.tcap = tcap;
    m.vcount = vcount;
    m.tcount = (uint32_t)(tris.size() / 3);
    m.work = 0;
    m.work_limit = UINT64_MAX;
    bind();
    dm_relink_all(m);
  }

 private:
  void bind() {
    m.tri = tri.data();
    m.corner_next = corner_next.data();
    m.vfirst = vfirst.data();
    m.q = q.data();
    m.layer = layer.data();
    m.cnext = cnext.data();
  }
};

}  // namespace strata
