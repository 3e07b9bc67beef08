// A DynMesh over vectors, for tests that drive the refinement code in common/src directly.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "dynmesh.h"
#include "roundtrip_util.hpp"

namespace testutil {

// vcap vertices and tcap triangle slots, the first of them `tris`, vcount vertices in use;
// every layer 0, no contour links, every coordinate 100. with_parents() adds geomorph parent
// words (a pattern no refinement writes).
struct SmallMesh {
  std::vector<uint32_t> tri, cn, vf, layer, cnext, parent;
  std::vector<uint16_t> q;
  strata::DynMesh m{};
  SmallMesh(uint32_t vcap, uint32_t tcap, const std::vector<uint32_t>& tris, uint32_t vcount) {
    tri.assign(3 * tcap, 0);
    std::copy(tris.begin(), tris.end(), tri.begin());
    cn.assign(3 * tcap, strata::kNone);
    vf.assign(vcap, strata::kNone);
    layer.assign(vcap, 0);
    cnext.assign(vcap, strata::kNone);
    q.assign(3 * vcap, 100);
    m.vcap = vcap;
    m.tcap = tcap;
    m.vcount = vcount;
    m.tcount = (uint32_t)(tris.size() / 3);
    m.tri = tri.data();
    m.corner_next = cn.data();
    m.vfirst = vf.data();
    m.q = q.data();
    m.layer = layer.data();
    m.cnext = cnext.data();
    m.work_limit = 1u << 20;
    strata::dm_relink_all(m);
  }
  void with_parents() {
    parent.assign(2 * (size_t)m.vcap, 0xDEADBEEFu);
    m.parent = parent.data();
  }
  std::vector<std::array<uint32_t, 3>> sorted() const {
    std::vector<std::array<uint32_t, 3>> r;
    for (uint32_t t = 0; t < m.tcount; ++t) r.push_back(canonical(tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]));
    std::sort(r.begin(), r.end());
    return r;
  }
};

}  // namespace testutil
