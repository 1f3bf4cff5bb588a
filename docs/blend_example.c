/*
 * Pose blending, the smallest complete use: a walk and a run blended 30/70, an upper-body
 * wave over them through per-joint weights, and a nod as an additive layer
 * (qb_blend_poses, include/qbatch/qbatch_anim.h). The tests compile and run it.
 */
#include <math.h>
#include <stdio.h>

#include "qbatch/qbatch_anim.h"

enum { J = 4 }; /* hips, spine, head, arm */

static qb_const_pose_soa pose_of(const float (*r)[J], const float (*t)[J], const float *s)
{
    return (qb_const_pose_soa){{r[0], r[1], r[2], r[3]}, {t[0], t[1], t[2]}, s};
}

int main(void)
{
    qb_context *ctx;
    if (qb_context_create(NULL, &ctx) != QB_OK) return 1;
    const float c = 0.70710678f;
    static const float id_r[4][J] = {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 1, 1, 1}};
    static const float walk_r[4][J] = {{0, 0, 0, 0}, {0.1f, 0, 0, 0}, {0, 0, 0, 0}, {0.995f, 1, 1, 1}};
    static const float zero_t[3][J] = {{0}}, walk_t[3][J] = {{0}, {1, 0.5f, 0.2f, 0.2f}, {0}};
    static const float run_t[3][J] = {{0}, {0.9f, 0.5f, 0.2f, 0.2f}, {0.1f, 0, 0, 0}}, ones[J] = {1, 1, 1, 1};
    const float run_r[4][J] = {{0, 0, 0, 0}, {0.3f, 0, 0, 0}, {0, 0, 0, 0}, {0.954f, 1, 1, 1}};
    const float wave_r[4][J] = {{0, 0, 0, c}, {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 1, 1, c}};
    const float nod_r[4][J] = {{0, 0, 0.2588f, 0}, {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 1, 0.9659f, 1}};
    static const float upper[J] = {0, 0, 0, 1}; /* the wave moves the arm alone */
    qb_blend_layer layers[3] = {{pose_of(walk_r, walk_t, ones), 0.3f, NULL},
                                {pose_of(run_r, run_t, ones), 0.7f, NULL},
                                {pose_of(wave_r, zero_t, ones), 1.0f, upper}};
    qb_blend_layer additive[1] = {{pose_of(nod_r, zero_t, NULL), 0.5f, NULL}};
    float o[8][J];
    qb_pose_soa out = {{o[0], o[1], o[2], o[3]}, {o[4], o[5], o[6]}, o[7]};
    if (qb_blend_poses(ctx, J, pose_of(id_r, zero_t, ones), layers, 3, additive, 1, 0.1f, out) != QB_OK) {
        fprintf(stderr, "%s\n", qb_context_last_error(ctx));
        return 1;
    }
    for (int j = 0; j < J; j++)
        printf("joint %d: q = (%.4f %.4f %.4f %.4f)  t = (%.3f %.3f %.3f)  s = %.3f\n", j, o[0][j], o[1][j], o[2][j],
               o[3][j], o[4][j], o[5][j], o[6][j], o[7][j]);
    /* hips: 0.3 walk + 0.7 run, a height of 0.3 x 1 + 0.7 x 0.9 = 0.93; every rotation unit */
    int ok = fabsf(o[5][0] - 0.93f) < 1e-5f;
    for (int j = 0; j < J; j++)
        ok &= fabsf(o[0][j] * o[0][j] + o[1][j] * o[1][j] + o[2][j] * o[2][j] + o[3][j] * o[3][j] - 1) < 1e-6f;
    qb_context_destroy(ctx);
    return ok ? 0 : 1;
}
