// The measurement counters of a STRATA_COUNT_DECISIONS build (common/src/rc.h), which
// tests/bench/decisions.py reads through `strata bench --json`: values and bits written with the
// range encoder decode back, and every counter matches what the binarization spends on them.
// Its own binary, compiled with the define and linked with no Strata library: a library built
// without it has its own copies of the inline decoders (the counters would then depend on
// which copy the linker keeps).
#include <catch2/catch.hpp>

#include <cstdint>
#include <utility>
#include <vector>

#include "rc.h"

extern "C" unsigned long long strata_decision_counts[6];
unsigned long long strata_decision_counts[6] = {0, 0, 0, 0, 0, 0};

using namespace strata;

namespace {

int len_of(uint32_t v) { return 63 - __builtin_clzll((uint64_t)v + 1); }  // Exp-Golomb length n

// The models of the sequence, as both sides start them.
struct Models {
  UintModel um;
  ResidualModel rm;
  Prob p;
  Models() {
    um.init();
    rm.init();
    prob_init(&p, 1);
  }
};

}  // namespace

TEST_CASE("decision counters: every decision, bit and value of a known sequence is counted", "[counting]") {
  const std::vector<uint32_t> uints = {0, 1, 2, 3, 6, 7, 100, 65535, 1u << 20, 0xFFFFFFFEu};
  const std::vector<int32_t> sints = {0, -1, 1, -5, 17, -40000, 65535};  // magnitudes below 2^16 - 1
  const std::vector<int> bits = {1, 0, 0, 1, 1, 1, 0};
  const std::vector<std::pair<uint32_t, int>> direct = {{0x5, 3}, {0x0, 1}, {0x3FF, 10}};  // value, bits

  std::vector<uint8_t> buf(4096);
  RangeEncoder enc;
  enc.init(buf.data(), buf.size());
  {
    Models em;
    for (uint32_t v : uints) put_uint(enc, em.um, v);
    for (int32_t v : sints) put_sint(enc, em.rm, v);
    for (int b : bits) enc.bit(em.p, b);
    for (const auto& d : direct) enc.direct(d.first, d.second);
  }
  const size_t n = enc.finish();
  REQUIRE_FALSE(enc.overflow);

  for (unsigned long long& c : strata_decision_counts) c = 0;
  RangeDecoder dec;
  dec.init(buf.data(), n);
  Models dm;
  for (uint32_t v : uints) {
    uint32_t got = 0;
    REQUIRE(get_uint(dec, dm.um, &got));
    CHECK(got == v);
  }
  for (int32_t v : sints) {
    int32_t got = 0;
    REQUIRE(get_sint(dec, dm.rm, &got));
    CHECK(got == v);
  }
  for (int b : bits) CHECK(dec.bit(dm.p) == b);
  for (const auto& d : direct) CHECK(dec.direct(d.second) == d.first);
  CHECK_FALSE(dec.overran());

  // What the binarization spends (rc.h, put_uint): n ones and a closing zero (none at a bounded
  // model's refused length), then the adaptive mantissa bits (one when n >= 1, two when n >= 2),
  // then n - 2 equiprobable bits; a signed value adds a sign decision when nonzero.
  unsigned long long values = 0, prefix = 0, mantissa = 0, eq = 0, signs = 0;
  auto spend = [&](uint32_t v, int max_len) {
    const int len = len_of(v);
    ++values;
    prefix += (unsigned long long)len + (len < max_len ? 1 : 0);
    mantissa += (unsigned long long)((len >= 1) + (len >= 2));
    eq += (unsigned long long)(len > 2 ? len - 2 : 0);
  };
  for (uint32_t v : uints) spend(v, UintModel::kLen);
  for (int32_t v : sints) {
    const uint32_t a = v < 0 ? (uint32_t)-(int64_t)v : (uint32_t)v;
    spend(a, decltype(dm.rm.mag)::kLen);
    signs += a != 0;
  }
  for (const auto& d : direct) eq += (unsigned long long)d.second;
  CHECK(strata_decision_counts[2] == values);
  CHECK(strata_decision_counts[3] == prefix);
  CHECK(strata_decision_counts[4] == mantissa);
  CHECK(strata_decision_counts[5] == signs);
  CHECK(strata_decision_counts[1] == eq);
  // Every adaptive decision is a prefix, mantissa or sign decision, or one of the plain bits.
  CHECK(strata_decision_counts[0] == prefix + mantissa + signs + bits.size());
  CHECK(values == uints.size() + sints.size());
  CHECK(signs == 6);
}

TEST_CASE("decision counters: a refused prefix counts its decisions, without a closing one", "[counting]") {
  // Three ones in a UintModelN<3>'s length contexts: the prefix reaches the refused length.
  std::vector<uint8_t> buf(64);
  RangeEncoder enc;
  enc.init(buf.data(), buf.size());
  UintModelN<3> em;
  em.init();
  for (int i = 0; i < 3; ++i) enc.bit(em.len[i], 1);
  const size_t n = enc.finish();
  REQUIRE_FALSE(enc.overflow);

  for (unsigned long long& c : strata_decision_counts) c = 0;
  RangeDecoder dec;
  dec.init(buf.data(), n);
  UintModelN<3> dm;
  dm.init();
  uint32_t got = 1;
  CHECK_FALSE(get_uint(dec, dm, &got));
  CHECK(strata_decision_counts[0] == 3);
  CHECK(strata_decision_counts[2] == 1);
  CHECK(strata_decision_counts[3] == 3);
  CHECK(strata_decision_counts[4] == 0);
  CHECK(strata_decision_counts[1] == 0);
}
