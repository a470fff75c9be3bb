// The memory bound of the Python path's layout: how fast this machine moves the bytes that
// `m.eval` on (N, 3) float32 rows must move, against the bytes that `brdfkit bench` moves for
// the same material from structure-of-arrays input. No BRDF arithmetic: each loop only reads
// and writes what its shape needs, with AVX-512 loads and non-temporal stores, on all threads.
//
//   gcc -O2 -march=x86-64-v4 -fopenmp tools/bound/rows_memory.c -o /tmp/rows_memory
//   /tmp/rows_memory [pairs, default 1e7] [passes, default 7]
//
// Shapes (bytes a pair):
//   rows-in-rows-out  two (N, 3) inputs read whole, an (N, 3) output (24 + 12): m.eval's least
//   rows-in           the two (N, 3) inputs read, nothing written (24)
//   z-in-3-out        two z arrays in, three arrays out (8 + 12): the Lambertian benchmark
//   3-out             three arrays written, nothing read (12): a smooth specular benchmark (f = 0)
// Each prints the median pass in pairs a second; the ratios at the end are the ceilings of
// m.eval / bench for a model whose f needs only z (Lambertian) or no direction (f = 0).
#include <immintrin.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static float *alloc(size_t n) {
    float *p = aligned_alloc(64, (n * sizeof(float) + 63) / 64 * 64);
    if (!p) {
        fprintf(stderr, "error: out of memory for %zu floats\n", n);
        exit(1);
    }
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) p[i] = (float)(i % 7) * 0.1f + 0.05f;  // first touch on each thread
    return p;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

// Groups of 16 pairs; n is a multiple of 16.
static void rows_in_rows_out(const float *wo, const float *wi, float *out, size_t n) {
#pragma omp parallel for schedule(static)
    for (size_t g = 0; g < n / 16; g++) {
        const float *a = wo + 48 * g, *b = wi + 48 * g;
        __m512 s0 = _mm512_min_ps(_mm512_load_ps(a), _mm512_load_ps(b));
        __m512 s1 = _mm512_min_ps(_mm512_load_ps(a + 16), _mm512_load_ps(b + 16));
        __m512 s2 = _mm512_min_ps(_mm512_load_ps(a + 32), _mm512_load_ps(b + 32));
        _mm512_stream_ps(out + 48 * g, s0);
        _mm512_stream_ps(out + 48 * g + 16, s1);
        _mm512_stream_ps(out + 48 * g + 32, s2);
    }
    _mm_sfence();
}

static float rows_in(const float *wo, const float *wi, size_t n) {
    float total = 0;
#pragma omp parallel reduction(+ : total)
    {
        __m512 acc = _mm512_setzero_ps();
#pragma omp for schedule(static)
        for (size_t g = 0; g < n / 16; g++) {
            const float *a = wo + 48 * g, *b = wi + 48 * g;
            for (int k = 0; k < 48; k += 16)
                acc = _mm512_add_ps(acc, _mm512_min_ps(_mm512_load_ps(a + k), _mm512_load_ps(b + k)));
        }
        total += _mm512_reduce_add_ps(acc);
    }
    return total;
}

static void z_in_3_out(const float *zo, const float *zi, float *r, float *g_, float *b_, size_t n) {
#pragma omp parallel for schedule(static)
    for (size_t g = 0; g < n / 16; g++) {
        __m512 v = _mm512_min_ps(_mm512_load_ps(zo + 16 * g), _mm512_load_ps(zi + 16 * g));
        _mm512_stream_ps(r + 16 * g, v);
        _mm512_stream_ps(g_ + 16 * g, v);
        _mm512_stream_ps(b_ + 16 * g, v);
    }
    _mm_sfence();
}

static void out_3(float *r, float *g_, float *b_, size_t n) {
    __m512 z = _mm512_setzero_ps();
#pragma omp parallel for schedule(static)
    for (size_t g = 0; g < n / 16; g++) {
        _mm512_stream_ps(r + 16 * g, z);
        _mm512_stream_ps(g_ + 16 * g, z);
        _mm512_stream_ps(b_ + 16 * g, z);
    }
    _mm_sfence();
}

int main(int argc, char **argv) {
    size_t n = argc > 1 ? (size_t)atof(argv[1]) : 10000000;
    int passes = argc > 2 ? atoi(argv[2]) : 7;
    if (n < 16 || passes < 1 || passes > 1000) {
        fprintf(stderr, "error: pairs must be at least 16 and passes 1 to 1000\n");
        return 1;
    }
    n = n / 16 * 16;
    float *wo = alloc(3 * n), *wi = alloc(3 * n), *out = alloc(3 * n);
    float *zo = alloc(n), *zi = alloc(n), *r = alloc(n), *g = alloc(n), *b = alloc(n);
    const char *names[4] = {"rows-in-rows-out", "rows-in", "z-in-3-out", "3-out"};
    double rate[4];
    volatile float sink = 0;
    for (int s = 0; s < 4; s++) {
        double t[1001];
        for (int p = 0; p <= passes; p++) {  // pass 0 warms up
            double t0 = now();
            switch (s) {
                case 0: rows_in_rows_out(wo, wi, out, n); break;
                case 1: sink += rows_in(wo, wi, n); break;
                case 2: z_in_3_out(zo, zi, r, g, b, n); break;
                default: out_3(r, g, b, n); break;
            }
            t[p] = now() - t0;
        }
        qsort(t + 1, passes, sizeof(double), cmp);
        rate[s] = n / t[1 + passes / 2];
        printf("%-17s %.3e pairs/s\n", names[s], rate[s]);
    }
    printf("threads %d, pairs %zu\n", omp_get_max_threads(), n);
    printf("ceiling rows / z-in-3-out (Lambertian): %.2f\n", rate[0] / rate[2]);
    printf("ceiling rows / 3-out (f = 0): %.2f\n", rate[0] / rate[3]);
    (void)sink;
    return 0;
}
