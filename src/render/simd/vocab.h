/* vocab.h -- one vocabulary for the vector code at two widths: eight lanes
 * with AVX2 (SIMD_WIDTH 8) or sixteen with AVX-512F (SIMD_WIDTH 16). The
 * kernels (the headers of render/simd/ and each renderer's *_simd.h) are written once
 * in these words and compiled once per width (render/kernels_avx2.c,
 * kernels_avx512.c; bench/roofline_*.c), each file alone with its
 * instruction set, never with FMA: every product and sum rounds as the
 * scalar code's does, so results are bit-identical.
 *
 * VF is a vector of floats, VI of int32, VM a lane mask (a vector of
 * all-ones lanes for AVX2, a bit mask for AVX-512). */
#ifndef UMBRA_SIMD_VOCAB_H
#define UMBRA_SIMD_VOCAB_H

#include <immintrin.h>
#include <stdint.h>

#if defined(__FMA__)
#error "the vector code must be compiled without FMA: its results must round as the scalar code's"
#endif

#if SIMD_WIDTH == 8
#if !defined(__AVX2__)
#error "SIMD_WIDTH 8 needs -mavx2"
#endif
typedef __m256 VF;
typedef __m256i VI;
typedef __m256 VM;
#define W 8
#define SPLAT(x) _mm256_set1_ps(x)
#define FZERO() _mm256_setzero_ps()
#define ADD(a, b) _mm256_add_ps(a, b)
#define SUB(a, b) _mm256_sub_ps(a, b)
#define MUL(a, b) _mm256_mul_ps(a, b)
#define DIV(a, b) _mm256_div_ps(a, b)
#define SQRT(a) _mm256_sqrt_ps(a)
#define FLOOR(a) _mm256_floor_ps(a)
#define LT(a, b) _mm256_cmp_ps(a, b, _CMP_LT_OQ)
#define LE(a, b) _mm256_cmp_ps(a, b, _CMP_LE_OQ)
#define GT(a, b) _mm256_cmp_ps(a, b, _CMP_GT_OQ)
#define GE(a, b) _mm256_cmp_ps(a, b, _CMP_GE_OQ)
#define SELECT(m, yes, no) _mm256_blendv_ps(no, yes, m)
#define SELECT_I(m, yes, no) _mm256_blendv_epi8(no, yes, _mm256_castps_si256(m))
#define ZERO_UNLESS(m, x) _mm256_and_ps(x, m)
#define M_AND(a, b) _mm256_and_ps(a, b)
#define M_OR(a, b) _mm256_or_ps(a, b)
#define M_ANDNOT(a, b) _mm256_andnot_ps(b, a)   /* a and not b */
#define M_BITS(m) _mm256_movemask_ps(m)
#define M_NONE() _mm256_setzero_ps()
#define M_ALL() _mm256_castsi256_ps(_mm256_set1_epi32(-1))
#define LOADU(p) _mm256_loadu_ps(p)
#define STOREU(p, v) _mm256_storeu_ps(p, v)
#define LOADU_I(p) _mm256_loadu_si256((const __m256i *)(const void *)(p))
#define STOREU_I(p, v) _mm256_storeu_si256((__m256i *)(void *)(p), v)
/* lane j of the result: lane idx[j] of v */
#define PERMUTE_I(v, idx) _mm256_permutevar8x32_epi32(v, idx)
#define LANE0_I(v) _mm256_cvtsi256_si32(v)
/* For each 8-bit mask, the lanes whose bit is set, in order, one byte
 * each (byte k: the k-th set bit's lane; the rest 0). */
