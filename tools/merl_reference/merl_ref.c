/*
 * Throughput harness for the MERL reference lookup, written for brdfkit's benchmark from the
 * published description of the MERL BRDF database's reader (Matusik et al. 2003, "A Data-Driven
 * Reflectance Model"): the table is kept in double precision as three channel blocks, and a
 * lookup takes (theta_in, phi_in, theta_out, phi_out), builds the two direction vectors, the half
 * vector, and the difference vector by two Rodrigues rotations (about the normal by -phi_h,
 * about the binormal by -theta_h), then indexes the table with the square-root theta_h mapping,
 * the linear theta_d mapping and the phi_d mapping folded by reciprocity.
 *
 * usage: merl_ref TABLE.binary LOOKUPS THREADS
 * prints: lookups_per_second, checksum (sum of the looked-up red values), index_checksum (sum
 * of the bin indices of the first 1,000,000 inputs), for comparison with brdfkit's benchmark,
 * which draws the same inputs.
 */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

enum { NTH = 90, NTD = 90, NPD = 180, NBINS = NTH * NTD * NPD };
static const double SCALES[3] = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};
static const double PI_D = 3.14159265358979323846;

typedef struct { double x, y, z; } vec;

static vec unit(vec v) {
    double n = sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    vec r = {v.x / n, v.y / n, v.z / n};
    return r;
}

/* v cos(a) + k (k.v)(1 - cos(a)) + (k x v) sin(a) */
static vec rodrigues(vec v, vec k, double a) {
    double c = cos(a), s = sin(a);
    double kv = (k.x * v.x + k.y * v.y + k.z * v.z) * (1.0 - c);
    vec kx = {k.y * v.z - k.z * v.y, k.z * v.x - k.x * v.z, k.x * v.y - k.y * v.x};
    vec r = {v.x * c + k.x * kv + kx.x * s, v.y * c + k.y * kv + kx.y * s, v.z * c + k.z * kv + kx.z * s};
    return r;
}

static int clamp_index(double t, int n) {
    int i = (int)t;
    if (i < 0) return 0;
    if (i > n - 1) return n - 1;
    return i;
}

static int bin_index(double ti, double pi, double to, double po) {
    vec in = {sin(ti) * cos(pi), sin(ti) * sin(pi), cos(ti)};
    vec out = {sin(to) * cos(po), sin(to) * sin(po), cos(to)};
    vec h = {(in.x + out.x) / 2.0, (in.y + out.y) / 2.0, (in.z + out.z) / 2.0};
    vec n_in = unit(in);
    h = unit(h);
    double th = acos(h.z), ph = atan2(h.y, h.x);
    vec z = {0.0, 0.0, 1.0}, y = {0.0, 1.0, 0.0};
    vec d = rodrigues(rodrigues(n_in, z, -ph), y, -th);
    double td = acos(d.z), pd = atan2(d.y, d.x);
    int ih = 0;
    if (th > 0.0) ih = clamp_index(sqrt(((th / (PI_D / 2.0)) * NTH) * NTH), NTH);
    int id = clamp_index(td / (PI_D * 0.5) * NTD, NTD);
    if (pd < 0.0) pd += PI_D;
    int ip = clamp_index(pd / PI_D * 360 / 2, NPD);
    return (ih * NTD + id) * NPD + ip;
}

static void lookup(const double *t, double ti, double pi, double to, double po, double rgb[3]) {
    int k = bin_index(ti, pi, to, po);
    rgb[0] = t[k] * SCALES[0];
    rgb[1] = t[k + NBINS] * SCALES[1];
    rgb[2] = t[k + 2 * NBINS] * SCALES[2];
}

/* splitmix64, shared with the Rust benchmark */
static uint64_t next(uint64_t *s) {
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}
static double unit_double(uint64_t *s) { return (double)(next(s) >> 11) * (1.0 / 9007199254740992.0); }

/* Input k: two directions uniform on the hemisphere, as angles. */
static void input(uint64_t k, double a[4]) {
    uint64_t s = k * 4;
    double ci = unit_double(&s), pi = 2.0 * PI_D * unit_double(&s);
    double co = unit_double(&s), po = 2.0 * PI_D * unit_double(&s);
    a[0] = acos(ci); a[1] = pi; a[2] = acos(co); a[3] = po;
}

typedef struct { const double *table; const double *angles; size_t n; double sum; } job;

static void *work(void *p) {
    job *j = p;
    double sum = 0.0, rgb[3];
    for (size_t k = 0; k < j->n; k++) {
        const double *a = j->angles + 4 * k;
        lookup(j->table, a[0], a[1], a[2], a[3], rgb);
        sum += rgb[0];
    }
    j->sum = sum;
    return NULL;
}

int main(int argc, char **argv) {
    if (argc != 4) { fprintf(stderr, "usage: %s TABLE.binary LOOKUPS THREADS\n", argv[0]); return 2; }
    FILE *f = fopen(argv[1], "rb");
    if (!f) { fprintf(stderr, "cannot open %s\n", argv[1]); return 2; }
    int dims[3];
    if (fread(dims, 4, 3, f) != 3 || dims[0] != NTH || dims[1] != NTD || dims[2] != NPD) {
        fprintf(stderr, "%s: not a 90 x 90 x 180 table\n", argv[1]); return 2;
    }
    double *table = malloc(sizeof(double) * 3 * NBINS);
    if (!table || fread(table, 8, 3 * NBINS, f) != 3 * NBINS) { fprintf(stderr, "%s: short read\n", argv[1]); return 2; }
    fclose(f);
    size_t n = strtoull(argv[2], NULL, 10);
    int threads = atoi(argv[3]);
    if (threads < 1 || threads > 64 || n < 1) { fprintf(stderr, "bad arguments\n"); return 2; }
    double *angles = malloc(sizeof(double) * 4 * n);
    if (!angles) { fprintf(stderr, "out of memory\n"); return 2; }
    for (size_t k = 0; k < n; k++) input(k, angles + 4 * k);
    long long index_sum = 0;
    for (size_t k = 0; k < 1000000 && k < n; k++) {
        const double *a = angles + 4 * k;
        index_sum += bin_index(a[0], a[1], a[2], a[3]);
    }
    double best = 0.0, checksum = 0.0;
    for (int rep = 0; rep < 5; rep++) {
        pthread_t tid[64];
        job jobs[64];
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        size_t per = (n + threads - 1) / threads;
        for (int t = 0; t < threads; t++) {
            size_t lo = per * t, hi = lo + per > n ? n : lo + per;
            jobs[t].table = table; jobs[t].angles = angles + 4 * lo; jobs[t].n = hi > lo ? hi - lo : 0;
            pthread_create(&tid[t], NULL, work, &jobs[t]);
        }
        checksum = 0.0;
        for (int t = 0; t < threads; t++) { pthread_join(tid[t], NULL); checksum += jobs[t].sum; }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double secs = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
        double rate = n / secs;
        if (rate > best) best = rate;
    }
    printf("lookups_per_second: %.4e\nchecksum: %.10e\nindex_checksum: %lld\nthreads: %d\n", best, checksum, index_sum, threads);
    return 0;
}
