/*
 * Times qb_slerp on n = 100000 (AUTO backend, one thread): the best of `repeats` calls, in
 * seconds, on stdout. tests/subproject_test.sh builds it twice, against this build's library
 * and against qbatch as a subproject of a debug parent build, and compares the two.
 *
 *   slerp_time [repeats]
 */
#include <qbatch/qbatch.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    enum { N = 100000 };
    int repeats = argc > 1 ? atoi(argv[1]) : 20;
    if (repeats < 1) repeats = 1;
    float *buf = malloc(sizeof(float) * N * 13);
    if (!buf) return 1;
    float *a[4], *b[4], *o[4], *t = buf + 12 * (size_t)N;
    for (int c = 0; c < 4; c++) {
        a[c] = buf + (size_t)c * N;
        b[c] = buf + (size_t)(4 + c) * N;
        o[c] = buf + (size_t)(8 + c) * N;
    }
    unsigned s = 12345;
    for (size_t i = 0; i < N; i++) {
        float q[8], na = 0, nb = 0;
        for (int c = 0; c < 8; c++) {
            s = s * 1103515245u + 12345u;
            q[c] = (float)((s >> 8) & 0xffff) / 32768.0f - 1.0f;
        }
        for (int c = 0; c < 4; c++) na += q[c] * q[c], nb += q[4 + c] * q[4 + c];
        na = sqrtf(na) + 1e-6f, nb = sqrtf(nb) + 1e-6f;
        for (int c = 0; c < 4; c++) a[c][i] = q[c] / na, b[c][i] = q[4 + c] / nb;
        t[i] = (float)i / N;
    }
    qb_context *ctx;
    if (qb_context_create(NULL, &ctx) != QB_OK) {
        fprintf(stderr, "slerp_time: %s\n", qb_last_error_global());
        return 1;
    }
    qb_const_quat_soa q0 = {a[0], a[1], a[2], a[3]}, q1 = {b[0], b[1], b[2], b[3]};
    qb_quat_soa out = {o[0], o[1], o[2], o[3]};
    double best = 1e30;
    for (int r = 0; r < repeats + 1; r++) { /* the first call warms up */
        double t0 = now();
        if (qb_slerp(ctx, q0, q1, t, out, N) != QB_OK) {
            fprintf(stderr, "slerp_time: %s\n", qb_context_last_error(ctx));
            return 1;
        }
        double dt = now() - t0;
        if (r && dt < best) best = dt;
    }
    printf("%.9f %s\n", best, qb_backend_name(qb_context_backend(ctx)));
    qb_context_destroy(ctx);
    free(buf);
    return 0;
}
