// sins/imu/random_lanes.hpp — the normal streams of W realizations at once, one per SIMD lane, with
// the bits of W scalar NormalStreams (random.hpp).
//
// The W streams of a lane group share the seed (the Philox key), the sensor and the term, and
// stand at the same position; they differ only in the realization, i.e. in counter words 2–3
// (random.hpp's key layout). So Philox block b of all W streams is ONE vectorised Philox4x32-10
// evaluation: counter words 0–1 broadcast (block b), words 2–3 per lane (the realizations), each
// of a round's two 32×32→64 multiplies one instruction for all lanes (vpmuludq). Each block's two
// 64-bit words then go through the ziggurat's fast path in lanes (layer and sign by a table
// gather, one multiply: exact IEEE arithmetic), and the rare lanes outside their layer's
// rectangle (≈1.5 % of draws: tests/cpp/imu/test_random.cpp) are redone by that lane's scalar
// slow path (NormalStream::slow_path_inline, inlined here), in the order of the lane's draws, so
// that it consumes its auxiliary sequence exactly as the scalar stream does (its auxiliary words
// made 16 at a time by the same vector rounds: AuxFill). Normal j of lane l
// is therefore normal j of stream l, bit for bit (tested over millions of draws in
// tests/cpp/analysis/test_monte_carlo_lanes.cpp).
//
// Normals are produced 256 per lane at a time (128 Philox blocks, the scalar stream's refill) into
// a lane-interleaved buffer, so that three draws per lane are three vector loads. The streams are
// advanced as if they had made those blocks themselves: after the lane group they continue the
// same sequence. Streams that are not in step (a different key, term or position: never the
// case within one Monte Carlo configuration) are served by their own scalar fill instead.
//
// ISA: W = 4 needs AVX2, W = 8 AVX-512 (F, DQ, VL, BW); the refill is compiled for that target
// by function attributes (flight/lanes.hpp), whatever the translation unit's target. The caller
// must have checked the CPU's support (analysis/isa.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "sins/flight/lanes.hpp"
#include "sins/imu/random.hpp"

#if SINS_HAVE_LANES

#include <immintrin.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sins {

template <int W> class NormalLanes;
template <int W> void lane_normals_generate(NormalLanes<W>& g, double* out) noexcept;

