/*
 * Helpers shared by the animation tests (tests/test_clip.c, test_sample.c, test_l2m.c,
 * test_palette.c, test_skin.c): contexts, a random clip with its normalised, pre-flipped keys
 * in long double, pose buffers, random skeletons and poses, arrays flush against an
 * inaccessible page, and the status-and-message check of the validation cases.
 */
#ifndef QBATCH_QBT_ANIM_H
#define QBATCH_QBT_ANIM_H

#include <stddef.h>
#include <stdint.h>

#include "qbatch/qbatch_anim.h"
#include "support/cases.h"
#include "support/qbt.h"

/* a context on backend b (asserted to be created) */
qb_context *make_ctx(qb_backend b, qb_accuracy acc, int checks);
double urand(uint64_t *s, double lo, double hi); /* uniform in [lo, hi) */
int same_bits(const float *a, const float *b, size_t n);

/* ---- a random clip ------------------------------------------------------------------------ */

#define CLIP_TRACKS 37
#define MAX_KEYS 41

typedef struct {
    size_t keys[CLIP_TRACKS];
    float times[CLIP_TRACKS][MAX_KEYS];
    float rot[CLIP_TRACKS][MAX_KEYS * 4];
    float tr[CLIP_TRACKS][MAX_KEYS * 3];
    float sc[CLIP_TRACKS][MAX_KEYS];
    long double unit[CLIP_TRACKS][MAX_KEYS][4]; /* normalised, pre-flipped (oracle) */
    float duration;
    qb_clip *clip;
} test_clip;

/* key counts 1..MAX_KEYS, irregular times in [0, 2], rotations a random walk with random
 * signs (so the build-time flip is exercised); translations on tracks j % 3 != 0, scales on
 * tracks j % 4 == 1; c->clip built on ctx */
void make_clip(qb_context *ctx, test_clip *c, uint64_t seed);

/* every interpolation with both wraps */
extern const qb_sample_mode modes[6];

/* ---- poses -------------------------------------------------------------------------------- */

/* eight arrays (rotation x y z w, translation x y z, scale) of n floats in one block, each
 * `skew` floats past its slot's start (misaligned); stride n + 32 */
typedef struct {
    float *r[4], *t[3], *s;
    float *block;
} pose_buf;

pose_buf pose_alloc(size_t n, int skew);
qb_pose_soa pose_out(pose_buf *p);
qb_const_pose_soa pose_in(const pose_buf *p, int with_scale);

/* parents of J joints, each before its child, some roots */
void random_skeleton(uint64_t *s, int16_t *par, size_t J);
/* n random transforms: unit rotations, translations in [-1, 1], scales in [0.8, 1.25] */
void random_pose(uint64_t *s, pose_buf *p, size_t n);

/* ---- guard pages -------------------------------------------------------------------------- */

typedef struct {
    void *map;
    size_t len;
    void *p;
} guarded;

/* bytes with a PROT_NONE page right after the last (at_end) or right before the first */
guarded guarded_alloc(size_t bytes, int at_end);
void guarded_free(guarded g);
/* guarded_alloc, filled from src (unless NULL); returns g->p */
void *gcopy(guarded *g, const void *src, size_t bytes, int at_end);

/* ---- validation --------------------------------------------------------------------------- */

/* the status is want, and (needle not NULL) the context's last error contains needle */
void expect(qb_context *ctx, qb_status got, qb_status want, const char *needle);

#endif /* QBATCH_QBT_ANIM_H */
