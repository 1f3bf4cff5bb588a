/* Helpers shared by the animation tests (anim.h). */
#include "anim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

qb_context *make_ctx(qb_backend b, qb_accuracy acc, int checks)
{
    qb_options o = {.backend = b, .accuracy = acc, .check_inputs = checks};
    qb_context *c = NULL;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    return c;
}

double urand(uint64_t *s, double lo, double hi) { return lo + (hi - lo) * qbt_uniform(s); }

int same_bits(const float *a, const float *b, size_t n) { return memcmp(a, b, n * sizeof(float)) == 0; }

/* ---- a random clip ------------------------------------------------------------------------ */

void make_clip(qb_context *ctx, test_clip *c, uint64_t seed)
{
    uint64_t s = seed;
    qb_track_desc d[CLIP_TRACKS];
    c->duration = 2.0f;
    for (int j = 0; j < CLIP_TRACKS; j++) {
        size_t K = j == 0 ? 1 : j == 1 ? 2 : 1 + qbt_next(&s) % MAX_KEYS;
        c->keys[j] = K;
        float t = (float)urand(&s, 0.0, 0.2);
        double q[4];
        qbt_random_quat(&s, q);
        for (size_t k = 0; k < K; k++) {
            c->times[j][k] = t;
            t += (float)urand(&s, 0.01, 1.8 / (double)K);
            double dq[4] = {urand(&s, -.3, .3), urand(&s, -.3, .3), urand(&s, -.3, .3), 1};
            double nq[4] = {q[3] * dq[0] + q[0] * dq[3] + q[1] * dq[2] - q[2] * dq[1],
                            q[3] * dq[1] - q[0] * dq[2] + q[1] * dq[3] + q[2] * dq[0],
                            q[3] * dq[2] + q[0] * dq[1] - q[1] * dq[0] + q[2] * dq[3],
                            q[3] * dq[3] - q[0] * dq[0] - q[1] * dq[1] - q[2] * dq[2]};
            double n = sqrt(nq[0] * nq[0] + nq[1] * nq[1] + nq[2] * nq[2] + nq[3] * nq[3]);
            double sg = qbt_next(&s) & 1 ? -1 : 1, len = urand(&s, 0.5, 2.0); /* any length */
            for (int e = 0; e < 4; e++) q[e] = nq[e] / n, c->rot[j][4 * k + e] = (float)(sg * len * q[e]);
            for (int e = 0; e < 3; e++) c->tr[j][3 * k + e] = (float)urand(&s, -10, 10);
            c->sc[j][k] = (float)urand(&s, 0.5, 2);
        }
        d[j] = (qb_track_desc){K, c->times[j], c->rot[j], j % 3 ? c->tr[j] : NULL, j % 4 == 1 ? c->sc[j] : NULL, NULL};
        long double prev[4] = {0};
        for (size_t k = 0; k < K; k++) {
            long double u[4], nn = 0, dot = 0;
            for (int e = 0; e < 4; e++) nn += (long double)c->rot[j][4 * k + e] * c->rot[j][4 * k + e];
            nn = sqrtl(nn);
            for (int e = 0; e < 4; e++) u[e] = c->rot[j][4 * k + e] / nn, dot += u[e] * prev[e];
            if (k && dot < 0)
                for (int e = 0; e < 4; e++) u[e] = -u[e];
            for (int e = 0; e < 4; e++) prev[e] = u[e], c->unit[j][k][e] = u[e];
        }
    }
    assert_int_equal(qb_clip_create(ctx, d, CLIP_TRACKS, c->duration, &c->clip), QB_OK);
}

const qb_sample_mode modes[6] = {
    {QB_INTERP_NLERP, QB_WRAP_CLAMP}, {QB_INTERP_NLERP, QB_WRAP_LOOP},
    {QB_INTERP_SLERP, QB_WRAP_CLAMP}, {QB_INTERP_SLERP, QB_WRAP_LOOP},
    {QB_INTERP_SPLINE, QB_WRAP_CLAMP}, {QB_INTERP_SPLINE, QB_WRAP_LOOP}};

/* ---- poses -------------------------------------------------------------------------------- */

pose_buf pose_alloc(size_t n, int skew)
{
    pose_buf p;
    size_t stride = n + 32;
    p.block = calloc(8 * stride, sizeof(float));
    for (int k = 0; k < 4; k++) p.r[k] = p.block + k * stride + skew;
    for (int k = 0; k < 3; k++) p.t[k] = p.block + (4 + k) * stride + skew;
    p.s = p.block + 7 * stride + skew;
    return p;
}

qb_pose_soa pose_out(pose_buf *p)
{
    return (qb_pose_soa){{p->r[0], p->r[1], p->r[2], p->r[3]}, {p->t[0], p->t[1], p->t[2]}, p->s};
}

qb_const_pose_soa pose_in(const pose_buf *p, int with_scale)
{
    return (qb_const_pose_soa){{p->r[0], p->r[1], p->r[2], p->r[3]},
                               {p->t[0], p->t[1], p->t[2]}, with_scale ? p->s : NULL};
}

void random_skeleton(uint64_t *s, int16_t *par, size_t J)
{
    for (size_t j = 0; j < J; j++)
        par[j] = j == 0 || qbt_next(s) % 9 == 0 ? -1 : (int16_t)(j - 1 - qbt_next(s) % (j < 4 ? j : 4));
}

void random_pose(uint64_t *s, pose_buf *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        double q[4];
        qbt_random_quat(s, q);
        for (int k = 0; k < 4; k++) p->r[k][i] = (float)q[k];
        for (int k = 0; k < 3; k++) p->t[k][i] = (float)urand(s, -1, 1);
        p->s[i] = (float)urand(s, 0.8, 1.25);
    }
}

/* ---- guard pages -------------------------------------------------------------------------- */

guarded guarded_alloc(size_t bytes, int at_end)
{
    size_t pg = (size_t)sysconf(_SC_PAGESIZE);
    size_t data = (bytes + pg - 1) / pg * pg + pg;
    guarded g;
    g.len = data + 2 * pg;
    g.map = mmap(NULL, g.len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(g.map != MAP_FAILED);
    char *base = g.map;
    assert_int_equal(mprotect(base, pg, PROT_NONE), 0);
    assert_int_equal(mprotect(base + pg + data, pg, PROT_NONE), 0);
    g.p = at_end ? base + pg + data - bytes : base + pg;
    return g;
}

void guarded_free(guarded g) { munmap(g.map, g.len); }

void *gcopy(guarded *g, const void *src, size_t bytes, int at_end)
{
    *g = guarded_alloc(bytes, at_end);
    if (src) memcpy(g->p, src, bytes);
    return g->p;
}

/* ---- validation --------------------------------------------------------------------------- */

void expect(qb_context *ctx, qb_status got, qb_status want, const char *needle)
{
    if (got != want) fail_msg("status %d, expected %d (%s)", got, want, qb_context_last_error(ctx));
    if (needle && !strstr(qb_context_last_error(ctx), needle))
        fail_msg("message \"%s\" lacks \"%s\"", qb_context_last_error(ctx), needle);
}
