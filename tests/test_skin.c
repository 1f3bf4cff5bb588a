/*
 * Skinning (qb_skin_lbs, qb_skin_dqs) on every backend: against a long-double oracle for 1..8
 * influences, SoA and interleaved vertices, with and without normals, tails, batches beyond
 * the caches, threads, guard pages, a tight interleaved vertex, the bent two-bone tube through
 * the whole per-frame pipeline, and the per-vertex checks.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

#define SK_JOINTS 50

typedef struct {
    float pos[3], pad0, nrm[3];
    uint16_t j[8];
    float w[8];
} aos_vertex; /* an engine-like interleaved vertex: 68 bytes, attributes at odd offsets */

typedef struct {
    size_t n;
    int k;
    float *px, *py, *pz, *nx, *ny, *nz; /* SoA */
    uint16_t *jx;
    float *wt;
    aos_vertex *aos;
    float *pn; /* ozz's interleaving: 24-byte position + normal vertices, joints and weights apart */
} skin_data;

static void make_skin(uint64_t *s, skin_data *d, size_t n, int k)
{
    d->n = n, d->k = k;
    float *f = calloc(6 * (n + 8), sizeof(float));
    d->px = f + 1, d->py = f + (n + 8) + 2, d->pz = f + 2 * (n + 8) + 3; /* misaligned */
    d->nx = f + 3 * (n + 8), d->ny = f + 4 * (n + 8) + 1, d->nz = f + 5 * (n + 8) + 1;
    d->jx = calloc(n * (size_t)k + 1, sizeof(uint16_t));
    d->wt = calloc(n * (size_t)k + 1, sizeof(float));
    d->aos = calloc(n + 1, sizeof(aos_vertex));
    d->pn = calloc(6 * (n + 1), sizeof(float));
    for (size_t v = 0; v < n; v++) {
        double sum = 0, w[8];
        for (int i = 0; i < k; i++) w[i] = urand(s, 0.01, 1), sum += w[i];
        for (int i = 0; i < k; i++) {
            d->jx[v * (size_t)k + (size_t)i] = (uint16_t)(qbt_next(s) % SK_JOINTS);
            d->wt[v * (size_t)k + (size_t)i] = (float)(w[i] / sum);
        }
        double nv[3] = {urand(s, -1, 1), urand(s, -1, 1), urand(s, -1, 1)};
        double nn = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
        d->px[v] = (float)urand(s, -2, 2), d->py[v] = (float)urand(s, -2, 2), d->pz[v] = (float)urand(s, -2, 2);
        d->nx[v] = (float)(nv[0] / nn), d->ny[v] = (float)(nv[1] / nn), d->nz[v] = (float)(nv[2] / nn);
        aos_vertex *a = &d->aos[v];
        a->pos[0] = d->px[v], a->pos[1] = d->py[v], a->pos[2] = d->pz[v];
        const float pv[6] = {d->px[v], d->py[v], d->pz[v], d->nx[v], d->ny[v], d->nz[v]};
        memcpy(d->pn + 6 * v, pv, sizeof pv);
        a->nrm[0] = d->nx[v], a->nrm[1] = d->ny[v], a->nrm[2] = d->nz[v];
        for (int i = 0; i < k; i++) a->j[i] = d->jx[v * (size_t)k + (size_t)i], a->w[i] = d->wt[v * (size_t)k + (size_t)i];
    }
}

static void free_skin(skin_data *d)
{
    free(d->px - 1), free(d->jx), free(d->wt), free(d->aos), free(d->pn);
}

/* desc for vertices [from, from + n) of d: aos 0 SoA, 1 the interleaved vertex, 2 24-byte
 * position + normal vertices (joints and weights in their own streams), 3 the interleaved
 * vertex in, 28-byte vertices out (position, normal, 4 bytes the kernels leave alone); outputs
 * in o (6 SoA arrays; for aos 2 and 3, 24- or 28-byte vertices from o[0]) or oa */
