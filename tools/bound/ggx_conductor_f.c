/* A hand-written AVX-512 kernel of the GGX conductor's f, the arithmetic of brdfkit's generic
 * model (TorranceSparrow with a GGX distribution, the uncorrelated Smith term and the exact
 * conductor Fresnel term per RGB channel) with nothing else: no reflectance or weight factors,
 * no branches on the model's parameters, explicit fused multiply-adds. It bounds what the
 * generic code could gain on a CPU by being written by hand, and shows what splitting the loop
 * into stages (the geometry of a block of pairs, then its Fresnel term) and running pairs of
 * registers do there.
 *
 * Per group of 16 lanes it takes 8 square roots (two for the Smith terms, two for each channel's
 * Fresnel term) and 5 divisions (D, G, one for each channel).
 *
 *   tools/bound/run.sh [N] [REPS]
 *
 * prints evals/s of the three forms on 2 threads (OpenMP) beside `brdfkit bench ggx-gold`'s, for
 * N pairs uniform on the upper hemisphere in memory. */
#include <immintrin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}
#define S(x) _mm512_set1_ps(x)

/* The parameters as the generic model derives them: per channel eta^2 - k^2 and 4 eta^2 k^2;
 * alpha, 1 / alpha and 1 / (pi alpha^2). */
typedef struct {
    float a_c[3], b_c[3];
    float alpha, inv_alpha, inv_pi_alpha2;
} Params;

/* One channel of the conductor's reflectance from cos^2 (fresnel::fr_conductor_cos2). */
static inline __m512 fresnel(__m512 cos2, __m512 sin2, __m512 cos2x2, __m512 sin4, float a, float b) {
    __m512 t0 = _mm512_sub_ps(S(a), sin2);
    __m512 p = _mm512_sqrt_ps(_mm512_fmadd_ps(t0, t0, S(b)));
    __m512 ac2 = _mm512_sqrt_ps(_mm512_max_ps(_mm512_mul_ps(_mm512_add_ps(p, t0), cos2x2), S(0)));
    __m512 t1 = _mm512_add_ps(p, cos2);
    __m512 t3 = _mm512_fmadd_ps(cos2, p, sin4);
    __m512 num = _mm512_mul_ps(_mm512_sub_ps(t1, ac2), t3);
    __m512 den = _mm512_mul_ps(_mm512_add_ps(t1, ac2), _mm512_fmadd_ps(ac2, sin2, t3));
    __m512 r = _mm512_div_ps(num, den);
    __mmask16 finite = _mm512_cmp_ps_mask(_mm512_abs_ps(r), S(INFINITY), _CMP_LT_OQ);
    return _mm512_mask_blend_ps(finite, S(1.0f), r);
}

/* D G / (4 cos_o cos_i) (0 below the surface) and cos^2 of wo with the half vector. */
static inline void geometry(const Params *m, const float *wo[3], const float *wi[3], long i, __m512 *dg,
                            __m512 *cos2) {
    __m512 ox = _mm512_loadu_ps(wo[0] + i), oy = _mm512_loadu_ps(wo[1] + i), oz = _mm512_loadu_ps(wo[2] + i);
    __m512 ix = _mm512_loadu_ps(wi[0] + i), iy = _mm512_loadu_ps(wi[1] + i), iz = _mm512_loadu_ps(wi[2] + i);
    __m512 hx = _mm512_add_ps(ox, ix), hy = _mm512_add_ps(oy, iy), hz = _mm512_add_ps(oz, iz);
    __m512 len2 = _mm512_fmadd_ps(hz, hz, _mm512_fmadd_ps(hy, hy, _mm512_mul_ps(hx, hx)));
    __mmask16 valid = _mm512_cmp_ps_mask(oz, S(0), _CMP_GT_OQ) & _mm512_cmp_ps_mask(iz, S(0), _CMP_GT_OQ) &
                      _mm512_cmp_ps_mask(len2, S(0), _CMP_GT_OQ);
    *cos2 = _mm512_min_ps(_mm512_mul_ps(len2, S(0.25f)), S(1));
    __m512 sx = _mm512_mul_ps(hx, S(m->inv_alpha)), sy = _mm512_mul_ps(hy, S(m->inv_alpha));
    __m512 t = _mm512_fmadd_ps(hz, hz, _mm512_fmadd_ps(sy, sy, _mm512_mul_ps(sx, sx)));
    __m512 d = _mm512_mul_ps(_mm512_div_ps(_mm512_mul_ps(len2, len2), _mm512_mul_ps(t, t)), S(m->inv_pi_alpha2));
    __m512 co = _mm512_abs_ps(oz), ci = _mm512_abs_ps(iz);
    __m512 ax = _mm512_mul_ps(ox, S(m->alpha)), ay = _mm512_mul_ps(oy, S(m->alpha));
    __m512 a2o = _mm512_add_ps(co, _mm512_sqrt_ps(_mm512_fmadd_ps(co, co, _mm512_fmadd_ps(ay, ay, _mm512_mul_ps(ax, ax)))));
    ax = _mm512_mul_ps(ix, S(m->alpha));
    ay = _mm512_mul_ps(iy, S(m->alpha));
    __m512 a2i = _mm512_add_ps(ci, _mm512_sqrt_ps(_mm512_fmadd_ps(ci, ci, _mm512_fmadd_ps(ay, ay, _mm512_mul_ps(ax, ax)))));
    __m512 g = _mm512_div_ps(S(1), _mm512_mul_ps(a2o, a2i));
    *dg = _mm512_maskz_mov_ps(valid, _mm512_mul_ps(d, g));
}