namespace detail {

/// The lane operations GCC's vector extensions do not express in one instruction: the
/// 32×32→64 unsigned multiply of the low halves (the extensions' 64-bit multiply would be
/// vpmullq or a 3-multiply emulation), the swap of the 32-bit halves of each lane (a shuffle,
/// instead of a shift that competes with the multiply for the same execution port), the
/// ziggurat's table gathers, and the lane mask of an unsigned comparison. (Broadcasts and gather
/// sources are written without the intrinsics' "undefined" registers, which GCC 12 reports as
/// maybe-uninitialised.) Each is compiled for its target (AVX2 for W = 4, AVX-512 for W = 8) and
/// inlined into that target's refill; values are passed in structs (not as bare vectors), which
/// keeps every compiler's vector-ABI checks out of the generic code around them.
template <int W> struct PhiloxLaneOps;

// Unoptimised GCC defines some of these intrinsics as macros, whose casts would raise our strict
// warnings at the call (flight-profile builds): they are the compiler's code, not ours.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wconversion"
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wuseless-cast"
#endif

template <>
struct PhiloxLaneOps<4> {
  typedef std::uint64_t UV __attribute__((vector_size(32)));
  typedef double DV __attribute__((vector_size(32)));
  struct U { UV v; };
  struct D { DV v; };
  __attribute__((target("avx2"))) static inline U mul_lo(U a, std::uint32_t m) noexcept {
    return {reinterpret_cast<UV>(_mm256_mul_epu32(reinterpret_cast<__m256i>(a.v), reinterpret_cast<__m256i>(UV{} + m)))};
  }
  __attribute__((target("avx2"))) static inline U splat(std::uint64_t x) noexcept {
    return {reinterpret_cast<UV>(_mm256_set1_epi64x(static_cast<long long>(x)))};
  }
  /// The high half of each 64-bit lane moved to its low half (the high half: the low one).
  __attribute__((target("avx2"))) static inline U swap_halves(U a) noexcept {
    return {reinterpret_cast<UV>(_mm256_shuffle_epi32(reinterpret_cast<__m256i>(a.v), 0xB1))};
  }
  /// double(u) for u < 2^53, exactly: from its 32-bit halves (2^52 + lo and 2^84 + hi·2^32 by
  /// their bit patterns; both differences and the sum are exact), as NormalStream::refill does
  /// (AVX2 has no 64-bit integer → double conversion). Compiled for AVX2 like the others: a
  /// generic-target helper taking and returning 32-byte vectors crashed the AVX2 refill of an
  /// unoptimised (-O0) build, where it is called, not inlined (caught by cpp:no_malloc_in_step, built at -O0).
  __attribute__((target("avx2"))) static inline D to_double(U u) noexcept {
    const DV lo = reinterpret_cast<DV>((u.v & 0xFFFFFFFFu) | 0x4330000000000000u) - 0x1p52;
    const DV hi = reinterpret_cast<DV>((u.v >> 32) | 0x4530000000000000u) - 0x1p84;
    return {hi + lo};
  }
  /// lo(a) | lo(b) << 32 in each 64-bit lane (a blend of a with b's halves swapped).
  __attribute__((target("avx2"))) static inline U pack_lo(U a, U b) noexcept {
    return {reinterpret_cast<UV>(_mm256_blend_epi32(reinterpret_cast<__m256i>(a.v),
                                                    _mm256_shuffle_epi32(reinterpret_cast<__m256i>(b.v), 0xB1), 0xAA))};
  }
  __attribute__((target("avx2"))) static inline D gather(const double* t, U i) noexcept {
    return {_mm256_i64gather_pd(t, reinterpret_cast<__m256i>(i.v), 8)};
  }
  /// Bit l set where u_l ≥ k[i_l] (unsigned): outside the layer's rectangle.
  __attribute__((target("avx2"))) static inline unsigned outside(U u, const std::uint64_t* k, U i) noexcept {
    const __m256i kk = _mm256_i64gather_epi64(reinterpret_cast<const long long*>(k), reinterpret_cast<__m256i>(i.v), 8);
    // u, k < 2^53: the signed comparison is the unsigned one.
    const __m256i below = _mm256_cmpgt_epi64(kk, reinterpret_cast<__m256i>(u.v));
    return static_cast<unsigned>(~_mm256_movemask_pd(_mm256_castsi256_pd(below))) & 0xFu;
  }
};

template <>
struct PhiloxLaneOps<8> {
  typedef std::uint64_t UV __attribute__((vector_size(64)));
  typedef double DV __attribute__((vector_size(64)));
  struct U { UV v; };
  struct D { DV v; };
#define SINS_AVX512_OP __attribute__((target("avx2,avx512f,avx512dq,avx512vl,avx512bw")))
  SINS_AVX512_OP static inline U mul_lo(U a, std::uint32_t m) noexcept {
    return {reinterpret_cast<UV>(_mm512_maskz_mul_epu32(0xFF, reinterpret_cast<__m512i>(a.v), reinterpret_cast<__m512i>(UV{} + m)))};
  }
  SINS_AVX512_OP static inline U splat(std::uint64_t x) noexcept {
    return {reinterpret_cast<UV>(_mm512_maskz_set1_epi64(0xFF, static_cast<long long>(x)))};
  }
  SINS_AVX512_OP static inline U swap_halves(U a) noexcept {
    return {reinterpret_cast<UV>(_mm512_maskz_shuffle_epi32(0xFFFF, reinterpret_cast<__m512i>(a.v), _MM_PERM_CDAB))};
  }
  /// double(u) for u < 2^53: exact (vcvtuqq2pd), the value of the AVX2 form.
  SINS_AVX512_OP static inline D to_double(U u) noexcept {
    return {_mm512_maskz_cvtepu64_pd(0xFF, reinterpret_cast<__m512i>(u.v))};
  }
  /// lo(a) | lo(b) << 32 in each 64-bit lane: one masked shuffle.
  SINS_AVX512_OP static inline U pack_lo(U a, U b) noexcept {
    return {reinterpret_cast<UV>(
        _mm512_mask_shuffle_epi32(reinterpret_cast<__m512i>(a.v), 0xAAAA, reinterpret_cast<__m512i>(b.v), _MM_PERM_CDAB))};
  }
  SINS_AVX512_OP static inline D gather(const double* t, U i) noexcept {
    return {_mm512_mask_i64gather_pd(_mm512_setzero_pd(), 0xFF, reinterpret_cast<__m512i>(i.v), t, 8)};
  }
  SINS_AVX512_OP static inline unsigned outside(U u, const std::uint64_t* k, U i) noexcept {
    const __m512i kk = _mm512_mask_i64gather_epi64(_mm512_setzero_si512(), 0xFF, reinterpret_cast<__m512i>(i.v), k, 8);
    return _mm512_cmpge_epu64_mask(reinterpret_cast<__m512i>(u.v), kk);
  }
#undef SINS_AVX512_OP
};

#pragma GCC diagnostic pop

}  // namespace detail

