#pragma once
// The AVX-512 tier of World::pair_forces_batched's phases before the contact law (forces.cpp, its only
// includer): the distance tests 8 list entries at a time and the gather of the touching entries' records.
// Each computes what its scalar twin in pair_forces_batched computes, operation by operation (no
// contraction: forces.cpp is compiled with -ffp-contract=off), and runs only where batching_wide()
// (contact/kernels.hpp); BatchedForces compares the tiers bit for bit.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "soilsweep/dem/world.hpp"
#include "contact/kernels.hpp"

#if SOILSWEEP_HAVE_WIDE
// GCC 12's AVX-512 intrinsics start from _mm512_undefined_pd(), which -Wmaybe-uninitialized reports at -O3
// (a false positive, GCC bug 105593); the pragma covers the header's lines, where it is reported
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

namespace soilsweep::dem {

// The valid lanes' doubles base[idx] (the others 0; a zero source also keeps GCC 12 from a false warning).
[[gnu::always_inline]] SOILSWEEP_WIDE_TARGET inline __m512d gather(__mmask8 valid, __m256i idx, const double* base) {
  return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), valid, idx, base, 8);
}

// Phase (1) of pair_forces_batched in the AVX-512 tier: the distance tests of the entries of rows
// [ib, ie) (at most kBatch - 8 of them, so that a full 8-lane store at the batch's next slot stays inside
// the batch), 8 entries per operation across rows, the touching ones compressed into B in list order.
// The arithmetic is separation()'s, operation by operation (no contraction: -ffp-contract=off in this
// file), and set_contact()'s: the same B, flags and histories as the scalar phase, bit for bit.
// kin/kin_size: the sphere records (prefetched ahead, as the
// scalar phase does), off: the levers (rolling friction only, or nullptr). Returns the touching count.
template <bool Periodic, int H, class HT>
SOILSWEEP_WIDE_TARGET int distance_tests_wide(const SpherePos* __restrict pos, const int* __restrict row,
                                              const int* __restrict pj, const std::uint8_t* __restrict img,
                                              std::uint8_t* __restrict act, HT* __restrict ph, const double* shx,
                                              const double* shy, int ib, int ie, ContactBatch& B,
                                              const char* kin, std::size_t kin_size, const V3* off, int np) {
  const int kb = row[ib], ke = row[ie];
  int ei[kBatch];  // the row of each entry
  for (int i = ib; i < ie; ++i)
    for (int k = row[i]; k < row[i + 1]; ++k) ei[k - kb] = i;
  const double* pd = &pos[0].x;  // SpherePos: 4 doubles; x, y, z, r of sphere s at pd[4 s + 0..3]
  constexpr int kAhead = 16;     // entries ahead for the prefetches (12 in the scalar phase, a chunk of 8 later)
  int n = 0;
  for (int k0 = kb; k0 < ke; k0 += 8) {
    const int m = std::min(8, ke - k0);
    const __mmask8 valid = static_cast<__mmask8>((1u << m) - 1u);
    for (int q = 0; q < m; ++q) {
      const int kp = std::min(k0 + q + kAhead, np - 1);
      const int jp = pj[kp];
      __builtin_prefetch(&pos[jp]);
      __builtin_prefetch(kin + static_cast<std::size_t>(jp) * kin_size);
      if (off) __builtin_prefetch(&off[jp]);
      __builtin_prefetch(ph + static_cast<std::size_t>(kp) * H, 1);
    }
    const __m256i jv = _mm256_maskz_loadu_epi32(valid, pj + k0);
    const __m256i iv = _mm256_maskz_loadu_epi32(valid, ei + (k0 - kb));
    const __m256i j4 = _mm256_slli_epi32(jv, 2), i4 = _mm256_slli_epi32(iv, 2);
    const __m512d bx = gather(valid, j4, pd + 0), by = gather(valid, j4, pd + 1), bz = gather(valid, j4, pd + 2),
                  br = gather(valid, j4, pd + 3);
    const __m512d ax = gather(valid, i4, pd + 0), ay = gather(valid, i4, pd + 1), az = gather(valid, i4, pd + 2),
                  ar = gather(valid, i4, pd + 3);
    __m512d dx = _mm512_sub_pd(ax, bx), dy = _mm512_sub_pd(ay, by);
    const __m512d dz = _mm512_sub_pd(az, bz);
    if constexpr (Periodic) {
      const __m256i cv = _mm256_cvtepu8_epi32(_mm_maskz_loadu_epi8(valid, img + k0));
      dx = _mm512_sub_pd(dx, gather(valid, cv, shx));
      dy = _mm512_sub_pd(dy, gather(valid, cv, shy));
    }
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
    const __m512d rs = _mm512_add_pd(ar, br);
    // !(d2 >= rs * rs): "not greater or equal", true on NaN as the scalar test
    const __mmask8 touch = static_cast<__mmask8>(_mm512_cmp_pd_mask(d2, _mm512_mul_pd(rs, rs), _CMP_NGE_UQ) & valid);
    const __m128i was = _mm_maskz_loadu_epi8(valid, act + k0);
    const __mmask8 ended = static_cast<__mmask8>(_mm_test_epi8_mask(was, was) & ~touch & valid);
    if (ended) {  // a contact that ends, ends with its history (rare)
      for (int q = 0; q < m; ++q)
        if (ended >> q & 1u) {
          HT* h = ph + static_cast<std::size_t>(k0 + q) * H;
          for (int r = 0; r < H; ++r) h[r] = 0;
        }
    }
    _mm_mask_storeu_epi8(act + k0, valid, _mm_maskz_mov_epi8(touch, _mm_set1_epi8(1)));
    const __m256i kv = _mm256_add_epi32(_mm256_set1_epi32(k0), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(B.k + n), _mm256_maskz_compress_epi32(touch, kv));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(B.i + n), _mm256_maskz_compress_epi32(touch, iv));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(B.j + n), _mm256_maskz_compress_epi32(touch, jv));
    _mm512_storeu_pd(B.dx + n, _mm512_maskz_compress_pd(touch, dx));
    _mm512_storeu_pd(B.dy + n, _mm512_maskz_compress_pd(touch, dy));
    _mm512_storeu_pd(B.dz + n, _mm512_maskz_compress_pd(touch, dz));
    _mm512_storeu_pd(B.d2 + n, _mm512_maskz_compress_pd(touch, d2));
    _mm512_storeu_pd(B.ri + n, _mm512_maskz_compress_pd(touch, ar));
    _mm512_storeu_pd(B.rj + n, _mm512_maskz_compress_pd(touch, br));
    n += __builtin_popcount(touch);
  }
  return n;
}