static qb_skin_desc skin_desc(const skin_data *d, size_t from, size_t n, int aos, int normals,
                              float *const *o, aos_vertex *oa)
{
    qb_skin_desc s = {.vertex_count = n, .influences = d->k};
    if (aos == 2) {
        const float *a = d->pn + 6 * from;
        s.joints = d->jx + from * (size_t)d->k, s.joint_stride = 2 * (size_t)d->k;
        s.weights = d->wt + from * (size_t)d->k, s.weight_stride = 4 * (size_t)d->k;
        s.positions = (qb_attr3){a, a + 1, a + 2, 24};
        if (normals) s.normals = (qb_attr3){a + 3, a + 4, a + 5, 24};
        s.out_positions = (qb_attr3_out){o[0], o[0] + 1, o[0] + 2, 24};
        s.out_normals = (qb_attr3_out){o[0] + 3, o[0] + 4, o[0] + 5, 24};
    } else if (aos) {
        const aos_vertex *a = d->aos + from;
        s.joints = a->j, s.joint_stride = sizeof *a, s.weights = a->w, s.weight_stride = sizeof *a;
        s.positions = (qb_attr3){&a->pos[0], &a->pos[1], &a->pos[2], sizeof *a};
        if (normals) s.normals = (qb_attr3){&a->nrm[0], &a->nrm[1], &a->nrm[2], sizeof *a};
        s.out_positions = (qb_attr3_out){&oa->pos[0], &oa->pos[1], &oa->pos[2], sizeof *oa};
        s.out_normals = (qb_attr3_out){&oa->nrm[0], &oa->nrm[1], &oa->nrm[2], sizeof *oa};
        if (aos == 3) {
            s.out_positions = (qb_attr3_out){o[0], o[0] + 1, o[0] + 2, 28};
            s.out_normals = (qb_attr3_out){o[0] + 3, o[0] + 4, o[0] + 5, 28};
        }
    } else {
        s.joints = d->jx + from * (size_t)d->k, s.joint_stride = 2 * (size_t)d->k;
        s.weights = d->wt + from * (size_t)d->k, s.weight_stride = 4 * (size_t)d->k;
        s.positions = (qb_attr3){d->px + from, d->py + from, d->pz + from, 4};
        if (normals) s.normals = (qb_attr3){d->nx + from, d->ny + from, d->nz + from, 4};
        s.out_positions = (qb_attr3_out){o[0], o[1], o[2], 4};
        s.out_normals = (qb_attr3_out){o[3], o[4], o[5], 4};
    }
    return s;
}

static void random_palettes(uint64_t *s, float *mat, float *dq)
{
    for (int j = 0; j < SK_JOINTS; j++) {
        double q[4], t[3] = {urand(s, -1, 1), urand(s, -1, 1), urand(s, -1, 1)};
        qbt_random_quat(s, q);
        double x = q[0], y = q[1], z = q[2], w = q[3], sc = urand(s, 0.9, 1.1);
        double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
        for (int r = 0; r < 3; r++) {
            for (int c = 0; c < 3; c++) mat[12 * j + 4 * r + c] = (float)(sc * R[3 * r + c]);
            mat[12 * j + 4 * r + 3] = (float)t[r];
        }
        for (int e = 0; e < 4; e++) dq[8 * j + e] = (float)q[e];
        dq[8 * j + 4] = (float)(0.5 * (w * t[0] + t[1] * z - t[2] * y));
        dq[8 * j + 5] = (float)(0.5 * (w * t[1] + t[2] * x - t[0] * z));
        dq[8 * j + 6] = (float)(0.5 * (w * t[2] + t[0] * y - t[1] * x));
        dq[8 * j + 7] = (float)(-0.5 * (t[0] * x + t[1] * y + t[2] * z));
    }
}

/* the skinning tests' start: the backend of the test's state (skipped where the machine
 * lacks it), a HIGH context on it, and random palettes from seed s */
static qb_context *skin_setup(void **state, uint64_t *s, float *mat, float *dq)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 0);
    random_palettes(s, mat, dq);
    return ctx;
}

/* long-double skinning of one vertex: out[0..2] position, out[3..5] normal */
static void oracle_skin(int dqs, const float *pal, const uint16_t *jx, const float *w, int k, const float *p,
                        const float *nrm, long double *out)
{
    if (!dqs) {
        long double M[12] = {0};
        for (int i = 0; i < k; i++)
            for (int e = 0; e < 12; e++) M[e] += (long double)w[i] * pal[12 * jx[i] + e];
        for (int r = 0; r < 3; r++) {
            out[r] = M[4 * r] * p[0] + M[4 * r + 1] * p[1] + M[4 * r + 2] * p[2] + M[4 * r + 3];
            out[3 + r] = M[4 * r] * nrm[0] + M[4 * r + 1] * nrm[1] + M[4 * r + 2] * nrm[2];
        }
        return;
    }
    int best = 0;
    for (int i = 1; i < k; i++)
        if (w[i] > w[best]) best = i;
    const float *B = pal + 8 * jx[best];
    long double b[8] = {0};
    for (int i = 0; i < k; i++) {
        const float *D = pal + 8 * jx[i];
        long double d = (long double)D[0] * B[0] + (long double)D[1] * B[1] + (long double)D[2] * B[2] + (long double)D[3] * B[3];
        for (int e = 0; e < 8; e++) b[e] += (d < 0 ? -1 : 1) * (long double)w[i] * D[e];
    }
    long double n = sqrtl(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
    for (int e = 0; e < 8; e++) b[e] /= n;
    long double x = b[0], y = b[1], z = b[2], ww = b[3];
    long double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - ww * z), 2 * (x * z + ww * y),
                        2 * (x * y + ww * z), 1 - 2 * (x * x + z * z), 2 * (y * z - ww * x),
                        2 * (x * z - ww * y), 2 * (y * z + ww * x), 1 - 2 * (x * x + y * y)};
    /* t = 2 d r̄ (vector part) */
    long double t[3] = {2 * (ww * b[4] - b[7] * x + (y * b[6] - z * b[5])),
                        2 * (ww * b[5] - b[7] * y + (z * b[4] - x * b[6])),
                        2 * (ww * b[6] - b[7] * z + (x * b[5] - y * b[4]))};
    for (int r = 0; r < 3; r++) {
        out[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2] + t[r];
        out[3 + r] = R[3 * r] * nrm[0] + R[3 * r + 1] * nrm[1] + R[3 * r + 2] * nrm[2];
    }
}

