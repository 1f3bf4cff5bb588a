/*
 * Skinning palettes (qb_palette_matrices, qb_palette_dual_quats): the dual quaternions'
 * refusal of scale. Their values are checked through the tube rig of tests/test_skin.c.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

/* dual quaternion palette refuses scale, naming the joint */
static void test_palette_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float z[8] = {0, 0, 0, 0, 0, 0, 0, 0}, one[2] = {1, 1};
    float sc[1] = {2};
    qb_const_pose_soa mp1 = {{z, z, z, one}, {z, z, z}, sc}, ib = {{z, z, z, one}, {z, z, z}, NULL};
    float dqo[8];
    expect(ctx, qb_palette_dual_quats(ctx, mp1, ib, 1, dqo), QB_ERR_INVALID_INPUT, "joint 0: composed scale");
    qb_context_destroy(ctx);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_palette_validation)};
    return qbt_run_cases("palette", NULL, 0, plain, 1, argc, argv);
}