// 8 x 8 doubles transposed: r[q] holds record q (8 fields); on return r[f] holds field f of the 8 records.
[[gnu::always_inline]] SOILSWEEP_WIDE_TARGET inline void transpose8(__m512d* r) {
  __m512d t[8], u[8];
  for (int q = 0; q < 8; q += 2) {
    t[q] = _mm512_unpacklo_pd(r[q], r[q + 1]);      // fields 0 2 4 6 of records q, q+1
    t[q + 1] = _mm512_unpackhi_pd(r[q], r[q + 1]);  // fields 1 3 5 7
  }
  for (int h = 0; h < 8; h += 4) {  // records h..h+3
    u[h] = _mm512_shuffle_f64x2(t[h], t[h + 2], 0x88);      // fields 0, 4
    u[h + 1] = _mm512_shuffle_f64x2(t[h], t[h + 2], 0xDD);  // fields 2, 6
    u[h + 2] = _mm512_shuffle_f64x2(t[h + 1], t[h + 3], 0x88);  // fields 1, 5
    u[h + 3] = _mm512_shuffle_f64x2(t[h + 1], t[h + 3], 0xDD);  // fields 3, 7
  }
  r[0] = _mm512_shuffle_f64x2(u[0], u[4], 0x88); r[4] = _mm512_shuffle_f64x2(u[0], u[4], 0xDD);
  r[2] = _mm512_shuffle_f64x2(u[1], u[5], 0x88); r[6] = _mm512_shuffle_f64x2(u[1], u[5], 0xDD);
  r[1] = _mm512_shuffle_f64x2(u[2], u[6], 0x88); r[5] = _mm512_shuffle_f64x2(u[2], u[6], 0xDD);
  r[3] = _mm512_shuffle_f64x2(u[3], u[7], 0x88); r[7] = _mm512_shuffle_f64x2(u[3], u[7], 0xDD);
}

