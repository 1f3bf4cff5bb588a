/* The README's example: slerp a batch of keyframe pairs, then rotate points by the result. */
#include <qbatch/qbatch.h>
#include <stdio.h>

int main(void)
{
    enum { N = 4 };
    /* SoA: one array per component; q0 = identity, q1 = 90 degrees about z */
    float x0[N] = {0}, y0[N] = {0}, z0[N] = {0}, w0[N] = {1, 1, 1, 1};
    float x1[N] = {0}, y1[N] = {0}, z1[N], w1[N];
    float t[N] = {0.0f, 0.25f, 0.5f, 1.0f};
    for (int i = 0; i < N; i++) z1[i] = w1[i] = 0.70710678f;
    float qx[N], qy[N], qz[N], qw[N];
    float px[N] = {1, 1, 1, 1}, py[N] = {0}, pz[N] = {0}, rx[N], ry[N], rz[N];

    qb_options opts = {.backend = QB_BACKEND_AUTO, .accuracy = QB_ACCURACY_HIGH,
                       .threads = 1, .check_inputs = 1};
    qb_context *ctx;
    if (qb_context_create(&opts, &ctx) != QB_OK) {
        fprintf(stderr, "qbatch: %s\n", qb_last_error_global());
        return 1;
    }
    qb_status st = qb_slerp(ctx, (qb_const_quat_soa){x0, y0, z0, w0},
                            (qb_const_quat_soa){x1, y1, z1, w1}, t,
                            (qb_quat_soa){qx, qy, qz, qw}, N);
    if (st == QB_OK)
        st = qb_rotate(ctx, (qb_const_quat_soa){qx, qy, qz, qw}, (qb_const_vec3_soa){px, py, pz},
                       (qb_vec3_soa){rx, ry, rz}, N);
    if (st != QB_OK) {
        fprintf(stderr, "qbatch: %s: %s\n", qb_status_string(st), qb_context_last_error(ctx));
        qb_context_destroy(ctx);
        return 1;
    }
    printf("backend %s\n", qb_backend_name(qb_context_backend(ctx)));
    for (int i = 0; i < N; i++) /* (1, 0, 0) turned by t * 90 degrees about z */
        printf("t = %.2f: (%.6f, %.6f, %.6f)\n", t[i], rx[i], ry[i], rz[i]);
    qb_context_destroy(ctx);
    return 0;
}
