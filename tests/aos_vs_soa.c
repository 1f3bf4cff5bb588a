/*
 * The AoS entry points against what a user would otherwise do: convert the interleaved
 * arrays to SoA (a plain loop, which gcc vectorises), call the SoA function, convert back.
 * Prints ns per element, best of 25 runs, for slerp and rotate at n = 16384 (L2) and
 * n = 1,000,000, on the backend QBATCH_BACKEND selects (default: the best); and the strided
 * forms on the same packed arrays (slerp) and on padded vec4 points (rotate). Not a test.
 */
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include <time.h>

#include "qbatch/qbatch.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static float *buf(size_t n) { return qb_aligned_alloc(n * sizeof(float)); }

int main(void)
{
    qb_context *c;
    if (qb_context_create(NULL, &c) != QB_OK) return 1;
    static const size_t sizes[] = {16384, 1000000};
    printf("backend %s\n", qb_backend_name(qb_context_backend(c)));
    for (int si = 0; si < 2; si++) {
        size_t n = sizes[si];
        float *q0 = buf(4 * n), *q1 = buf(4 * n), *t = buf(n), *out = buf(4 * n), *p = buf(3 * n), *po = buf(3 * n);
        float *p4 = buf(4 * n), *po4 = buf(4 * n);
        float *s[16];
        for (int k = 0; k < 16; k++) s[k] = buf(n);
        srand(1);
        for (size_t i = 0; i < 4 * n; i++) q0[i] = (float)rand() / (float)RAND_MAX - 0.5f, q1[i] = (float)rand() / (float)RAND_MAX - 0.5f;
        for (size_t i = 0; i < n; i++) {
            for (int k = 0; k < 2; k++) {
                float *q = k ? q1 : q0, m = 0;
                for (int j = 0; j < 4; j++) m += q[4 * i + j] * q[4 * i + j];
                for (int j = 0; j < 4; j++) q[4 * i + j] /= sqrtf(m);
            }
            t[i] = (float)rand() / (float)RAND_MAX;
            for (int j = 0; j < 3; j++) p[3 * i + j] = p4[4 * i + j] = (float)rand() / (float)RAND_MAX;
            p4[4 * i + 3] = 1.0f;
        }
        double best[6] = {1e9, 1e9, 1e9, 1e9, 1e9, 1e9};
        for (int r = 0; r < 25; r++) {
            double t0 = now();
            qb_slerp_aos(c, q0, q1, t, out, n);
            double t1 = now();
            for (size_t i = 0; i < n; i++)
                for (int j = 0; j < 4; j++) s[j][i] = q0[4 * i + j], s[4 + j][i] = q1[4 * i + j];
            qb_slerp(c, (qb_const_quat_soa){s[0], s[1], s[2], s[3]}, (qb_const_quat_soa){s[4], s[5], s[6], s[7]}, t,
                     (qb_quat_soa){s[8], s[9], s[10], s[11]}, n);
            for (size_t i = 0; i < n; i++)
                for (int j = 0; j < 4; j++) out[4 * i + j] = s[8 + j][i];
            double t2 = now();
            qb_rotate_aos(c, q0, p, po, n);
            double t3 = now();
            for (size_t i = 0; i < n; i++) {
                for (int j = 0; j < 4; j++) s[j][i] = q0[4 * i + j];
                for (int j = 0; j < 3; j++) s[4 + j][i] = p[3 * i + j];
            }
            qb_rotate(c, (qb_const_quat_soa){s[0], s[1], s[2], s[3]}, (qb_const_vec3_soa){s[4], s[5], s[6]},
                      (qb_vec3_soa){s[8], s[9], s[10]}, n);
            for (size_t i = 0; i < n; i++)
                for (int j = 0; j < 3; j++) po[3 * i + j] = s[8 + j][i];
            double t4 = now();
            qb_slerp_strided(c, (qb_strided){q0, 0}, (qb_strided){q1, 0}, (qb_strided){t, 0}, (qb_strided_out){out, 0}, n);
            double t5 = now();
            qb_rotate_strided(c, (qb_strided){q0, 0}, (qb_strided){p4, 16}, (qb_strided_out){po4, 16}, n);
            double t6 = now(), d[6] = {t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5};
            for (int k = 0; k < 6; k++)
                if (d[k] < best[k]) best[k] = d[k];
        }
        printf("n = %7zu  slerp_aos %.3f ns/elem, convert + slerp + convert %.3f | rotate_aos %.3f, "
               "convert + rotate + convert %.3f\n", n, best[0] / n * 1e9, best[1] / n * 1e9,
               best[2] / n * 1e9, best[3] / n * 1e9);
        printf("            slerp_strided %.3f | rotate_strided (vec4 points) %.3f\n", best[4] / n * 1e9,
               best[5] / n * 1e9);
        qb_aligned_free(q0), qb_aligned_free(q1), qb_aligned_free(t), qb_aligned_free(out);
        qb_aligned_free(p), qb_aligned_free(po), qb_aligned_free(p4), qb_aligned_free(po4);
        for (int k = 0; k < 16; k++) qb_aligned_free(s[k]);
    }
    qb_context_destroy(c);
    return 0;
}
