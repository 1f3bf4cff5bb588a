/*
 * Clip building (qb_clip_create, qb_clip_duration): the checks of keys, times, scales,
 * per-axis scales and durations, each naming the track and key, the keys' normalisation and
 * pre-flip, and the scale queries.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

/* bad keys, times, scales and durations refused, naming the track and key; a good clip's
 * duration (0: the last key time); keys normalised and pre-flipped */
static void test_clip_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float t3[3] = {0, 1, 2}, tdup[3] = {0, 1, 1}, tbad[3] = {0, 2, 1}, tnan[3] = {0, NAN, 2};
    float q3[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    float qz[12] = {0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1};
    float sbad[3] = {1, -1, 1};
    qb_clip *c = NULL;
    qb_track_desc ok = {3, t3, q3, NULL, NULL, NULL};
    qb_track_desc tr[2] = {ok, {3, tdup, q3, NULL, NULL, NULL}};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 2");
    assert_null(c);
    tr[1].times = tbad;
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 2");
    tr[1].times = tnan;
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 1");
    tr[1] = (qb_track_desc){3, t3, qz, NULL, NULL, NULL};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "zero quaternion");
    tr[1] = (qb_track_desc){3, t3, q3, NULL, sbad, NULL};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 1: scale");
    tr[1] = (qb_track_desc){0, t3, q3, NULL, NULL, NULL};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_ARGUMENT, "track 1 has no keys");
    expect(ctx, qb_clip_create(ctx, tr, 1, -1, &c), QB_ERR_INVALID_ARGUMENT, "duration");
    assert_int_equal(qb_clip_create(ctx, &ok, 1, 0, &c), QB_OK);
    assert_true(qb_clip_duration(c) == 2.0f);
    /* keys are normalised and pre-flipped: key 1 negated samples the same as not */
    float qneg[12] = {0, 0, 0, 1, 0, 0, 0, -3, 0, 0.3f, 0, -1};
    qb_track_desc fl = {3, t3, qneg, NULL, NULL, NULL};
    qb_clip *c2;
    assert_int_equal(qb_clip_create(ctx, &fl, 1, 0, &c2), QB_OK);
    float r[4][1];
    qb_pose_soa po = {{r[0], r[1], r[2], r[3]}, {NULL, NULL, NULL}, NULL};
    assert_int_equal(qb_sample_clip(ctx, c2, 0.5f, (qb_sample_mode){0, 0}, NULL, po), QB_OK);
    assert_true(fabsf(r[3][0] - 1.0f) < 1e-6f);
    qb_clip_destroy(c), qb_clip_destroy(c2);
    qb_context_destroy(ctx);
}

/* per-axis scales: refused together with uniform scales, and for a non-positive or
 * non-finite component, naming the track and key (and the component); the queries tell
 * uniform, per-axis and no scales apart; tracks may mix them */
static void test_clip_scales3(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float t3[3] = {0, 1, 2}, q3[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, s1[3] = {1, 2, 3};
    float s3[9] = {1, 2, 3, 0.5f, 1, 4, 2, 2, 2};
    float s3neg[9] = {1, 2, 3, 0.5f, -1, 4, 2, 2, 2}, s3zero[9] = {1, 2, 3, 0.5f, 1, 4, 2, 2, 0};
    float s3nan[9] = {1, 2, 3, 0.5f, 1, 4, 2, NAN, 2};
    qb_clip *c = NULL;
    qb_track_desc tr[3] = {{3, t3, q3, NULL, s1, NULL}, {3, t3, q3, NULL, NULL, s3}, {3, t3, q3, NULL, NULL, NULL}};
    tr[1].scales = s1;
    expect(ctx, qb_clip_create(ctx, tr, 3, 0, &c), QB_ERR_INVALID_ARGUMENT, "track 1: scales and scales3 are both set");
    assert_null(c);
    tr[1].scales = NULL;
    tr[1].scales3 = s3neg;
    expect(ctx, qb_clip_create(ctx, tr, 3, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 1: scales3 is not positive (y = -1)");
    tr[1].scales3 = s3zero;
    expect(ctx, qb_clip_create(ctx, tr, 3, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 2: scales3 is not positive (z = 0)");
    tr[1].scales3 = s3nan;
    expect(ctx, qb_clip_create(ctx, tr, 3, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 2: scales3 is not finite");
    assert_null(c);
    /* uniform, per-axis and no scales in one clip */
    tr[1].scales3 = s3;
    assert_int_equal(qb_clip_create(ctx, tr, 3, 0, &c), QB_OK);
    assert_true(qb_clip_has_scales3(c) && qb_clip_has_scales(c) && !qb_clip_has_translations(c));
    qb_clip_destroy(c);
    /* per-axis only; uniform only; none */
    qb_clip *a, *u, *n;
    assert_int_equal(qb_clip_create(ctx, tr + 1, 1, 0, &a), QB_OK);
    assert_int_equal(qb_clip_create(ctx, tr, 1, 0, &u), QB_OK);
    assert_int_equal(qb_clip_create(ctx, tr + 2, 1, 0, &n), QB_OK);
    assert_true(qb_clip_has_scales3(a) && !qb_clip_has_scales(a));
    assert_true(!qb_clip_has_scales3(u) && qb_clip_has_scales(u));
    assert_true(!qb_clip_has_scales3(n) && !qb_clip_has_scales(n));
    assert_int_equal(qb_clip_has_scales3(NULL), 0);
    qb_clip_destroy(a), qb_clip_destroy(u), qb_clip_destroy(n);
    qb_context_destroy(ctx);
}

int main(int argc, char **argv)
{
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_clip_validation), cmocka_unit_test(test_clip_scales3)};
    return qbt_run_cases("clip", NULL, 0, plain, 2, argc, argv);
}