static void read_out(int aos, float *const *o, const aos_vertex *oa, size_t v, float *g)
{
    if (aos >= 2) {
        for (int c = 0; c < 6; c++) g[c] = o[0][(aos == 2 ? 6 : 7) * v + (size_t)c];
    } else if (aos) {
        for (int c = 0; c < 3; c++) g[c] = oa[v].pos[c], g[3 + c] = oa[v].nrm[c];
    } else {
        for (int c = 0; c < 6; c++) g[c] = o[c][v];
    }
}

static void test_skin(void **state)
{
    uint64_t s = 4242;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    const size_t N = 900; /* >= 16 x joints: the padded-palette path of qb_skin_lbs */
    float *obuf = calloc(7 * (N + 8), sizeof(float)), *tbuf = calloc(7 * (N + 8), sizeof(float));
    float *o[6], *to[6];
    for (int c = 0; c < 6; c++) o[c] = obuf + (size_t)c * (N + 8), to[c] = tbuf + (size_t)c * (N + 8) + 1;
    aos_vertex *oa = calloc(N + 1, sizeof *oa), *ta = calloc(N + 1, sizeof *ta);
    for (int k = 1; k <= 8; k++) {
        skin_data d;
        make_skin(&s, &d, N, k);
        for (int dqs = 0; dqs < 2; dqs++)
            for (int aos = 0; aos < 4; aos++)
                for (int normals = 0; normals < 2; normals++) {
                    const float *pal = dqs ? dq : mat;
                    qb_skin_desc sd = skin_desc(&d, 0, N, aos, normals, o, oa);
                    qb_status st = dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd);
                    if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
                    for (size_t v = 0; v < N; v++) {
                        long double ref[6];
                        float g[6], p[3] = {d.px[v], d.py[v], d.pz[v]}, nr[3] = {d.nx[v], d.ny[v], d.nz[v]};
                        oracle_skin(dqs, pal, d.jx + v * (size_t)k, d.wt + v * (size_t)k, k, p, nr, ref);
                        read_out(aos, o, oa, v, g);
                        for (int c = 0; c < (normals ? 6 : 3); c++)
                            if (!(fabsl(g[c] - ref[c]) <= 3e-6L * (1 + fabsl(ref[c]))))
                                fail_msg("%s k=%d %s%s vertex %zu comp %d: %.9g vs %.9Lg", dqs ? "dqs" : "lbs", k,
                                         aos == 3 ? "aos>pn28" : aos == 2 ? "pn24" : aos ? "aos" : "soa",
                                         normals ? "+normals" : "", v, c,
                                         (double)g[c], ref[c]);
                    }
                    /* tails at a shifted position are bit-identical to the big batch */
                    for (size_t n = 0; n <= 35; n++) {
                        size_t from = 3 + n;
                        qb_skin_desc td = skin_desc(&d, from, n, aos, normals, to, ta);
                        if (aos == 1) memset(ta, 0xA5, (N + 1) * sizeof *ta);
                        if (aos >= 2) memset(to[0], 0xA5, 7 * (N + 1) * sizeof(float));
                        st = dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &td) : qb_skin_lbs(ctx, pal, SK_JOINTS, &td);
                        assert_int_equal(st, QB_OK);
                        /* interleaved outputs: only each vertex's position (and normal) written,
                         * the rest of the vertex and the vertices past n as they were */
                        for (size_t v = 0, vb = aos == 2 ? 24 : 28; aos >= 2 && v <= n; v++) /* 24-, 28-byte likewise */
                            for (size_t byte = 0; byte < vb; byte++)
                                if (!(v < n && (byte < 12 || (normals && byte < 24))) &&
                                    ((const unsigned char *)(to[0]) + vb * v)[byte] != 0xA5)
                                    fail_msg("%s k=%d tail n=%zu: %zu-byte vertex %zu byte %zu written",
                                             dqs ? "dqs" : "lbs", k, n, vb, v, byte);
                        for (size_t v = 0; aos == 1 && v <= n; v++) {
                            const unsigned char *b = (const unsigned char *)&ta[v];
                            for (size_t byte = 0; byte < sizeof *ta; byte++) {
                                const size_t pos = offsetof(aos_vertex, pos), nrm = offsetof(aos_vertex, nrm);
                                int written = v < n && ((byte >= pos && byte < pos + 12) ||
                                                        (normals && byte >= nrm && byte < nrm + 12));
                                if (!written && b[byte] != 0xA5)
                                    fail_msg("%s k=%d tail n=%zu: vertex %zu byte %zu written", dqs ? "dqs" : "lbs", k,
                                             n, v, byte);
                            }
                        }
                        for (size_t v = 0; v < n; v++) {
                            float g1[6], g2[6];
                            read_out(aos, o, oa, from + v, g1);
                            read_out(aos, to, ta, v, g2);
                            if (!same_bits(g1, g2, normals ? 6 : 3))
                                fail_msg("%s k=%d tail n=%zu vertex %zu differs", dqs ? "dqs" : "lbs", k, n, v);
                        }
                    }
                }
        free_skin(&d);
    }
    free(obuf), free(tbuf), free(oa), free(ta);
    qb_context_destroy(ctx);
}