static const uint64_t compress_lanes[256] = {
    0x0000000000000000ull, 0x0000000000000000ull, 0x0000000000000001ull, 0x0000000000000100ull,
    0x0000000000000002ull, 0x0000000000000200ull, 0x0000000000000201ull, 0x0000000000020100ull,
    0x0000000000000003ull, 0x0000000000000300ull, 0x0000000000000301ull, 0x0000000000030100ull,
    0x0000000000000302ull, 0x0000000000030200ull, 0x0000000000030201ull, 0x0000000003020100ull,
    0x0000000000000004ull, 0x0000000000000400ull, 0x0000000000000401ull, 0x0000000000040100ull,
    0x0000000000000402ull, 0x0000000000040200ull, 0x0000000000040201ull, 0x0000000004020100ull,
    0x0000000000000403ull, 0x0000000000040300ull, 0x0000000000040301ull, 0x0000000004030100ull,
    0x0000000000040302ull, 0x0000000004030200ull, 0x0000000004030201ull, 0x0000000403020100ull,
    0x0000000000000005ull, 0x0000000000000500ull, 0x0000000000000501ull, 0x0000000000050100ull,
    0x0000000000000502ull, 0x0000000000050200ull, 0x0000000000050201ull, 0x0000000005020100ull,
    0x0000000000000503ull, 0x0000000000050300ull, 0x0000000000050301ull, 0x0000000005030100ull,
    0x0000000000050302ull, 0x0000000005030200ull, 0x0000000005030201ull, 0x0000000503020100ull,
    0x0000000000000504ull, 0x0000000000050400ull, 0x0000000000050401ull, 0x0000000005040100ull,
    0x0000000000050402ull, 0x0000000005040200ull, 0x0000000005040201ull, 0x0000000504020100ull,
    0x0000000000050403ull, 0x0000000005040300ull, 0x0000000005040301ull, 0x0000000504030100ull,
    0x0000000005040302ull, 0x0000000504030200ull, 0x0000000504030201ull, 0x0000050403020100ull,
    0x0000000000000006ull, 0x0000000000000600ull, 0x0000000000000601ull, 0x0000000000060100ull,
    0x0000000000000602ull, 0x0000000000060200ull, 0x0000000000060201ull, 0x0000000006020100ull,
    0x0000000000000603ull, 0x0000000000060300ull, 0x0000000000060301ull, 0x0000000006030100ull,
    0x0000000000060302ull, 0x0000000006030200ull, 0x0000000006030201ull, 0x0000000603020100ull,
    0x0000000000000604ull, 0x0000000000060400ull, 0x0000000000060401ull, 0x0000000006040100ull,
    0x0000000000060402ull, 0x0000000006040200ull, 0x0000000006040201ull, 0x0000000604020100ull,
    0x0000000000060403ull, 0x0000000006040300ull, 0x0000000006040301ull, 0x0000000604030100ull,
    0x0000000006040302ull, 0x0000000604030200ull, 0x0000000604030201ull, 0x0000060403020100ull,
    0x0000000000000605ull, 0x0000000000060500ull, 0x0000000000060501ull, 0x0000000006050100ull,
    0x0000000000060502ull, 0x0000000006050200ull, 0x0000000006050201ull, 0x0000000605020100ull,
    0x0000000000060503ull, 0x0000000006050300ull, 0x0000000006050301ull, 0x0000000605030100ull,
    0x0000000006050302ull, 0x0000000605030200ull, 0x0000000605030201ull, 0x0000060503020100ull,
    0x0000000000060504ull, 0x0000000006050400ull, 0x0000000006050401ull, 0x0000000605040100ull,
    0x0000000006050402ull, 0x0000000605040200ull, 0x0000000605040201ull, 0x0000060504020100ull,
    0x0000000006050403ull, 0x0000000605040300ull, 0x0000000605040301ull, 0x0000060504030100ull,
    0x0000000605040302ull, 0x0000060504030200ull, 0x0000060504030201ull, 0x0006050403020100ull,
    0x0000000000000007ull, 0x0000000000000700ull, 0x0000000000000701ull, 0x0000000000070100ull,
    0x0000000000000702ull, 0x0000000000070200ull, 0x0000000000070201ull, 0x0000000007020100ull,
    0x0000000000000703ull, 0x0000000000070300ull, 0x0000000000070301ull, 0x0000000007030100ull,
    0x0000000000070302ull, 0x0000000007030200ull, 0x0000000007030201ull, 0x0000000703020100ull,
    0x0000000000000704ull, 0x0000000000070400ull, 0x0000000000070401ull, 0x0000000007040100ull,
    0x0000000000070402ull, 0x0000000007040200ull, 0x0000000007040201ull, 0x0000000704020100ull,
    0x0000000000070403ull, 0x0000000007040300ull, 0x0000000007040301ull, 0x0000000704030100ull,
    0x0000000007040302ull, 0x0000000704030200ull, 0x0000000704030201ull, 0x0000070403020100ull,
    0x0000000000000705ull, 0x0000000000070500ull, 0x0000000000070501ull, 0x0000000007050100ull,
    0x0000000000070502ull, 0x0000000007050200ull, 0x0000000007050201ull, 0x0000000705020100ull,
    0x0000000000070503ull, 0x0000000007050300ull, 0x0000000007050301ull, 0x0000000705030100ull,
    0x0000000007050302ull, 0x0000000705030200ull, 0x0000000705030201ull, 0x0000070503020100ull,
    0x0000000000070504ull, 0x0000000007050400ull, 0x0000000007050401ull, 0x0000000705040100ull,
    0x0000000007050402ull, 0x0000000705040200ull, 0x0000000705040201ull, 0x0000070504020100ull,
    0x0000000007050403ull, 0x0000000705040300ull, 0x0000000705040301ull, 0x0000070504030100ull,
    0x0000000705040302ull, 0x0000070504030200ull, 0x0000070504030201ull, 0x0007050403020100ull,
    0x0000000000000706ull, 0x0000000000070600ull, 0x0000000000070601ull, 0x0000000007060100ull,
    0x0000000000070602ull, 0x0000000007060200ull, 0x0000000007060201ull, 0x0000000706020100ull,
    0x0000000000070603ull, 0x0000000007060300ull, 0x0000000007060301ull, 0x0000000706030100ull,
    0x0000000007060302ull, 0x0000000706030200ull, 0x0000000706030201ull, 0x0000070603020100ull,
    0x0000000000070604ull, 0x0000000007060400ull, 0x0000000007060401ull, 0x0000000706040100ull,
    0x0000000007060402ull, 0x0000000706040200ull, 0x0000000706040201ull, 0x0000070604020100ull,
    0x0000000007060403ull, 0x0000000706040300ull, 0x0000000706040301ull, 0x0000070604030100ull,
    0x0000000706040302ull, 0x0000070604030200ull, 0x0000070604030201ull, 0x0007060403020100ull,
    0x0000000000070605ull, 0x0000000007060500ull, 0x0000000007060501ull, 0x0000000706050100ull,
    0x0000000007060502ull, 0x0000000706050200ull, 0x0000000706050201ull, 0x0000070605020100ull,
    0x0000000007060503ull, 0x0000000706050300ull, 0x0000000706050301ull, 0x0000070605030100ull,
    0x0000000706050302ull, 0x0000070605030200ull, 0x0000070605030201ull, 0x0007060503020100ull,
    0x0000000007060504ull, 0x0000000706050400ull, 0x0000000706050401ull, 0x0000070605040100ull,
    0x0000000706050402ull, 0x0000070605040200ull, 0x0000070605040201ull, 0x0007060504020100ull,
    0x0000000706050403ull, 0x0000070605040300ull, 0x0000070605040301ull, 0x0007060504030100ull,
    0x0000070605040302ull, 0x0007060504030200ull, 0x0007060504030201ull, 0x0706050403020100ull,
};
/* Store the lanes of v whose bit is set in `bits`, in order, at dst;
 * returns how many. AVX2 has no compress: the lanes are permuted into
 * place (compress_lanes). Where dst has room for W lanes (`room`), the
 * whole vector is stored, whatever the lanes past the first n hold;
 * else only the first n, by a masked store, which costs several plain
 * ones (docs/perf-log.md, "masked stores"). */
