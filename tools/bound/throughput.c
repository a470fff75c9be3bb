/* Throughput of single instructions on 512-bit registers, one core: sixteen independent chains
 * of each (so that latency does not bound them), in ns and in cycles of a clock estimated from a
 * chain of dependent integer additions (one a cycle).
 *
 *   gcc -O2 -mavx512f tools/bound/throughput.c -o /tmp/throughput && /tmp/throughput */
#include <immintrin.h>
#include <stdio.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

#define N 200000000L
#define K 16
#define RUN(name, expr)                                                                                     \
    {                                                                                                       \
        __m512 a[K];                                                                                        \
        for (int i = 0; i < K; i++) a[i] = _mm512_set1_ps(1.0f + i * 0.01f);                              \
        double t0 = now();                                                                                  \
        for (long n = 0; n < N / K; n++) {                                                                  \
            _Pragma("GCC unroll 16") for (int i = 0; i < K; i++) a[i] = expr;                               \
        }                                                                                                   \
        double ns = (now() - t0) / N * 1e9;                                                                 \
        float s = 0;                                                                                        \
        for (int i = 0; i < K; i++) s += a[i][0];                                                           \
        printf("%-9s %.3f ns  %.2f cycles  (%g)\n", name, ns, ns * ghz, s);                                 \
    }

int main(void) {
    long x = 0;
    double t0 = now();
    for (long n = 0; n < 1000000000L; n++) __asm__ volatile("add $1, %0" : "+r"(x));
    double ghz = 1.0 / (now() - t0);
    printf("clock about %.2f GHz\n", ghz);
    __m512 b = _mm512_set1_ps(1.0000001f), c = _mm512_set1_ps(-0.0000001f);
    RUN("vfmadd", _mm512_fmadd_ps(a[i], b, c));
    RUN("vmulps", _mm512_mul_ps(a[i], b));
    RUN("vaddps", _mm512_add_ps(a[i], c));
    RUN("vdivps", _mm512_div_ps(b, a[i]));
    RUN("vsqrtps", _mm512_sqrt_ps(a[i]));
    RUN("vrsqrt14", _mm512_rsqrt14_ps(a[i]));
    return 0;
}
