/* The per-frame loop of a skinned character with qbatch (docs/skinning.md): sample the clip,
 * local to model, palette, skin. Compiled and run by the test suite (tests/meson.build). */
#include <stdio.h>

#include "qbatch/qbatch_anim.h"

int main(void)
{
    qb_context *ctx;
    if (qb_context_create(NULL, &ctx) != QB_OK) return 1;

    /* a two-joint skeleton: the root, and a child 1 m along x that turns 90 degrees about z */
    float times[2] = {0.0f, 1.0f};
    float still[8] = {0, 0, 0, 1, 0, 0, 0, 1}, turn[8] = {0, 0, 0, 1, 0, 0, 0.70710678f, 0.70710678f};
    float root_t[6] = {0}, child_t[6] = {1, 0, 0, 1, 0, 0};
    qb_track_desc tracks[2] = {{2, times, still, root_t, NULL, NULL}, {2, times, turn, child_t, NULL, NULL}};
    qb_clip *clip;
    if (qb_clip_create(ctx, tracks, 2, 0.0f, &clip) != QB_OK) return 1;
    qb_sample_cursor *cursor;
    qb_sample_cursor_create(clip, &cursor);

    const int16_t parents[2] = {-1, 0};
    /* inverse bind pose: the rest pose's model transforms, inverted */
    float ib_x[2] = {0, 0}, ib_y[2] = {0, 0}, ib_z[2] = {0, 0}, ib_w[2] = {1, 1};
    float ib_tx[2] = {0, -1}, ib_ty[2] = {0, 0}, ib_tz[2] = {0, 0};
    qb_const_pose_soa inverse_bind = {{ib_x, ib_y, ib_z, ib_w}, {ib_tx, ib_ty, ib_tz}, NULL};

    float lr[4][2], lt[3][2], mr[4][2], mt[3][2], palette[2 * 12];
    qb_pose_soa local = {{lr[0], lr[1], lr[2], lr[3]}, {lt[0], lt[1], lt[2]}, NULL};
    qb_pose_soa model = {{mr[0], mr[1], mr[2], mr[3]}, {mt[0], mt[1], mt[2]}, NULL};
    qb_const_pose_soa local_in = {{lr[0], lr[1], lr[2], lr[3]}, {lt[0], lt[1], lt[2]}, NULL};
    qb_const_pose_soa model_in = {{mr[0], mr[1], mr[2], mr[3]}, {mt[0], mt[1], mt[2]}, NULL};

    /* one vertex at the tip of the child, 2 m along x, weighted half and half */
    float px[1] = {2}, py[1] = {0}, pz[1] = {0}, ox[1], oy[1], oz[1];
    uint16_t joints[2] = {0, 1};
    float weights[2] = {0.5f, 0.5f};
    qb_skin_desc mesh = {.vertex_count = 1, .influences = 2, .joints = joints, .joint_stride = 4,
                         .weights = weights, .weight_stride = 8, .positions = {px, py, pz, 4},
                         .out_positions = {ox, oy, oz, 4}};

    qb_sample_mode mode = {QB_INTERP_NLERP, QB_WRAP_CLAMP};
    for (int frame = 0; frame <= 60; frame += 30) {
        float t = (float)frame / 60.0f;
        if (qb_sample_clip(ctx, clip, t, mode, cursor, local) != QB_OK ||
            qb_local_to_model(ctx, parents, 2, local_in, model) != QB_OK ||
            qb_palette_matrices(ctx, model_in, inverse_bind, 2, palette) != QB_OK ||
            qb_skin_lbs(ctx, palette, 2, &mesh) != QB_OK) {
            fprintf(stderr, "%s\n", qb_context_last_error(ctx));
            return 1;
        }
        printf("t = %.2f s: vertex at (%.3f, %.3f, %.3f)\n", t, ox[0], oy[0], oz[0]);
    }
    qb_sample_cursor_destroy(cursor);
    qb_clip_destroy(clip);
    qb_context_destroy(ctx);
    return 0;
}