static inline void value(const Params *m, __m512 dg, __m512 cos2, float *out[3], long i) {
    __m512 sin2 = _mm512_sub_ps(S(1), cos2), cos2x2 = _mm512_add_ps(cos2, cos2), sin4 = _mm512_mul_ps(sin2, sin2);
    for (int c = 0; c < 3; c++)
        _mm512_storeu_ps(out[c] + i, _mm512_mul_ps(fresnel(cos2, sin2, cos2x2, sin4, m->a_c[c], m->b_c[c]), dg));
}

/* 16 lanes a step. */
static void single(const Params *m, const float *wo[3], const float *wi[3], float *out[3], long n) {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; i += 16) {
        __m512 dg, c;
        geometry(m, wo, wi, i, &dg, &c);
        value(m, dg, c, out, i);
    }
}

/* Two registers of 16 a step, as brdfkit's AVX-512 level runs. */
static void paired(const Params *m, const float *wo[3], const float *wi[3], float *out[3], long n) {
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; i += 32) {
        __m512 dg0, c0, dg1, c1;
        geometry(m, wo, wi, i, &dg0, &c0);
        geometry(m, wo, wi, i + 16, &dg1, &c1);
        value(m, dg0, c0, out, i);
        value(m, dg1, c1, out, i + 16);
    }
}

/* Blocks of 256 pairs: the geometry of the block into a buffer, then the Fresnel terms. */
#define BLOCK 256
static void staged(const Params *m, const float *wo[3], const float *wi[3], float *out[3], long n) {
#pragma omp parallel for schedule(static)
    for (long b = 0; b < n; b += BLOCK) {
        float bdg[BLOCK] __attribute__((aligned(64))), bc[BLOCK] __attribute__((aligned(64)));
        for (int j = 0; j < BLOCK; j += 16) {
            __m512 dg, c;
            geometry(m, wo, wi, b + j, &dg, &c);
            _mm512_store_ps(bdg + j, dg);
            _mm512_store_ps(bc + j, c);
        }
        for (int j = 0; j < BLOCK; j += 16) value(m, _mm512_load_ps(bdg + j), _mm512_load_ps(bc + j), out, b + j);
    }
}

int main(int argc, char **argv) {
    long n = argc > 1 ? atol(argv[1]) : 2000000;
    int reps = argc > 2 ? atoi(argv[2]) : 20;
    n = (n + BLOCK - 1) / BLOCK * BLOCK;
    /* ggx-gold of `brdfkit list --materials`: alpha 0.2, the RGB eta and k of gold ("Au" in
     * crates/brdfkit/src/fresnel/metals_rgb.rs). */
    const float eta[3] = {0.08005040f, 0.40465456f, 1.56135411f}, k[3] = {3.39046229f, 2.50377285f, 1.77089381f};
    const float alpha = 0.2f;
    Params m;
    for (int c = 0; c < 3; c++) {
        m.a_c[c] = eta[c] * eta[c] - k[c] * k[c];
        m.b_c[c] = 4 * eta[c] * eta[c] * k[c] * k[c];
    }
    m.alpha = alpha;
    m.inv_alpha = 1 / alpha;
    m.inv_pi_alpha2 = (float)(1 / (M_PI * alpha * alpha));
    float *w[6], *out[3];
    for (int j = 0; j < 6; j++) w[j] = aligned_alloc(64, n * sizeof(float));
    for (int j = 0; j < 3; j++) out[j] = aligned_alloc(64, n * sizeof(float));
    srand(1);
    for (long i = 0; i < n; i++)
        for (int s = 0; s < 2; s++) {
            float z = rand() / (float)RAND_MAX, phi = 2 * (float)M_PI * rand() / (float)RAND_MAX;
            float r = sqrtf(fmaxf(0, 1 - z * z));
            w[3 * s][i] = r * cosf(phi);
            w[3 * s + 1][i] = r * sinf(phi);
            w[3 * s + 2][i] = z;
        }
    const float *wo[3] = {w[0], w[1], w[2]}, *wi[3] = {w[3], w[4], w[5]};
    void (*forms[3])(const Params *, const float *[3], const float *[3], float *[3], long) = {single, paired, staged};
    const char *names[3] = {"single", "paired", "staged"};
    for (int f = 0; f < 3; f++) {
        forms[f](&m, wo, wi, out, n); /* warm-up */
        double t0 = now();
        for (int r = 0; r < reps; r++) forms[f](&m, wo, wi, out, n);
        printf("%s_evals_per_second: %.4e\n", names[f], reps * (double)n / (now() - t0));
    }
    double check = 0;
    for (long i = 0; i < n; i++) check += out[0][i] + out[1][i] + out[2][i];
    printf("checksum: %.6e\n", check);
    return 0;
}
