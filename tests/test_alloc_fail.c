/*
 * Allocation failure, run under tests/alloc_fail_shim.c (LD_PRELOAD): for each call that
 * allocates (context creation on each CPU backend and OpenCL, clip and cursor creation,
 * sampling a crowd, blending more layers than fit on the stack, loading an asset), the k-th
 * of libqbatch's own allocations is made to fail for k = 1, 2, ... until the call succeeds.
 * Every failure must be QB_ERR_OUT_OF_MEMORY with a message, return no object, and leave
 * none of the library's allocations live; the final success must leave none live after its
 * object is destroyed. TAP output, one line a call.
 *
 * usage: test_alloc_fail [ASSET_FILE]
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qbatch/qbatch.h"
#include "qbatch/qbatch_anim.h"
#include "qbatch/qbatch_asset.h"

static int (*arm)(const char *, long);
static void (*disarm)(void);
static long (*live)(void);
static int (*reached)(void);

static int n_test, n_fail;

static void report(int ok, const char *name, const char *why)
{
    n_test++;
    if (!ok) n_fail++;
    printf("%s %d - %s%s%s\n", ok ? "ok" : "not ok", n_test, name, ok ? "" : ": ", ok ? "" : why);
    fflush(stdout);
}

/* one call: does the work (creating whatever it makes), returns its status; cleanup releases
 * what a successful call made */
typedef qb_status (*call_fn)(void *arg);
typedef void (*clean_fn)(void *arg);

static void walk(const char *name, call_fn call, clean_fn clean, void *arg, qb_context *msg_ctx)
{
    char why[512] = "";
    long k = 1;
    int ok = 1;
    const long base = live(); /* what earlier calls left (none, unless one leaked: reported there) */
    for (; k < 100000 && ok; k++) {
        if (!arm("libqbatch", k)) {
            snprintf(why, sizeof why, "libqbatch not found by the shim");
            ok = 0;
            break;
        }
        qb_status st = call(arg);
        const int hit = reached();
        disarm();
        if (!hit) { /* fewer than k allocations: this run went through */
            if (st != QB_OK) snprintf(why, sizeof why, "k=%ld: no allocation failed but status %d", k, (int)st), ok = 0;
            if (clean) clean(arg);
            if (ok && live() != base)
                snprintf(why, sizeof why, "k=%ld: %ld allocations live after cleanup", k, live() - base), ok = 0;
            break;
        }
        const char *m = msg_ctx ? qb_context_last_error(msg_ctx) : qb_last_error_global();
        if (st == QB_OK) {
            if (clean) clean(arg); /* a call that copes without the allocation is fine, if it leaks nothing */
        } else if (st != QB_ERR_OUT_OF_MEMORY) {
            snprintf(why, sizeof why, "k=%ld: status %d (%s), not QB_ERR_OUT_OF_MEMORY", k, (int)st, m ? m : "");
            ok = 0;
        } else if (!m || !*m) {
            snprintf(why, sizeof why, "k=%ld: QB_ERR_OUT_OF_MEMORY without a message", k);
            ok = 0;
        }
        if (ok && live() != base)
            snprintf(why, sizeof why, "k=%ld: %ld allocations live after the failure", k, live() - base), ok = 0;
    }
    char title[200];
    snprintf(title, sizeof title, "%s: %ld allocations, each failure clean", name, k - 1);
    report(ok, title, why);
}

/* ---- the calls ---- */
typedef struct {
    qb_options o;
    qb_context *made;
} ctx_arg;

static qb_status make_ctx(void *p)
{
    ctx_arg *a = p;
    a->made = (qb_context *)1; /* must come back NULL on failure */
    qb_status st = qb_context_create(&a->o, &a->made);
    if (st != QB_OK && a->made) {
        fprintf(stderr, "qb_context_create failed but set *out\n");
        return (qb_status)-100;
    }
    return st;
}
static void free_ctx(void *p)
{
    ctx_arg *a = p;
    qb_context_destroy(a->made);
    a->made = NULL;
}

enum { J = 40, KEYS = 12, N = 70 };
static float times[KEYS], rot[J][4 * KEYS], tr[J][3 * KEYS], sc[J][KEYS];
static qb_track_desc tracks[J];

typedef struct {
    qb_context *ctx;
    qb_clip *clip;
    qb_sample_cursor *cur;
    const char *path;
    qb_asset *asset;
} anim_arg;

static qb_status make_clip(void *p)
{
    anim_arg *a = p;
    a->clip = (qb_clip *)1;
    qb_status st = qb_clip_create(a->ctx, tracks, J, 0.0f, &a->clip);
    if (st != QB_OK && a->clip) return (qb_status)-100;
    return st;
}
static void free_clip(void *p)
{
    anim_arg *a = p;
    qb_clip_destroy(a->clip);
    a->clip = NULL;
}

static qb_status make_cursor(void *p)
{
    anim_arg *a = p;
    a->cur = (qb_sample_cursor *)1;
    qb_status st = qb_sample_cursor_create(a->clip, &a->cur);
    if (st != QB_OK && a->cur) return (qb_status)-100;
    return st;
}
static void free_cursor(void *p)
{
    anim_arg *a = p;
    qb_sample_cursor_destroy(a->cur);
    a->cur = NULL;
}

static float pose_buf[8][J * N], when[N];
static qb_pose_soa out_pose(void)
{
    return (qb_pose_soa){{pose_buf[0], pose_buf[1], pose_buf[2], pose_buf[3]},
                         {pose_buf[4], pose_buf[5], pose_buf[6]}, pose_buf[7]};
}

