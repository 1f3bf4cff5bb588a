/*
 * Euler sequences onto the canonical frame of src/simd/euler.h. An intrinsic sequence is the
 * extrinsic one read backwards with its angles reversed (R = R_I(a) R_J(b) R_K(c) is the
 * extrinsic "kji" with angles (c, b, a)). Of the extrinsic axes (i, j, k'), a proper sequence
 * (k' = i) takes k = the third axis; e = eps_ijk picks the kernel instance.
 */
#include "euler_seq.h"

#include "error.h"

static int axis_of(char c, int upper)
{
    const char *axes = upper ? "XYZ" : "xyz";
    for (int a = 0; a < 3; a++)
        if (c == axes[a]) return a;
    return -1;
}

int qb_euler_plan_of(const char *seq, qb_euler_plan *p)
{
    if (!seq || !seq[0] || !seq[1] || !seq[2] || seq[3]) return 0;
    int intrinsic = seq[0] >= 'X' && seq[0] <= 'Z', ax[3];
    for (int n = 0; n < 3; n++)
        if ((ax[n] = axis_of(seq[intrinsic ? 2 - n : n], intrinsic)) < 0) return 0;
    if (ax[0] == ax[1] || ax[1] == ax[2]) return 0;
    int i = ax[0], j = ax[1], proper = ax[2] == i, k = proper ? 3 - i - j : ax[2];
    int neg = (i - j) * (j - k) * (k - i) < 0; /* eps_ijk = -1 */
    p->from = (qb_op)(QB_OP_FROM_EULER + 2 * proper + neg);
    p->to = (qb_op)(QB_OP_TO_EULER + 4 * intrinsic + 2 * proper + neg);
    p->slot[0] = i, p->slot[1] = j, p->slot[2] = k;
    for (int n = 0; n < 3; n++) p->angle[n] = intrinsic ? 2 - n : n;
    return 1;
}

qb_status qb_euler_plan_checked(qb_context *ctx, const char *fn, const char *seq, qb_euler_plan *p)
{
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_%s: ctx is NULL", fn);
    if (!seq) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: seq is NULL", fn);
    if (!qb_euler_plan_of(seq, p))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "qb_%s: seq \"%.16s\" is not an Euler sequence: three of x, y, z (extrinsic) "
                       "or of X, Y, Z (intrinsic), no axis twice in a row", fn, seq);
    return QB_OK;
}