/* two threads (and all cores) give the same bits as one, for skinning and crowds */
static void test_threads(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_options p1 = {.backend = b}, p2 = {.backend = b, .threads = 2}, pa = {.backend = b, .threads = QB_THREADS_ALL};
    qb_context *c1, *c2, *ca;
    assert_int_equal(qb_context_create(&p1, &c1), QB_OK);
    assert_int_equal(qb_context_create(&p2, &c2), QB_OK);
    assert_int_equal(qb_context_create(&pa, &ca), QB_OK);
    uint64_t s = 11;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    random_palettes(&s, mat, dq);
    const size_t N = 20011;
    skin_data d;
    make_skin(&s, &d, N, 4);
    float *ob1 = calloc(6 * (N + 8), sizeof(float)), *ob2 = calloc(6 * (N + 8), sizeof(float));
    float *o1[6], *o2[6];
    for (int c = 0; c < 6; c++) o1[c] = ob1 + (size_t)c * (N + 8), o2[c] = ob2 + (size_t)c * (N + 8);
    for (int dqs = 0; dqs < 2; dqs++) {
        qb_skin_desc s1 = skin_desc(&d, 0, N, 0, 1, o1, NULL), s2 = skin_desc(&d, 0, N, 0, 1, o2, NULL);
        assert_int_equal(dqs ? qb_skin_dqs(c1, dq, SK_JOINTS, &s1) : qb_skin_lbs(c1, mat, SK_JOINTS, &s1), QB_OK);
        for (int t = 0; t < 2; t++) {
            qb_context *c = t ? ca : c2;
            assert_int_equal(dqs ? qb_skin_dqs(c, dq, SK_JOINTS, &s2) : qb_skin_lbs(c, mat, SK_JOINTS, &s2), QB_OK);
            for (int k = 0; k < 6; k++)
                if (!same_bits(o1[k], o2[k], N)) fail_msg("%s: threads change the result", dqs ? "dqs" : "lbs");
        }
    }
    free(ob1), free(ob2);
    free_skin(&d);
    /* crowd local-to-model */
    const size_t J = 30, I = 1000;
    int16_t par[30];
    random_skeleton(&s, par, J);
    pose_buf l = pose_alloc(J * I, 0), m1 = pose_alloc(J * I, 0), m2 = pose_alloc(J * I, 0);
    random_pose(&s, &l, J * I);
    assert_int_equal(qb_local_to_model_batch(c1, par, J, I, pose_in(&l, 1), pose_out(&m1)), QB_OK);
    assert_int_equal(qb_local_to_model_batch(ca, par, J, I, pose_in(&l, 1), pose_out(&m2)), QB_OK);
    assert_true(same_bits(m1.block, m2.block, 8 * (J * I + 32)));
    free(l.block), free(m1.block), free(m2.block);
    qb_context_destroy(c1), qb_context_destroy(c2), qb_context_destroy(ca);
}

/* ---- the bent two-bone tube, through the whole per-frame pipeline ----------------------- */