static inline int compress_store_i(int32_t *dst, int bits, __m256i v, int room)
{
    const int n = __builtin_popcount((unsigned)bits);
    const __m256i lanes = _mm256_cvtepu8_epi32(_mm_loadl_epi64((const __m128i *)(const void *)&compress_lanes[bits]));
    const __m256i packed = _mm256_permutevar8x32_epi32(v, lanes);
    if (room) {
        _mm256_storeu_si256((__m256i *)(void *)dst, packed);
    } else {
        const __m256i first_n = _mm256_cmpgt_epi32(_mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
        _mm256_maskstore_epi32((int *)dst, first_n, packed);
    }
    return n;
}
/* base[idx] = v in the lanes whose bit is set (no two lanes alike). */
static inline void scatter_f(float *base, __m256i idx, int bits, __m256 v)
{
    int32_t i[8];
    float f[8];
    _mm256_storeu_si256((__m256i *)(void *)i, idx);
    _mm256_storeu_ps(f, v);
    for (; bits; bits &= bits - 1) {
        int j = __builtin_ctz((unsigned)bits);
        base[i[j]] = f[j];
    }
}
#define ISPLAT(x) _mm256_set1_epi32(x)
#define IZERO() _mm256_setzero_si256()
#define IADD(a, b) _mm256_add_epi32(a, b)
#define IMUL(a, b) _mm256_mullo_epi32(a, b)
#define IMIN(a, b) _mm256_min_epi32(a, b)
#define IMAX(a, b) _mm256_max_epi32(a, b)
#define IAND(a, b) _mm256_and_si256(a, b)
#define IXOR(a, b) _mm256_xor_si256(a, b)
#define ISRL(a, n) _mm256_srli_epi32(a, n)
#define ISRA(a, n) _mm256_srai_epi32(a, n)
#define ISLL(a, n) _mm256_slli_epi32(a, n)
#define IGT(a, b) _mm256_castsi256_ps(_mm256_cmpgt_epi32(a, b))
#define IEQ(a, b) _mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b))
#define CVTT(a) _mm256_cvttps_epi32(a)
#define CVT(a) _mm256_cvtepi32_ps(a)
#define AS_F(a) _mm256_castsi256_ps(a)
#define AS_I(a) _mm256_castps_si256(a)
#define IOTA() _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)
/* Gathers: lanes outside m read nothing and give 0; scale is the element
 * size in bytes (a constant). */
#define GATHER_I(base, idx, m, scale) \
    _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), (const int *)(const void *)(base), idx, _mm256_castps_si256(m), scale)