/// W NormalStreams drawn in lanes (header comment). Fixed size, no heap, noexcept.
template <int W>
class NormalLanes {
 public:
  static constexpr std::size_t block_normals = NormalStream::block_size;  ///< per lane and refill

  /// Takes over streams s[0 … W−1] at their current positions (their buffered normals first).
  void attach(NormalStream* const* s) noexcept {
    bool in_step = true;
    for (std::size_t l = 0; l < std::size_t(W); ++l) {
      s_[l] = s[l];
      const NormalStream& a = *s[0];
      const NormalStream& b = *s[l];
      in_step = in_step && a.k0_ == b.k0_ && a.k1_ == b.k1_ && a.tag_ == b.tag_ && a.block_ == b.block_ &&
                a.pos_ == b.pos_;
    }
    in_step_ = in_step;
    pos_ = end_ = 0;
    if (!in_step) return;
    // The normals the streams have made already (same count in every lane), then lane refills.
    const std::size_t from = s[0]->pos_;
    for (std::size_t j = from; j < NormalStream::block_size; ++j, ++end_)
      for (std::size_t l = 0; l < std::size_t(W); ++l) buf_[end_ * std::size_t(W) + l] = s[l]->buf_[j];
    for (std::size_t l = 0; l < std::size_t(W); ++l) {
      s[l]->pos_ = NormalStream::block_size;
      c2_[l] = s[l]->c2_;
      c3_[l] = s[l]->c3_;
    }
  }

  /// The next three normals of every lane (three next<double>() of each stream).
  SINS_ALWAYS_INLINE void next3(Pack<double, W>& a, Pack<double, W>& b, Pack<double, W>& c) noexcept {
    if (pos_ + 3 > end_) refill();
    const double* p = buf_ + pos_ * std::size_t(W);
    pos_ += 3;
    std::memcpy(&a.v, p, sizeof(a.v));
    std::memcpy(&b.v, p + W, sizeof(b.v));
    std::memcpy(&c.v, p + 2 * std::size_t(W), sizeof(c.v));
  }

 private:
  using Ops = detail::PhiloxLaneOps<W>;
  using U = typename Ops::U;
  using D = typename Ops::D;

  // Keeps the (< 3) normals not yet taken, then appends one refill's worth per lane.
  void refill() noexcept {
    const std::size_t keep = end_ - pos_;
    std::memmove(buf_, buf_ + pos_ * std::size_t(W), keep * std::size_t(W) * sizeof(double));
    pos_ = 0;
    end_ = keep;
    double* const out = buf_ + keep * std::size_t(W);
    if (in_step_) {
      lane_normals_generate<W>(*this, out);
    } else {
      double tmp[block_normals];
      for (std::size_t l = 0; l < std::size_t(W); ++l) {
        s_[l]->template fill<double>(tmp, block_normals);
        for (std::size_t i = 0; i < block_normals; ++i) out[i * std::size_t(W) + l] = tmp[i];
      }
    }
    end_ += block_normals;
  }

  // Normals j of a refill that some lane must redo on the slow path: the word vector, which
  // normal, and the lanes (bit l). At most one entry per normal of the refill. Entries e < n are
  // written before they are read; the arrays (17 kB) are not cleared on every refill.
  struct Outside {  // NOLINT(cppcoreguidelines-pro-type-member-init): see above
    U w[block_normals];
    std::uint16_t j[block_normals];
    std::uint8_t lanes[block_normals];
    std::size_t n{0};
  };

  // One 64-bit word per lane → normal j (NormalStream::refill: layer = bits 0–7, sign = bit 8,
  // magnitude u = bits 11–63) on the fast path; a word vector with lanes outside their layer's
  // rectangle is appended to *o (branch-free: always written, kept if any lane is outside).
  SINS_ALWAYS_INLINE static void ziggurat(const U& w, std::size_t j, double* out, Outside* o) noexcept {
    const detail::ZigguratTables& z = detail::kZiggurat;
    const U u{w.v >> 11};
    const D x{Ops::to_double(u).v * Ops::gather(z.ws, U{w.v & 0x1FFu}).v};
    std::memcpy(out + j * std::size_t(W), &x.v, sizeof(x.v));
    const unsigned slow = Ops::outside(u, z.k, U{w.v & 0xFFu});
    o->w[o->n] = w;
    o->j[o->n] = static_cast<std::uint16_t>(j);
    o->lanes[o->n] = static_cast<std::uint8_t>(slow);
    o->n += slow != 0 ? 1 : 0;
  }