/*
 * Bone 0 runs from the origin along +x, bone 1 from (L, 0, 0) along +x; the clip bends bone 1
 * by theta about z at its root. A ring of the tube at x with radius r, p = (x, r cos f, r sin f):
 *   x < L, all bone 0:   unchanged;
 *   x > L, all bone 1:   rotated by theta about the z axis through (L, 0, 0):
 *                        (L + (x - L) cos th - r cos f sin th, (x - L) sin th + r cos f cos th, r sin f);
 *   x = L, 50/50:        LBS, the average of the two: (L - r cos f sin th / 2, r cos f (1 + cos th) / 2, r sin f);
 *                        DQS, the rotation by theta / 2 about the same axis:
 *                        (L - r cos f sin(th/2), r cos f cos(th/2), r sin f).
 */
static void test_tube(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    const float L = 2.0f, r = 0.3f;
    const double th = 1.2; /* bent at t = 1 */
    float times[2] = {0, 1};
    float rot0[8] = {0, 0, 0, 1, 0, 0, 0, 1};
    float rot1[8] = {0, 0, 0, 1, 0, 0, (float)sin(th / 2), (float)cos(th / 2)};
    float tr0[6] = {0}, tr1[6] = {L, 0, 0, L, 0, 0};
    qb_track_desc tracks[2] = {{2, times, rot0, tr0, NULL, NULL}, {2, times, rot1, tr1, NULL, NULL}};
    qb_clip *clip;
    assert_int_equal(qb_clip_create(ctx, tracks, 2, 0, &clip), QB_OK);
    pose_buf local = pose_alloc(2, 0), model = pose_alloc(2, 0), bind = pose_alloc(2, 0);
    qb_pose_soa lo = pose_out(&local);
    lo.scale = NULL;
    assert_int_equal(qb_sample_clip(ctx, clip, 1.0f, (qb_sample_mode){QB_INTERP_SLERP, QB_WRAP_CLAMP}, NULL, lo), QB_OK);
    int16_t par[2] = {-1, 0};
    qb_pose_soa mo = pose_out(&model);
    mo.scale = NULL;
    assert_int_equal(qb_local_to_model(ctx, par, 2, pose_in(&local, 0), mo), QB_OK);
    /* inverse bind: bone 0 identity, bone 1 translation (-L, 0, 0) */
    for (int j = 0; j < 2; j++) bind.r[0][j] = bind.r[1][j] = bind.r[2][j] = 0, bind.r[3][j] = 1;
    bind.t[0][0] = 0, bind.t[0][1] = -L;
    float mat[24], dq[16];
    assert_int_equal(qb_palette_matrices(ctx, pose_in(&model, 0), pose_in(&bind, 0), 2, mat), QB_OK);
    assert_int_equal(qb_palette_dual_quats(ctx, pose_in(&model, 0), pose_in(&bind, 0), 2, dq), QB_OK);
    enum { RING = 24, NV = 3 * RING };
    float px[NV], py[NV], pz[NV], ox[NV], oy[NV], oz[NV], w[2 * NV];
    uint16_t jx[2 * NV];
    double ex[2][NV][3];
    for (int v = 0; v < NV; v++) {
        int ring = v / RING;
        double f = 2 * M_PI * (v % RING) / RING, x = ring == 0 ? 0.7 : ring == 1 ? L : L + 1.3;
        px[v] = (float)x, py[v] = (float)(r * cos(f)), pz[v] = (float)(r * sin(f));
        jx[2 * v] = 0, jx[2 * v + 1] = 1;
        w[2 * v] = ring == 0 ? 1.0f : ring == 1 ? 0.5f : 0.0f;
        w[2 * v + 1] = 1.0f - w[2 * v];
        double rc = r * cos(f), rs = r * sin(f);
        for (int m = 0; m < 2; m++) {
            if (ring == 0) ex[m][v][0] = x, ex[m][v][1] = rc, ex[m][v][2] = rs;
            else if (ring == 2)
                ex[m][v][0] = L + (x - L) * cos(th) - rc * sin(th), ex[m][v][1] = (x - L) * sin(th) + rc * cos(th),
                ex[m][v][2] = rs;
            else if (m == 0)
                ex[m][v][0] = L - rc * sin(th) / 2, ex[m][v][1] = rc * (1 + cos(th)) / 2, ex[m][v][2] = rs;
            else
                ex[m][v][0] = L - rc * sin(th / 2), ex[m][v][1] = rc * cos(th / 2), ex[m][v][2] = rs;
        }
    }
    qb_skin_desc sd = {.vertex_count = NV, .influences = 2, .joints = jx, .joint_stride = 4, .weights = w,
                       .weight_stride = 8, .positions = {px, py, pz, 4}, .out_positions = {ox, oy, oz, 4}};
    for (int m = 0; m < 2; m++) {
        qb_status st = m ? qb_skin_dqs(ctx, dq, 2, &sd) : qb_skin_lbs(ctx, mat, 2, &sd);
        if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
        for (int v = 0; v < NV; v++) {
            float g[3] = {ox[v], oy[v], oz[v]};
            for (int c = 0; c < 3; c++)
                if (!(fabs(g[c] - ex[m][v][c]) <= 2e-6))
                    fail_msg("tube %s vertex %d comp %d: %.9g, expected %.9g", m ? "dqs" : "lbs", v, c, (double)g[c],
                             ex[m][v][c]);
        }
    }
    free(local.block), free(model.block), free(bind.block);
    qb_clip_destroy(clip);
    qb_context_destroy(ctx);
}