#define GATHER_F(base, idx, m) _mm256_mask_i32gather_ps(_mm256_setzero_ps(), base, idx, m, 4)
/* 64-bit elements gathered for lanes 0-3 (lo) and 4-7 (hi): their first
 * 32 bits in *a, their second in *b. */
static inline void split_pairs(__m256i lo, __m256i hi, __m256i *a, __m256i *b)
{
    const __m256i sel = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
    const __m256i l = _mm256_permutevar8x32_epi32(lo, sel), h = _mm256_permutevar8x32_epi32(hi, sel);
    *a = _mm256_permute2x128_si256(l, h, 0x20);
    *b = _mm256_permute2x128_si256(l, h, 0x31);
}
/* The 8 bytes at base + scale idx (scale a constant) in the lanes of m,
 * others 0: the first 4 in *a, the next 4 in *b. One 64-bit gather reads
 * what two 32-bit gathers did, with half the loads. */
#define GATHER_PAIRS_I(base, idx, m, scale, a, b)                                                                  \
    split_pairs(_mm256_mask_i32gather_epi64(_mm256_setzero_si256(), (const long long *)(const void *)(base),       \
                                            _mm256_castsi256_si128(idx),                                           \
                                            _mm256_cvtepi32_epi64(_mm256_castsi256_si128(_mm256_castps_si256(m))), \
                                            scale),                                                                \
                _mm256_mask_i32gather_epi64(_mm256_setzero_si256(), (const long long *)(const void *)(base),       \
                                            _mm256_extracti128_si256(idx, 1),                                      \
                                            _mm256_cvtepi32_epi64(_mm256_extracti128_si256(_mm256_castps_si256(m), 1)), \
                                            scale),                                                                \
                a, b)
/* base[idx] = a, base[idx + 1] = b in the lanes whose bit is set (no two
 * lanes' pairs overlap). */
static inline void scatter_pairs(float *base, __m256i idx, int bits, __m256 a, __m256 b)
{
    int32_t i[8];
    float fa[8], fb[8];
    _mm256_storeu_si256((__m256i *)(void *)i, idx);
    _mm256_storeu_ps(fa, a);
    _mm256_storeu_ps(fb, b);
    for (; bits; bits &= bits - 1) {
        const int j = __builtin_ctz((unsigned)bits);
        base[i[j]] = fa[j];
        base[i[j] + 1] = fb[j];
    }
}
/* The lanes whose bit is set in `bits`. */
#define M_FROM_BITS(bits) IGT(IAND(ISPLAT(bits), _mm256_sllv_epi32(ISPLAT(1), IOTA())), IZERO())
/* Eight RGBA pixels side by side from p on, as their r, g, b and a in
 * c[0..3] (a 4x4 transpose in each half), and back: where the pixels of
 * a chunk are neighbours, this replaces two pair gathers and a pair
 * scatter, which AVX2 has to emulate lane by lane. */