  // The slow path of every lane outside its rectangle, by that lane's stream, in the order of
  // the normals: each stream consumes its auxiliary sequence in its scalar order. Done after the
  // fast pass, so that these (≈ 1.5 % of lanes) calls do not interrupt the vector code.
  SINS_ALWAYS_INLINE void redo_outside(const Outside& o, double* out, const std::uint64_t* rk0,
                                       const std::uint64_t* rk1) noexcept {
    const AuxFill fill{rk0, rk1};
    for (std::size_t e = 0; e < o.n; ++e) {
      unsigned m = o.lanes[e];
      while (m != 0) {
        const unsigned l = static_cast<unsigned>(__builtin_ctz(m));
        m &= m - 1;
        const std::uint64_t wl = o.w[e].v[l];
        out[std::size_t(o.j[e]) * std::size_t(W) + l] =
            NormalStream::with_sign_bit8(s_[l]->slow_path_inline(static_cast<unsigned>(wl & 0xFFu), wl >> 11, fill), wl);
      }
    }
  }

  // Rounds First … 9 of Philox4x32-10 (detail::philox4x32_10) for G block vectors at once, round
  // keys rk0/rk1 as broadcast operands, the counter words in the low halves of the 64-bit lanes:
  // the high halves collect garbage that never reaches a low half (xor is bitwise and mul_lo
  // reads low halves only; pack_lo joins the low halves). Unrolled: no register rotation.
  template <std::size_t G, int First = 0>
  SINS_ALWAYS_INLINE static void philox_rounds(U (&x0)[G], U (&x1)[G], U (&x2)[G], U (&x3)[G], const std::uint64_t* rk0,
                                               const std::uint64_t* rk1) noexcept {
#if defined(__clang__)
#pragma unroll
#else
#pragma GCC unroll 10
#endif
    for (int round = First; round < 10; ++round) {
      for (std::size_t g = 0; g < G; ++g) {
        const U p0 = Ops::mul_lo(x0[g], detail::kPhiloxM0);
        const U p1 = Ops::mul_lo(x2[g], detail::kPhiloxM1);
        x0[g].v = Ops::swap_halves(p1).v ^ x1[g].v ^ rk0[round];  // low half: hi(p1) ^ x1 ^ k0
        x2[g].v = Ops::swap_halves(p0).v ^ x3[g].v ^ rk1[round];
        x1[g] = p1;
        x3[g] = p0;
      }
    }
  }

  // NormalStream::refill_aux of one stream in lanes: its 8 auxiliary blocks as 8/W block vectors
  // (the blocks in the lanes, the stream's key and realization broadcast), the same 16 words.
  struct AuxFill {
    const std::uint64_t* rk0;
    const std::uint64_t* rk1;
    SINS_ALWAYS_INLINE void operator()(NormalStream& s) const noexcept {
      constexpr std::size_t nv = NormalStream::aux_words / 2 / std::size_t(W);
      static_assert(nv * std::size_t(W) * 2 == NormalStream::aux_words, "whole block vectors");
      constexpr std::uint64_t lane_index[8] = {0, 1, 2, 3, 4, 5, 6, 7};
      U iota;
      std::memcpy(&iota.v, lane_index, sizeof(iota.v));
      U x0[nv], x1[nv], x2[nv], x3[nv];
      for (std::size_t v = 0; v < nv; ++v) {
        x0[v].v = Ops::splat(s.aux_block_ + v * std::size_t(W)).v + iota.v;  // block b (low half: c0)
        x1[v].v = ((x0[v].v >> 32) & 0xFFFFu) | (s.tag_ | 0x80000000u);      // c1 of the aux sequence
        x2[v] = Ops::splat(s.c2_);
        x3[v] = Ops::splat(s.c3_);
      }
      philox_rounds<nv>(x0, x1, x2, x3, rk0, rk1);
      for (std::size_t v = 0; v < nv; ++v) {
        const U w0 = Ops::pack_lo(x0[v], x1[v]), w1 = Ops::pack_lo(x2[v], x3[v]);
        for (std::size_t l = 0; l < std::size_t(W); ++l) {
          s.aux_buf_[2 * (v * std::size_t(W) + l)] = w0.v[l];
          s.aux_buf_[2 * (v * std::size_t(W) + l) + 1] = w1.v[l];
        }
      }
      s.aux_block_ += NormalStream::aux_words / 2;
      s.aux_pos_ = 0;
    }
  };

