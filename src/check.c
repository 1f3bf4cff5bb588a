/*
 * The core's input checks (qb_options.check_inputs), driven by src/ops.h's table: every
 * element is validated before anything is written, and the first bad one is reported by
 * index, argument and reason. (The argument checks are inline, in check.h.)
 */
#include <math.h>
#include <stdio.h>

#include "check.h"

/* The floats of element i of group g, gathered from its streams. */
static int gather(const qb_op_desc *d, const qb_streams *s, int first, int count, size_t i,
                  float *v)
{
    int k = 0;
    for (int j = first; j < first + count; j++)
        for (int c = 0; c < d->in_stride[j]; c++) v[k++] = s->in[j][i * d->in_stride[j] + c];
    return k;
}

static int finite_all(const float *v, int k)
{
    for (int j = 0; j < k; j++)
        if (!isfinite(v[j])) return 0;
    return 1;
}

const char *qb_check_element(qb_in_kind kind, const float *v, int k, float tol, double *val)
{
    if (!finite_all(v, k)) return "is not finite";
    double n2 = 0;
    for (int j = 0; j < k && j < 4; j++) n2 += (double)v[j] * v[j];
    *val = sqrt(n2);
    switch (kind) {
    case QB_IN_QUAT:
        return fabs(*val - 1.0) > tol ? "is not a unit quaternion" : NULL;
    case QB_IN_QUAT_ANY:
        return n2 == 0 ? "is a zero quaternion" : NULL;
    case QB_IN_AXIS:
        return n2 == 0 ? "is a zero axis" : NULL;
    case QB_IN_MAT3: {
        /* columns unit, pairwise orthogonal, and a right-handed frame */
        double worst = 0;
        for (int a = 0; a < 3; a++)
            for (int b = a; b < 3; b++) {
                double dot = 0;
                for (int r = 0; r < 3; r++) dot += (double)v[3 * r + a] * v[3 * r + b];
                double e = fabs(dot - (a == b));
                if (e > worst) worst = e;
            }
        double det = v[0] * ((double)v[4] * v[8] - (double)v[5] * v[7]) -
                     v[1] * ((double)v[3] * v[8] - (double)v[5] * v[6]) +
                     v[2] * ((double)v[3] * v[7] - (double)v[4] * v[6]);
        *val = worst;
        if (worst > 2 * tol) return "is not orthonormal";
        *val = det;
        return det < 0 ? "is a reflection (det < 0), not a rotation" : NULL;
    }
    default:
        return NULL;
    }
}

qb_status qb_check_inputs(qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    const qb_op_desc *d = &qb_op_descs[op];
    int counts[4];
    for (int g = 0; g < d->n_groups; g++) {
        qb_in_kind k = d->groups[g];
        int soa = d->in_stride[0] == 1;
        counts[g] = k == QB_IN_SCALAR ? 1 : !soa ? 1 : k == QB_IN_MAT3 ? 9 : (k == QB_IN_QUAT || k == QB_IN_QUAT_ANY) ? 4 : 3;
    }
    for (size_t i = 0; i < n; i++) {
        int first = 0;
        for (int g = 0; g < d->n_groups; g++) {
            float v[9];
            double val = 0;
            int k = gather(d, s, first, counts[g], i, v);
            const char *why = qb_check_element(d->groups[g], v, k, ctx->unit_tolerance, &val);
            if (why) {
                char vals[160];
                int len = 0;
                for (int j = 0; j < k && len < (int)sizeof vals - 20; j++)
                    len += snprintf(vals + len, sizeof vals - (size_t)len, "%s%.9g", j ? ", " : "",
                                    (double)v[j]);
                return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                               "qb_%s: element %zu of %s %s: (%s), measure %.9g, tolerance %g; "
                               "nothing was written", d->name, i, d->group_names[g], why, vals, val,
                               (double)ctx->unit_tolerance);
            }
            first += counts[g];
        }
    }
    return QB_OK;
}
