/* Inputs for timing: distinct random elements (never a small block repeated), generated in
 * parallel from --seed, identical whatever the thread count; and errors against a reference. */
#include "bench.h"

#include <math.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

/* every core, explicitly: the library sets its own thread counts (omp_set_num_threads
 * changes the calling thread's default) */
static int all_threads(void)
{
#ifdef _OPENMP
    return omp_get_num_procs();
#else
    return 1;
#endif
}

#define CHUNK 4096

static uint64_t mix(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

void data_fill(qbt_buffers *b, uint64_t seed, int cls, int extrap)
{
    const qbt_op *op = b->op;
    long long chunks = (long long)((b->n + CHUNK - 1) / CHUNK);
#pragma omp parallel for schedule(static) num_threads(all_threads())
    for (long long c = 0; c < chunks; c++) {
        uint64_t s = mix(seed * 1000003u + (uint64_t)c) | 1;
        float v[QBT_MAX_STREAMS * 4];
        size_t end = (size_t)(c + 1) * CHUNK;
        if (end > b->n) end = b->n;
        for (size_t i = (size_t)c * CHUNK; i < end; i++) {
            op->gen(cls, extrap, &s, v);
            int j = 0;
            for (int k = 0; k < op->n_in; k++)
                for (int q = 0; q < op->in_stride[k]; q++)
                    b->in[k][i * (size_t)op->in_stride[k] + (size_t)q] = v[j++];
        }
    }
}

/* inputs + outputs + one scalar reference output per accuracy, plus qbt_alloc's padding */
size_t data_bytes_needed(const qbt_op *op, size_t n)
{
    size_t per = (size_t)(op->in_floats + 3 * op->out_floats) * sizeof(float);
    if (n > ((size_t)-1) / 2 / per) return (size_t)-1;
    return n * per + 64 * 1024;
}

static double p_norm(const qbt_buffers *b, size_t i)
{
    const float *p0, *p1, *p2;
    if (b->op->n_in == 7) p0 = &b->in[4][i], p1 = &b->in[5][i], p2 = &b->in[6][i];
    else p0 = &b->in[1][3 * i], p1 = p0 + 1, p2 = p0 + 2;
    double s = sqrt((double)*p0 * *p0 + (double)*p1 * *p1 + (double)*p2 * *p2);
    return s > 1e-30 ? s : 1e-30;
}

/* max(1, |in[0..2]|): quat_exp's rotation vector, from_euler's angles (qbt.h, scale_by_r; one
 * weight an element here, that of w) */
static double r_scale(const qbt_buffers *b, size_t i)
{
    float v[QBT_MAX_STREAMS * 4];
    qbt_gather_in(b, i, v);
    double s = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    return s > 1 ? s : 1;
}

/* slerp/nlerp: within 1e-6 of dot = 0 either arc is a correct answer (qbatch.h) */
static int either_arc(const qbt_buffers *b, size_t i)
{
    float v[QBT_MAX_STREAMS * 4];
    qbt_gather_in(b, i, v);
    double d = 0, n0 = 0, n1 = 0;
    for (int k = 0; k < 4; k++) d += (double)v[k] * v[4 + k], n0 += (double)v[k] * v[k], n1 += (double)v[4 + k] * v[4 + k];
    return fabs(d) < 1e-6 * sqrt(n0 * n1);
}

/* per element, once per input set: 0 = skip (either answer is right), else 1 / scale */
float *data_weights(const qbt_buffers *b)
{
    const qbt_op *op = b->op;
    float *w = qb_aligned_alloc(b->n * sizeof(float) + 64);
    if (!w) return NULL;
    long long n = (long long)b->n;
#pragma omp parallel for schedule(static) num_threads(all_threads())
    for (long long i = 0; i < n; i++) {
        float v = 1;
        if (op->has_t && either_arc(b, (size_t)i)) v = 0;
        else if (op->scale_by_p) v = (float)(1 / p_norm(b, (size_t)i));
        else if (op->scale_by_r) v = (float)(1 / r_scale(b, (size_t)i));
        w[i] = v;
    }
    return w;
}

void data_diff(const qbt_buffers *b, float *const *ref, const float *weights, double *max_err, uint32_t *max_ulp,
               long long *skipped)
{
    const qbt_op *op = b->op;
    double me = 0;
    uint32_t mu = 0;
    long long n = (long long)b->n, sk = 0;
    const int nf = op->out_floats;
    if (!op->sign_free) { /* the common case, stream by stream */
        for (int k = 0; k < op->n_out; k++) {
            const size_t st = (size_t)op->out_stride[k];
            const float *o = b->out[k], *rf = ref[k];
#pragma omp parallel for schedule(static) reduction(max : me, mu) reduction(+ : sk) num_threads(all_threads())
            for (long long i = 0; i < n; i++) {
                float wgt = weights ? weights[i] : 1.0f;
                if (wgt == 0) {
                    sk += k == 0;
                    continue;
                }
                for (size_t c = 0; c < st; c++) {
                    float x = o[(size_t)i * st + c], y = rf[(size_t)i * st + c];
                    int32_t ix, iy;
                    memcpy(&ix, &x, 4), memcpy(&iy, &y, 4);
                    if (ix == iy) continue;
                    if (x != x || y != y) { /* NaN against a number (or two different NaNs) */
                        if (!(x != x && y != y)) me = INFINITY, mu = UINT32_MAX;
                        continue;
                    }
                    /* ulps: map the sign-magnitude bits to a monotonic integer line */
                    int64_t lx = ix < 0 ? (int64_t)INT32_MIN - ix : ix, ly = iy < 0 ? (int64_t)INT32_MIN - iy : iy;
                    int64_t d = lx > ly ? lx - ly : ly - lx;
                    uint32_t u = d > (int64_t)UINT32_MAX ? UINT32_MAX : (uint32_t)d;
                    double e = fabs((double)x - (double)y) * wgt;
                    if (u > mu) mu = u;
                    if (e > me) me = e;
                }
            }
        }
        *max_err = me, *max_ulp = mu, *skipped = sk;
        return;
    }
#pragma omp parallel for schedule(static) reduction(max : me, mu) reduction(+ : sk) num_threads(all_threads())
    for (long long i = 0; i < n; i++) {
        double wgt = weights ? weights[i] : 1;
        if (wgt == 0) {
            sk++;
            continue;
        }
        float o[QBT_MAX_STREAMS * 4], r[QBT_MAX_STREAMS * 4];
        int j = 0;
        for (int k = 0; k < op->n_out; k++) {
            size_t st = (size_t)op->out_stride[k];
            for (size_t c = 0; c < st; c++, j++) o[j] = b->out[k][(size_t)i * st + c], r[j] = ref[k][(size_t)i * st + c];
        }
        if (op->sign_free) { /* q and -q are the same answer */
            double d = 0;
            for (int c = 0; c < nf; c++) d += (double)o[c] * r[c];
            if (d < 0)
                for (int c = 0; c < nf; c++) r[c] = -r[c];
        }
        for (int c = 0; c < nf; c++) {
            uint32_t u = qbt_ulp_diff(o[c], r[c]);
            double e = isnan(o[c]) || isnan(r[c]) ? (isnan(o[c]) && isnan(r[c]) ? 0 : INFINITY)
                                                  : fabs((double)o[c] - r[c]) * wgt;
            if (u > mu) mu = u;
            if (e > me) me = e;
        }
    }
    *max_err = me, *max_ulp = mu, *skipped = sk;
}

/* the same elements in another layout of the same generator (SoA -> AoS) */
void data_transpose(const qbt_buffers *from, qbt_buffers *to)
{
    long long n = (long long)to->n;
    const qbt_op *op = to->op;
#pragma omp parallel for schedule(static) num_threads(all_threads())
    for (long long i = 0; i < n; i++) {
        float v[QBT_MAX_STREAMS * 4];
        qbt_gather_in(from, (size_t)i, v);
        int j = 0;
        for (int k = 0; k < op->n_in; k++)
            for (int q = 0; q < op->in_stride[k]; q++) to->in[k][(size_t)i * (size_t)op->in_stride[k] + (size_t)q] = v[j++];
    }
}