/* Batches beyond the caches take another path (software prefetch, and streaming stores of
 * aligned SoA outputs, from 2^20 vertices): the same bits as small calls over the
 * same vertices, and the oracle's values on a sample of them */
static void test_skin_big(void **state)
{
    uint64_t s = 99;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    const size_t N = ((size_t)1 << 20) + 37, PIECE = 4093;
    skin_data d;
    make_skin(&s, &d, N, 4);
    float *o[6], *t[6];
    for (int c = 0; c < 6; c++) o[c] = qb_aligned_alloc(N * sizeof(float)), t[c] = qb_aligned_alloc(PIECE * sizeof(float));
    for (int dqs = 0; dqs < 2; dqs++) {
        const float *pal = dqs ? dq : mat;
        qb_skin_desc sd = skin_desc(&d, 0, N, 0, 1, o, NULL);
        assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd), QB_OK);
        for (size_t from = 0; from < N; from += 97 * PIECE) {
            size_t n = N - from < PIECE ? N - from : PIECE;
            qb_skin_desc td = skin_desc(&d, from, n, 0, 1, t, NULL);
            assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &td) : qb_skin_lbs(ctx, pal, SK_JOINTS, &td), QB_OK);
            for (int c = 0; c < 6; c++)
                if (!same_bits(o[c] + from, t[c], n))
                    fail_msg("%s: the batch of %zu differs from a call of %zu at vertex %zu, component %d",
                             dqs ? "dqs" : "lbs", N, n, from, c);
            long double ref[6];
            float p[3] = {d.px[from], d.py[from], d.pz[from]}, nr[3] = {d.nx[from], d.ny[from], d.nz[from]};
            oracle_skin(dqs, pal, d.jx + from * 4, d.wt + from * 4, 4, p, nr, ref);
            for (int c = 0; c < 6; c++)
                if (!(fabsl(o[c][from] - ref[c]) <= 3e-6L * (1 + fabsl(ref[c]))))
                    fail_msg("%s vertex %zu comp %d: %.9g vs %.9Lg", dqs ? "dqs" : "lbs", from, c, (double)o[c][from], ref[c]);
        }
    }
    for (int c = 0; c < 6; c++) qb_aligned_free(o[c]), qb_aligned_free(t[c]);
    free_skin(&d);
    qb_context_destroy(ctx);
}

/* ---- guard pages ------------------------------------------------------------------------- */

/* Every caller array of skinning (SoA and AoS, out-of-range indices without checks) and of
 * sampling and local-to-model outputs lies flush against an inaccessible page. */