static inline void load_rgba_run(const float *p, __m256 c[4])
{
    const __m256 u0 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(p + 16), 1);
    const __m256 u1 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 4)), _mm_loadu_ps(p + 20), 1);
    const __m256 u2 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 8)), _mm_loadu_ps(p + 24), 1);
    const __m256 u3 = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 12)), _mm_loadu_ps(p + 28), 1);
    const __m256 t0 = _mm256_unpacklo_ps(u0, u1), t1 = _mm256_unpackhi_ps(u0, u1);   /* r r g g, b b a a */
    const __m256 t2 = _mm256_unpacklo_ps(u2, u3), t3 = _mm256_unpackhi_ps(u2, u3);
    c[0] = _mm256_shuffle_ps(t0, t2, 0x44);
    c[1] = _mm256_shuffle_ps(t0, t2, 0xee);
    c[2] = _mm256_shuffle_ps(t1, t3, 0x44);
    c[3] = _mm256_shuffle_ps(t1, t3, 0xee);
}
static inline void store_rgba_run(float *p, const __m256 c[4])
{
    const __m256 t0 = _mm256_unpacklo_ps(c[0], c[1]), t1 = _mm256_unpackhi_ps(c[0], c[1]);   /* r g r g */
    const __m256 t2 = _mm256_unpacklo_ps(c[2], c[3]), t3 = _mm256_unpackhi_ps(c[2], c[3]);   /* b a b a */
    const __m256 u[4] = {_mm256_shuffle_ps(t0, t2, 0x44), _mm256_shuffle_ps(t0, t2, 0xee),
                         _mm256_shuffle_ps(t1, t3, 0x44), _mm256_shuffle_ps(t1, t3, 0xee)};
    for (int j = 0; j < 4; j++) {                /* pixels j and j + 4 */
        _mm_storeu_ps(p + 4 * j, _mm256_castps256_ps128(u[j]));
        _mm_storeu_ps(p + 16 + 4 * j, _mm256_extractf128_ps(u[j], 1));
    }
}

#elif SIMD_WIDTH == 16
#if !defined(__AVX512F__)
#error "SIMD_WIDTH 16 needs -mavx512f"
#endif
typedef __m512 VF;
typedef __m512i VI;
typedef __mmask16 VM;
#define W 16
#define SPLAT(x) _mm512_set1_ps(x)
#define FZERO() _mm512_setzero_ps()
#define ADD(a, b) _mm512_add_ps(a, b)
#define SUB(a, b) _mm512_sub_ps(a, b)
#define MUL(a, b) _mm512_mul_ps(a, b)
#define DIV(a, b) _mm512_div_ps(a, b)
#define SQRT(a) _mm512_sqrt_ps(a)
#define FLOOR(a) _mm512_floor_ps(a)
#define LT(a, b) _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ)
#define LE(a, b) _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ)
#define GT(a, b) _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ)
#define GE(a, b) _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ)
#define SELECT(m, yes, no) _mm512_mask_blend_ps(m, no, yes)
#define SELECT_I(m, yes, no) _mm512_mask_blend_epi32(m, no, yes)
#define ZERO_UNLESS(m, x) _mm512_maskz_mov_ps(m, x)
#define M_AND(a, b) ((__mmask16)((a) & (b)))
#define M_OR(a, b) ((__mmask16)((a) | (b)))
#define M_ANDNOT(a, b) ((__mmask16)((a) & ~(b)))
#define M_BITS(m) ((int)(m))
#define M_NONE() ((__mmask16)0)
#define M_ALL() ((__mmask16)0xffff)
#define LOADU(p) _mm512_loadu_ps(p)
#define STOREU(p, v) _mm512_storeu_ps(p, v)
#define LOADU_I(p) _mm512_loadu_si512((const void *)(p))
#define STOREU_I(p, v) _mm512_storeu_si512((void *)(p), v)
#define PERMUTE_I(v, idx) _mm512_permutexvar_epi32(idx, v)
#define LANE0_I(v) _mm512_cvtsi512_si32(v)
static inline int compress_store_i(int32_t *dst, int bits, __m512i v, int room)
{
    (void)room;   /* (the AVX2 version's plain store, untried here: no AVX-512 machine to time it on) */
    _mm512_mask_compressstoreu_epi32(dst, (__mmask16)bits, v);
    return __builtin_popcount((unsigned)bits);
}
static inline void scatter_f(float *base, __m512i idx, int bits, __m512 v)
{
    _mm512_mask_i32scatter_ps(base, (__mmask16)bits, idx, v, 4);
}
#define ISPLAT(x) _mm512_set1_epi32(x)
#define IZERO() _mm512_setzero_si512()
#define IADD(a, b) _mm512_add_epi32(a, b)
#define IMUL(a, b) _mm512_mullo_epi32(a, b)
#define IMIN(a, b) _mm512_min_epi32(a, b)
#define IMAX(a, b) _mm512_max_epi32(a, b)
#define IAND(a, b) _mm512_and_si512(a, b)
#define IXOR(a, b) _mm512_xor_si512(a, b)
#define ISRL(a, n) _mm512_srli_epi32(a, n)
#define ISRA(a, n) _mm512_srai_epi32(a, n)
#define ISLL(a, n) _mm512_slli_epi32(a, n)
#define IGT(a, b) _mm512_cmpgt_epi32_mask(a, b)
#define IEQ(a, b) _mm512_cmpeq_epi32_mask(a, b)
#define CVTT(a) _mm512_cvttps_epi32(a)
#define CVT(a) _mm512_cvtepi32_ps(a)
#define AS_F(a) _mm512_castsi512_ps(a)
#define AS_I(a) _mm512_castps_si512(a)
#define IOTA() _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
#define GATHER_I(base, idx, m, scale) \
    _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m, idx, (const void *)(base), scale)