  // Philox blocks [block, block + 128) of every lane (round 0 below, rounds 1–9 by philox_rounds),
  // each block's two words through the ziggurat's fast path, then the lanes outside their
  // rectangles by their streams; the streams advance past those blocks.
  SINS_ALWAYS_INLINE void generate(double* out) noexcept {
    U c2{}, c3{};
    for (int l = 0; l < W; ++l) {
      c2.v[l] = c2_[l];
      c3.v[l] = c3_[l];
    }
    NormalStream& s0 = *s_[0];
    const std::uint64_t block = s0.block_;
    Outside outside;
    constexpr std::size_t nb = NormalStream::block_size / 2;
    // Blocks in flight at once (independent 10-round chains), as many as the registers hold:
    // 4 × 4 state vectors of the 32 AVX-512 registers, 2 × 4 of AVX2's 16.
    constexpr std::size_t group = W == 8 ? 4 : 2;
    std::uint64_t rk0[10], rk1[10];  // the round keys
    {
      std::uint32_t k0 = s0.k0_, k1 = s0.k1_;
      for (int round = 0; round < 10; ++round) {
        rk0[round] = k0;
        rk1[round] = k1;
        k0 += detail::kPhiloxW0;
        k1 += detail::kPhiloxW1;
      }
    }
    // Round 0 without vector multiplies: its inputs are c0 = b, c1 (the same in every lane) and
    // c2, c3 (the realization: the same in every block). So M1·c2 is one vector per refill, M0·b
    // one scalar product per block, and the round's outputs are
    //   x0 = hi(M1·c2) ^ c1 ^ k0,  x1 = lo(M1·c2),  x2 = hi(M0·b) ^ c3 ^ k1,  x3 = lo(M0·b).
    const U p1 = Ops::mul_lo(c2, detail::kPhiloxM1);
    const U hi_p1 = Ops::swap_halves(p1);
    for (std::size_t j = 0; j < nb; j += group) {
      U x0[group], x1[group], x2[group], x3[group];
      for (std::size_t g = 0; g < group; ++g) {
        const std::uint64_t b = block + j + g;
        const std::uint64_t p0 = std::uint64_t{detail::kPhiloxM0} * static_cast<std::uint32_t>(b);
        const std::uint64_t c1 = s0.tag_ | static_cast<std::uint32_t>((b >> 32) & 0xFFFFu);
        x0[g].v = hi_p1.v ^ (c1 ^ rk0[0]);
        x1[g] = p1;
        x2[g].v = c3.v ^ ((p0 >> 32) ^ rk1[0]);
        x3[g] = Ops::splat(p0);
      }
      philox_rounds<group, 1>(x0, x1, x2, x3, rk0, rk1);
      for (std::size_t g = 0; g < group; ++g) {  // the blocks' words in the order of the draws
        ziggurat(Ops::pack_lo(x0[g], x1[g]), 2 * (j + g), out, &outside);
        ziggurat(Ops::pack_lo(x2[g], x3[g]), 2 * (j + g) + 1, out, &outside);
      }
    }
    redo_outside(outside, out, rk0, rk1);
    for (NormalStream* s : s_) s->block_ += nb;
  }

  NormalStream* s_[std::size_t(W)]{};
  std::uint64_t c2_[std::size_t(W)]{}, c3_[std::size_t(W)]{};
  bool in_step_{false};
  std::size_t pos_{0}, end_{0};
  alignas(64) double buf_[(block_normals + 2) * std::size_t(W)]{};

  template <int V> friend void lane_normals_generate(NormalLanes<V>&, double*) noexcept;
};

// The refill compiled for the lane target of W (AVX2 for 4, AVX-512 for 8), called only after
// the CPU's support was checked (analysis/isa.hpp). Out of line (it runs once per 256 draws of
// a stream): the lane kernels are flattened, and inlined into each error term's draws there the
// unrolled rounds made the six-term Monte Carlo a third slower; out of line they are a few per
// cent faster than the rolled rounds inline (bench_monte_carlo, AVX-512, 2026-12-15).
template <>
__attribute__((noinline)) SINS_TARGET_AVX2 inline void lane_normals_generate<4>(NormalLanes<4>& g, double* out) noexcept {
  g.generate(out);
}

template <>
__attribute__((noinline)) SINS_TARGET_AVX512 inline void lane_normals_generate<8>(NormalLanes<8>& g, double* out) noexcept {
  g.generate(out);
}

}  // namespace sins

#pragma GCC diagnostic pop

#endif  // SINS_HAVE_LANES