static qb_status sample_crowd(void *p)
{
    anim_arg *a = p;
    return qb_sample_clip_instances(a->ctx, a->clip, when, N, (qb_sample_mode){QB_INTERP_SLERP, QB_WRAP_LOOP},
                                    out_pose());
}

static float lay_buf[20][8][J];
static qb_status blend_many(void *p)
{
    anim_arg *a = p;
    qb_blend_layer L[20];
    for (int l = 0; l < 20; l++)
        L[l] = (qb_blend_layer){{{lay_buf[l][0], lay_buf[l][1], lay_buf[l][2], lay_buf[l][3]},
                                 {lay_buf[l][4], lay_buf[l][5], lay_buf[l][6]}, lay_buf[l][7]},
                                0.1f, NULL};
    qb_pose_soa o = out_pose();
    qb_const_pose_soa rest = {{lay_buf[0][0], lay_buf[0][1], lay_buf[0][2], lay_buf[0][3]},
                              {lay_buf[0][4], lay_buf[0][5], lay_buf[0][6]}, lay_buf[0][7]};
    return qb_blend_poses(a->ctx, J, rest, L, 18, L + 18, 2, 0.1f, o);
}

static qb_status load_asset(void *p)
{
    anim_arg *a = p;
    a->asset = (qb_asset *)1;
    qb_status st = qb_asset_load(a->ctx, a->path, 0, &a->asset);
    if (st != QB_OK && a->asset) return (qb_status)-100;
    return st;
}
static void free_asset(void *p)
{
    anim_arg *a = p;
    qb_asset_destroy(a->asset);
    a->asset = NULL;
}

int main(int argc, char **argv)
{
    arm = (int (*)(const char *, long))dlsym(RTLD_DEFAULT, "qbt_alloc_arm");
    disarm = (void (*)(void))dlsym(RTLD_DEFAULT, "qbt_alloc_disarm");
    live = (long (*)(void))dlsym(RTLD_DEFAULT, "qbt_alloc_live");
    reached = (int (*)(void))dlsym(RTLD_DEFAULT, "qbt_alloc_reached");
    if (!arm || !disarm || !live || !reached) {
        printf("1..0 # SKIP not run under tests/alloc_fail_shim.c (LD_PRELOAD)\n");
        return 0;
    }
    printf("1..10\n");
    for (int k = 0; k < KEYS; k++) times[k] = (float)k / (KEYS - 1);
    for (int j = 0; j < J; j++) {
        for (int k = 0; k < KEYS; k++) {
            float *q = &rot[j][4 * k];
            q[0] = 0.1f * (float)j, q[1] = 0.2f, q[2] = -0.3f + 0.05f * (float)k, q[3] = 1.0f;
            tr[j][3 * k] = (float)k, tr[j][3 * k + 1] = (float)j, tr[j][3 * k + 2] = 0.5f;
            sc[j][k] = 1.0f + 0.01f * (float)k;
        }
        tracks[j] = (qb_track_desc){KEYS, times, rot[j], tr[j], sc[j], NULL};
    }
    for (int i = 0; i < N; i++) when[i] = (float)i / N;
    for (int l = 0; l < 20; l++)
        for (int c = 0; c < 8; c++)
            for (int j = 0; j < J; j++) lay_buf[l][c][j] = c == 3 || c == 7 ? 1.0f : 0.1f * (float)c;

    static const qb_backend cpu[] = {QB_BACKEND_SCALAR, QB_BACKEND_SSE41, QB_BACKEND_AVX2, QB_BACKEND_AVX512,
                                     QB_BACKEND_OPENCL};
    int best = 0;
    for (int b = 0; b < 5; b++) {
        char name[64];
        snprintf(name, sizeof name, "qb_context_create (%s)", qb_backend_name(cpu[b]));
        if (!qb_backend_available(cpu[b])) {
            n_test++;
            printf("ok %d - %s # SKIP unavailable here\n", n_test, name);
            continue;
        }
        if (b < 4) best = b;
        ctx_arg a = {{.backend = cpu[b], .threads = 2}, NULL};
        walk(name, make_ctx, free_ctx, &a, NULL);
    }
    qb_options o = {.backend = cpu[best], .threads = 2};
    anim_arg a = {0};
    if (qb_context_create(&o, &a.ctx) != QB_OK) {
        printf("Bail out! no context\n");
        return 1;
    }
    walk("qb_clip_create", make_clip, free_clip, &a, a.ctx);
    if (qb_clip_create(a.ctx, tracks, J, 0.0f, &a.clip) != QB_OK) {
        printf("Bail out! no clip: %s\n", qb_context_last_error(a.ctx));
        return 1;
    }
    walk("qb_sample_cursor_create", make_cursor, free_cursor, &a, a.ctx);
    walk("qb_sample_clip_instances", sample_crowd, NULL, &a, a.ctx);
    walk("qb_blend_poses, 18 layers + 2 additive", blend_many, NULL, &a, a.ctx);
    a.path = argc > 1 ? argv[1] : NULL;
    n_test++;
    if (a.path && qb_asset_load(a.ctx, a.path, 0, &a.asset) == QB_OK) {
        qb_asset_destroy(a.asset);
        n_test--;
        walk("qb_asset_load", load_asset, free_asset, &a, a.ctx);
    } else {
        printf("ok %d - qb_asset_load # SKIP no asset layer or no test model\n", n_test);
    }
    qb_clip_destroy(a.clip);
    qb_context_destroy(a.ctx);
    return n_fail ? 1 : 0;
}