static void test_guard(void **state)
{
    uint64_t s = 7;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    for (int at_end = 0; at_end < 2; at_end++)
        for (size_t n = 0; n <= 40; n += (n < 20 ? 1 : 7)) {
            skin_data d;
            make_skin(&s, &d, n ? n : 1, 4);
            d.jx[0] = 60000; /* out of range: read as the last joint, checks being off */
            for (int dqs = 0; dqs < 2; dqs++) {
                guarded g[20];
                int gi = 0;
                const float *pal = gcopy(&g[gi++], dqs ? dq : mat, (dqs ? 8 : 12) * SK_JOINTS * sizeof(float), at_end);
                qb_skin_desc sd = {.vertex_count = n, .influences = 4};
                sd.joints = gcopy(&g[gi++], d.jx, n * 8, at_end), sd.joint_stride = 8;
                sd.weights = gcopy(&g[gi++], d.wt, n * 16, at_end), sd.weight_stride = 16;
                float *in[6] = {d.px, d.py, d.pz, d.nx, d.ny, d.nz}, *gp[6], *go[6];
                for (int c = 0; c < 6; c++) gp[c] = gcopy(&g[gi++], in[c], n * 4, at_end);
                for (int c = 0; c < 6; c++) go[c] = gcopy(&g[gi++], NULL, n * 4, at_end);
                sd.positions = (qb_attr3){gp[0], gp[1], gp[2], 4};
                sd.normals = (qb_attr3){gp[3], gp[4], gp[5], 4};
                sd.out_positions = (qb_attr3_out){go[0], go[1], go[2], 4};
                sd.out_normals = (qb_attr3_out){go[3], go[4], go[5], 4};
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd), QB_OK);
                /* AoS: the whole vertex array flush against the page */
                aos_vertex *va = gcopy(&g[gi++], d.aos, n * sizeof(aos_vertex), at_end);
                aos_vertex *vo = gcopy(&g[gi++], NULL, n * sizeof(aos_vertex), at_end);
                skin_data d2 = d;
                d2.aos = va;
                qb_skin_desc ad = skin_desc(&d2, 0, n, 1, 1, NULL, vo);
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &ad) : qb_skin_lbs(ctx, pal, SK_JOINTS, &ad), QB_OK);
                /* 24-byte position + normal vertices in and out (the 6-float stores), flush
                 * against the page; joints and weights in their streams above */
                d2.pn = gcopy(&g[gi++], d.pn, n * 24, at_end);
                d2.jx = (uint16_t *)sd.joints, d2.wt = (float *)sd.weights;
                float *po = gcopy(&g[gi++], NULL, n * 24, at_end);
                qb_skin_desc pd = skin_desc(&d2, 0, n, 2, 1, &po, NULL);
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &pd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &pd), QB_OK);
                for (int k = 0; k < gi; k++) guarded_free(g[k]);
            }
            free_skin(&d);
        }
    /* sampling outputs and times; local-to-model arrays */
    test_clip *c = calloc(1, sizeof *c);
    make_clip(ctx, c, 3);
    for (int at_end = 0; at_end < 2; at_end++)
        for (size_t n = 0; n <= 40; n++) {
            guarded g[9];
            float *tm = gcopy(&g[0], NULL, n * 4, at_end), *o[8];
            for (size_t i = 0; i < n; i++) tm[i] = (float)urand(&s, -1, 3);
            for (int k = 0; k < 8; k++) o[k] = gcopy(&g[1 + k], NULL, n * 4, at_end);
            qb_pose_soa po = {{o[0], o[1], o[2], o[3]}, {o[4], o[5], o[6]}, o[7]};
            for (int mi = 0; mi < 4; mi++)
                assert_int_equal(qb_track_sample(ctx, c->clip, n % CLIP_TRACKS, tm, n, modes[mi], po), QB_OK);
            for (int k = 0; k < 9; k++) guarded_free(g[k]);
        }
    for (int at_end = 0; at_end < 2; at_end++)
        for (size_t N = 1; N <= 35; N += 3) {
            const size_t J = 9;
            int16_t par[9] = {-1, 0, 1, 1, 3, -1, 5, 2, 7};
            guarded g[16];
            float *a[16];
            for (int k = 0; k < 16; k++) {
                a[k] = gcopy(&g[k], NULL, J * N * 4, at_end);
                for (size_t e = 0; e < J * N; e++) a[k][e] = k == 3 || k == 7 ? 1.0f : 0.0f;
            }
            qb_const_pose_soa l = {{a[0], a[1], a[2], a[3]}, {a[4], a[5], a[6]}, a[7]};
            qb_pose_soa m = {{a[8], a[9], a[10], a[11]}, {a[12], a[13], a[14]}, a[15]};
            assert_int_equal(qb_local_to_model_batch(ctx, par, J, N, l, m), QB_OK);
            for (int k = 0; k < 16; k++) guarded_free(g[k]);
        }
    qb_clip_destroy(c->clip);
    free(c);
    qb_context_destroy(ctx);
}

/* A tight interleaved vertex with the position last: the strided field loads must read
 * nothing past z (the last vertex ends flush against a guard page), write nothing but the
 * output fields (the rest of each output vertex keeps its bytes), and give the bits of the
 * same vertices in SoA streams; 3 and 4 influences (weights read as 3 or 4 fields). */
typedef struct {
    float nrm[3];
    uint16_t j[4];
    float w[4], pos[3];
} tight_vertex; /* 48 bytes */