// The gather after phase (1) in the wide tier: the first n8 (a multiple of 8) touching entries' masses,
// velocity differences, spins, histories and (rolling) levers, 8 entries per operation: each entry's two
// SphereKin records loaded whole (64 bytes in double; 32 in float, widened to double exactly, as the
// scalar gather's widened() does) and transposed. The values of the scalar gather (one subtraction per
// velocity component, the rest copies); acc/accm are prefetched as there, for the thread's own spheres
// (j < jend) only.
template <int H, bool Rolling, class HT>
SOILSWEEP_WIDE_TARGET void gather_wide(const SphereKinT<HT>* __restrict kin, const HT* __restrict ph,
                                       const SphereAccT<HT>* acc, const double* accm, const V3* __restrict off,
                                       ContactBatch& B, int n8, int jend) {
  const HT* kd = &kin[0].vx;  // SphereKin: vx vy vz m wx wy wz inv_i
  for (int c = 0; c < n8; c += 8) {
    __m512d ri[8], rj[8];
    for (int q = 0; q < 8; ++q) {
      const int jw = std::min(B.j[c + q], jend - 1);  // the thread's own accumulators only
      __builtin_prefetch(acc + jw, 1);
      if constexpr (Rolling) __builtin_prefetch(accm + jw, 1);
      const std::size_t a = 8 * static_cast<std::size_t>(B.i[c + q]), b = 8 * static_cast<std::size_t>(B.j[c + q]);
      if constexpr (std::is_same_v<HT, double>) {
        ri[q] = _mm512_loadu_pd(kd + a);
        rj[q] = _mm512_loadu_pd(kd + b);
      } else {
        ri[q] = _mm512_cvtps_pd(_mm256_loadu_ps(kd + a));
        rj[q] = _mm512_cvtps_pd(_mm256_loadu_ps(kd + b));
      }
    }
    transpose8(ri);
    transpose8(rj);
    _mm512_storeu_pd(B.mi + c, ri[3]); _mm512_storeu_pd(B.mj + c, rj[3]);
    _mm512_storeu_pd(B.vx + c, _mm512_sub_pd(ri[0], rj[0]));
    _mm512_storeu_pd(B.vy + c, _mm512_sub_pd(ri[1], rj[1]));
    _mm512_storeu_pd(B.vz + c, _mm512_sub_pd(ri[2], rj[2]));
    _mm512_storeu_pd(B.wix + c, ri[4]); _mm512_storeu_pd(B.wiy + c, ri[5]); _mm512_storeu_pd(B.wiz + c, ri[6]);
    _mm512_storeu_pd(B.wjx + c, rj[4]); _mm512_storeu_pd(B.wjy + c, rj[5]); _mm512_storeu_pd(B.wjz + c, rj[6]);
    const __m256i kH = _mm256_mullo_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(B.k + c)), _mm256_set1_epi32(H));
    for (int q = 0; q < H; ++q) {
      if constexpr (std::is_same_v<HT, double>) {
        _mm512_storeu_pd(B.h[q] + c, gather(0xFF, kH, ph + q));
      } else {
        const __m256 hf = _mm256_mmask_i32gather_ps(_mm256_setzero_ps(), 0xFF, kH, ph + q, 4);
        _mm512_storeu_pd(B.h[q] + c, _mm512_cvtps_pd(hf));
      }
    }
    if constexpr (Rolling) {
      const double* od = &off[0].x;  // V3: x y z
      const __m256i three = _mm256_set1_epi32(3);
      const __m256i i3 = _mm256_mullo_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(B.i + c)), three);
      const __m256i j3 = _mm256_mullo_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(B.j + c)), three);
      _mm512_storeu_pd(B.oix + c, gather(0xFF, i3, od + 0));
      _mm512_storeu_pd(B.oiy + c, gather(0xFF, i3, od + 1));
      _mm512_storeu_pd(B.oiz + c, gather(0xFF, i3, od + 2));
      _mm512_storeu_pd(B.ojx + c, gather(0xFF, j3, od + 0));
      _mm512_storeu_pd(B.ojy + c, gather(0xFF, j3, od + 1));
      _mm512_storeu_pd(B.ojz + c, gather(0xFF, j3, od + 2));
    }
  }
}

}  // namespace soilsweep::dem
#endif
