/*
 * libFuzzer harness for the TUM reader and writer (tools/tum.h, tools/tum.c).
 *
 * Each input is parsed as a file of poses (poses = 1) and of timestamps (poses = 0), each time
 * from a fresh exact-size copy (data[len] = 0, as qb_tum_parse wants). On success the result's
 * invariants are checked (n, strictly increasing stamps for poses, finite values, |q| within
 * 1e-3 of 1, increasing line numbers, each stamp's text inside the buffer and reading back as
 * its timestamp), and every value goes through qb_tum_put_num (9 significant digits) and
 * qb_tum_put_time (exact) and back through strtod. A failed parse must leave a message and a
 * freed qb_tum. Prints nothing; a broken invariant aborts.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/tum.h"

#define FUZZ_NAME "fuzz_tum"
#include "fuzz_util.h"

/* qb_tum_put_num writes at most 24 bytes (sprintf's NUL included): an exact 24-byte buffer,
 * so ASan sees any byte past it; the value read back is v to 9 significant digits. */
static void check_num(double v)
{
    char *b = malloc(24);
    CHECK(b);
    char *e = qb_tum_put_num(b, v);
    CHECK(e > b && e - b < 24);
    char s[32];
    memcpy(s, b, (size_t)(e - b));
    s[e - b] = 0;
    char *end;
    double r = strtod(s, &end);
    CHECK(end == s + (e - b));
    if (isnan(v)) CHECK(isnan(r));
    else if (isinf(v)) CHECK(r == v);
    else CHECK(fabs(r - v) <= 0.5e-8 * fabs(v) * (1 + 1e-6) + DBL_TRUE_MIN);
    free(b);
}

/* qb_tum_put_time: at most 32 bytes (NUL included), and reads back as the same double */
static void check_time(double t)
{
    char *b = malloc(32);
    CHECK(b);
    char *e = qb_tum_put_time(b, t);
    CHECK(e > b && e - b < 32 && *e == 0);
    char *end;
    double r = strtod(b, &end);
    CHECK(end == e);
    if (isnan(t)) CHECK(isnan(r));
    else CHECK(r == t && signbit(r) == signbit(t));
    free(b);
}

static int warn_count;
static int on_warn(void *user, const char *path, size_t line, double norm)
{
    (void)path, (void)line;
    CHECK(fabs(norm - 1) > 1e-6 && fabs(norm - 1) <= 1e-3);
    warn_count++;
    return user != NULL; /* a non-NULL user stops the parse at the first warning */
}

static size_t last_done;
static void on_progress(void *user, size_t done, size_t total)
{
    (void)user;
    CHECK(done <= total && done >= last_done);
    last_done = done;
}

static void parse_one(const uint8_t *data, size_t size, int poses, int stop_on_warn)
{
    char *buf = malloc(size + 1);
    CHECK(buf);
    memcpy(buf, data, size);
    buf[size] = 0;
    qb_tum t;
    char err[256];
    err[0] = 0;
    warn_count = 0;
    last_done = 0;
    int rc = qb_tum_parse(buf, size, poses, "fuzz.tum", &t, err, sizeof err, on_warn, on_progress,
                          stop_on_warn ? (void *)buf : NULL);
    if (rc != 0) {
        CHECK(rc == -1);
        CHECK(strncmp(err, "fuzz.tum:", 9) == 0);
        CHECK(t.n == 0 && !t.t && !t.pos && !t.q && !t.line && !t.stamp);
        free(buf);
        return;
    }
    CHECK(!stop_on_warn || warn_count == 0);
    size_t lines = 1;
    for (size_t i = 0; i < size; i++) lines += data[i] == '\n';
    CHECK(t.n <= lines);
    CHECK(t.n == 0 || (t.t && t.line && t.stamp));
    if (poses) CHECK(t.n == 0 || (t.pos && t.q));
    else CHECK(!t.pos && !t.q);
    for (size_t i = 0; i < t.n; i++) {
        CHECK(isfinite(t.t[i]));
        CHECK(t.line[i] >= 1 && t.line[i] <= lines);
        if (i) CHECK(t.line[i] > t.line[i - 1]);
        if (poses && i) CHECK(t.t[i] > t.t[i - 1]);
        /* the stamp's text: inside the buffer, NUL-terminated there, reading back as t[i] */
        CHECK(t.stamp[i] >= buf && t.stamp[i] < buf + size);
        size_t sl = strlen(t.stamp[i]);
        CHECK(t.stamp[i] + sl <= buf + size);
        CHECK(sl > 0 && !strchr(t.stamp[i], ' ') && !strchr(t.stamp[i], '\t') && !strchr(t.stamp[i], '\n'));
        char *end;
        double r = strtod(t.stamp[i], &end);
        CHECK(*end == 0);
        /* the parser's fast path is correctly rounded for up to 19 digits; strtod always */
        CHECK(r == t.t[i]);
        check_time(t.t[i]);
        check_num(t.t[i]);
        if (poses) {
            double n2 = 0;
            for (int k = 0; k < 3; k++) {
                CHECK(isfinite(t.pos[3 * i + k]));
                check_num(t.pos[3 * i + k]);
            }
            for (int k = 0; k < 4; k++) {
                double q = t.q[4 * i + k];
                CHECK(isfinite(q));
                n2 += q * q;
                check_num(q);
            }
            CHECK(fabs(sqrt(n2) - 1) <= 1e-3);
        }
    }
    qb_tum_free(&t);
    CHECK(t.n == 0 && !t.t);
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    parse_one(data, size, 1, 0);
    parse_one(data, size, 0, 0);
    if (size && (data[0] & 1)) parse_one(data, size, 1, 1);
    /* the writers on raw bit patterns too (NaN, inf, subnormals, huge) */
    for (size_t i = 0; i + 8 <= size && i < 64; i += 8) {
        double v;
        memcpy(&v, data + i, 8);
        check_num(v);
        check_time(v);
    }
    return 0;
}