static void test_skin_tight_aos(void **state)
{
    uint64_t s = 99;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    for (int k = 3; k <= 4; k++)
        for (size_t n = 1; n <= 300; n += (n < 40 ? 1 : 37)) {
            skin_data d;
            make_skin(&s, &d, n, k);
            tight_vertex *t = malloc(n * sizeof *t);
            memset(t, 0, n * sizeof *t);
            for (size_t v = 0; v < n; v++) {
                t[v].pos[0] = d.px[v], t[v].pos[1] = d.py[v], t[v].pos[2] = d.pz[v];
                t[v].nrm[0] = d.nx[v], t[v].nrm[1] = d.ny[v], t[v].nrm[2] = d.nz[v];
                for (int i = 0; i < k; i++) t[v].j[i] = d.jx[v * (size_t)k + i], t[v].w[i] = d.wt[v * (size_t)k + i];
            }
            for (int dqs = 0; dqs < 2; dqs++) {
                guarded g[2];
                tight_vertex *va = gcopy(&g[0], t, n * sizeof *t, 1);
                tight_vertex *vo = gcopy(&g[1], NULL, n * sizeof *t, 1);
                memset(vo, 0xA5, n * sizeof *vo);
                qb_skin_desc ad = {.vertex_count = n, .influences = k, .joints = va->j, .joint_stride = sizeof *va,
                                   .weights = va->w, .weight_stride = sizeof *va,
                                   .positions = {&va->pos[0], &va->pos[1], &va->pos[2], sizeof *va},
                                   .normals = {&va->nrm[0], &va->nrm[1], &va->nrm[2], sizeof *va},
                                   .out_positions = {&vo->pos[0], &vo->pos[1], &vo->pos[2], sizeof *vo},
                                   .out_normals = {&vo->nrm[0], &vo->nrm[1], &vo->nrm[2], sizeof *vo}};
                const float *pal = dqs ? dq : mat;
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &ad) : qb_skin_lbs(ctx, pal, SK_JOINTS, &ad), QB_OK);
                float *o[6];
                for (int c = 0; c < 6; c++) o[c] = malloc(n * sizeof(float));
                qb_skin_desc sd = skin_desc(&d, 0, n, 0, 1, o, NULL);
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd), QB_OK);
                for (size_t v = 0; v < n; v++) {
                    float a[6] = {vo[v].pos[0], vo[v].pos[1], vo[v].pos[2], vo[v].nrm[0], vo[v].nrm[1], vo[v].nrm[2]};
                    float e[6] = {o[0][v], o[1][v], o[2][v], o[3][v], o[4][v], o[5][v]};
                    if (!same_bits(a, e, 6)) fail_msg("%s k=%d n=%zu vertex %zu: AoS differs from SoA", dqs ? "dqs" : "lbs", k, n, v);
                    const unsigned char *u = (const unsigned char *)&vo[v].j;
                    for (size_t i = 0; i < sizeof vo[v].j + sizeof vo[v].w; i++)
                        if (u[i] != 0xA5) fail_msg("%s k=%d n=%zu vertex %zu: byte %zu of the joints and weights written", dqs ? "dqs" : "lbs", k, n, v, i);
                }
                for (int c = 0; c < 6; c++) free(o[c]);
                guarded_free(g[0]), guarded_free(g[1]);
            }
            free(t);
            free_skin(&d);
        }
    qb_context_destroy(ctx);
}

/* the skinning checks, each naming the vertex and influence */
static void test_skin_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float pal[24] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    uint16_t jx[4] = {0, 1, 0, 2};
    float w[4] = {0.5f, 0.5f, 0.5f, 0.5f}, p[2] = {1, 2}, o[3][2];
    qb_skin_desc sd = {.vertex_count = 2, .influences = 2, .joints = jx, .joint_stride = 4, .weights = w,
                       .weight_stride = 8, .positions = {p, p, p, 4}, .out_positions = {o[0], o[1], o[2], 4}};
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1 influence 1: joint 2");
    jx[3] = 1, w[2] = -0.5f;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1 influence 0: weight -0.5 is negative");
    w[2] = 0.4f;
    expect(ctx, qb_skin_dqs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1: weights sum");
    w[2] = 0.5f;
    p[1] = NAN;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1: position");
    p[1] = 2;
    assert_int_equal(qb_skin_lbs(ctx, pal, 2, &sd), QB_OK);
    sd.influences = 9;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_ARGUMENT, "influences");
    sd.influences = 2, sd.positions.stride = 6;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_ARGUMENT, "stride");
    qb_context_destroy(ctx);
}

/* argv[1], optional: a cmocka test-name filter (meson's anim-skin-opencl-copy-path runs
 * "*opencl"). On OpenCL, skinning runs on the device (kernels/skin.cl), guard pages around
 * the zero-copy buffers included; threads is CPU only; skips without one. */
int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"skin", test_skin, 1},
        {"skin_big", test_skin_big, 1},
        {"threads", test_threads, 0},
        {"tube", test_tube, 1},
        {"guard", test_guard, 1},
        {"skin_tight_aos", test_skin_tight_aos, 1},
    };
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_skin_validation)};
    return qbt_run_cases("skin", cases, sizeof cases / sizeof cases[0], plain, 1, argc, argv);
}