#define GATHER_F(base, idx, m) _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, idx, (const void *)(base), 4)
#define M_FROM_BITS(bits) ((__mmask16)(bits))
/* 64-bit elements gathered for lanes 0-7 (lo) and 8-15 (hi): their first
 * 32 bits in *a, their second in *b. */
static inline void split_pairs(__m512i lo, __m512i hi, __m512i *a, __m512i *b)
{
    const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    *a = _mm512_permutex2var_epi32(lo, even, hi);
    *b = _mm512_permutex2var_epi32(lo, _mm512_add_epi32(even, _mm512_set1_epi32(1)), hi);
}
/* The 8 bytes at base + scale idx (scale a constant) in the lanes of m,
 * others 0: the first 4 in *a, the next 4 in *b. One 64-bit gather reads
 * what two 32-bit gathers did, with half the loads. */
#define GATHER_PAIRS_I(base, idx, m, scale, a, b)                                                               \
    split_pairs(_mm512_mask_i32gather_epi64(_mm512_setzero_si512(), (__mmask8)(m), _mm512_castsi512_si256(idx), \
                                            (const void *)(base), scale),                                       \
                _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), (__mmask8)((m) >> 8),                       \
                                            _mm512_extracti64x4_epi64(idx, 1), (const void *)(base), scale),    \
                a, b)
/* base[idx] = a, base[idx + 1] = b in the lanes whose bit is set (no two
 * lanes' pairs overlap): one 64-bit scatter per eight lanes. */
static inline void scatter_pairs(float *base, __m512i idx, int bits, __m512 a, __m512 b)
{
    const __m512i lo = _mm512_setr_epi32(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
    const __m512i hi = _mm512_add_epi32(lo, _mm512_set1_epi32(8));
    _mm512_mask_i32scatter_epi64(base, (__mmask8)bits, _mm512_castsi512_si256(idx),
                                 _mm512_castps_si512(_mm512_permutex2var_ps(a, lo, b)), 4);
    _mm512_mask_i32scatter_epi64(base, (__mmask8)(bits >> 8), _mm512_extracti64x4_epi64(idx, 1),
                                 _mm512_castps_si512(_mm512_permutex2var_ps(a, hi, b)), 4);
}

#else
#error "SIMD_WIDTH must be 8 or 16"
#endif

/* base[idx] in *a and base[idx + 1] in *b, in the lanes of m (others 0). */
static inline void gather_pairs(const float *base, VI idx, VM m, VF *a, VF *b)
{
    VI ai, bi;
    GATHER_PAIRS_I(base, idx, m, 4, &ai, &bi);
    *a = AS_F(ai);
    *b = AS_F(bi);
}

/* g a + f b, as sampler.c's LERP */
#define LERP(g, f, a, b) ADD(MUL(g, a), MUL(f, b))
/* -x where m is set (an exact sign flip, as the scalar -x) */
#define NEG_WHERE(m, x) SELECT(m, AS_F(IXOR(AS_I(x), ISPLAT((int)0x80000000u))), x)

#endif
