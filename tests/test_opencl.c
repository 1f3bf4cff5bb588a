/*
 * The OpenCL backend beyond checkasm's accuracy rows: failure behaviours, device choice,
 * concurrent calls, the cl_mem interop path and the timing stats.
 *
 *   test_opencl              everything that needs a device (skipped where none exists)
 *   test_opencl nodevice     OCL_ICD_VENDORS points at an empty folder: no platform
 *   test_opencl badcache     POCL_CACHE_DIR cannot be created: PoCL reports no device
 *   test_opencl badhome      no POCL_CACHE_DIR, HOME unusable: the same, from PoCL's default
 * (tests/meson.build sets the environment of each; POCL_CACHE_DIR points into the build tree.)
 */
#include <ctype.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <cmocka.h>

#include "qbatch/qbatch_opencl.h"
#include "support/qbt.h"

/* set when a case skips: the process then exits 77, which meson reports as SKIP */
static int g_skipped;

static void need_device(void)
{
    if (!qb_backend_available(QB_BACKEND_OPENCL)) {
        g_skipped = 1;
        print_message("no OpenCL device here (skipped)\n");
        skip();
    }
}

static qb_context *cl_ctx(qb_accuracy acc)
{
    qb_options o = {.backend = QB_BACKEND_OPENCL, .accuracy = acc};
    qb_context *c = NULL;
    qb_status st = qb_context_create(&o, &c);
    if (st != QB_OK) fail_msg("qb_context_create(opencl): %s: %s", qb_status_string(st), qb_last_error_global());
    return c;
}

static void assert_contains(const char *hay, const char *needle)
{
    if (!strstr(hay, needle)) fail_msg("message \"%s\" does not mention \"%s\"", hay, needle);
}

/* the CPU backends keep working whatever OpenCL's state */
static void cpu_still_works(void)
{
    const qbt_op *op = qbt_find_op("slerp");
    qbt_buffers b;
    assert_int_equal(qbt_alloc(&b, op, 100, 0), 0);
    qbt_fill_mixed(&b, 0, 3);
    qb_options o = {.backend = QB_BACKEND_SCALAR};
    qb_context *c;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    assert_int_equal(qbt_run(c, &b), QB_OK);
    qb_context_destroy(c);
    assert_int_equal(qb_context_create(NULL, &c), QB_OK); /* AUTO */
    assert_int_not_equal(qb_context_backend(c), QB_BACKEND_OPENCL);
    assert_int_equal(qbt_run(c, &b), QB_OK);
    qb_context_destroy(c);
    qbt_free(&b);
}

/* ---- failure modes (separate processes, environment set before the first OpenCL call) ---- */

static void test_no_device(void **state)
{
    (void)state;
    assert_int_equal(qb_backend_available(QB_BACKEND_OPENCL), 0);
    assert_int_equal(qb_opencl_device_count(), 0);
    qb_opencl_device_desc d;
    assert_int_not_equal(qb_opencl_device_info(0, &d), QB_OK);
    qb_options o = {.backend = QB_BACKEND_OPENCL};
    qb_context *c = (qb_context *)&o;
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_UNSUPPORTED);
    assert_null(c);
    const char *msg = qb_last_error_global();
    print_message("message: %s\n", msg);
    assert_contains(msg, "no OpenCL platform");
    assert_contains(msg, getenv("OCL_ICD_VENDORS"));
    assert_contains(msg, "pocl-opencl-icd");
    cpu_still_works();
}

/* PoCL without a usable cache folder: no device, and the message names POCL_CACHE_DIR */
static void test_bad_cache(void **state)
{
    (void)state;
    qb_options o = {.backend = QB_BACKEND_OPENCL};
    qb_context *c = NULL;
    qb_status st = qb_context_create(&o, &c);
    const char *msg = qb_last_error_global();
    if (st == QB_OK) {
        qb_context_destroy(c);
        print_message("a device was found anyway (another platform than PoCL?): skipped\n");
        g_skipped = 1;
        skip();
    }
    print_message("message: %s\n", msg);
    if (strstr(msg, "no OpenCL platform")) {
        print_message("no OpenCL platform at all here: skipped\n");
        g_skipped = 1;
        skip();
    }
    assert_int_equal(st, QB_ERR_UNSUPPORTED);
    assert_int_equal(qb_backend_available(QB_BACKEND_OPENCL), 0);
    assert_contains(msg, "POCL_CACHE_DIR");
    assert_contains(msg, "CL_DEVICE_NOT_FOUND");
    cpu_still_works();
}

/* ---- with a device ------------------------------------------------------------------------ */

static void test_listing(void **state)
{
    (void)state;
    need_device();
    int n = qb_opencl_device_count();
    assert_true(n >= 1);
    for (int i = 0; i < n; i++) {
        qb_opencl_device_desc d;
        assert_int_equal(qb_opencl_device_info(i, &d), QB_OK);
        print_message("device %d: %d/%d %s [%s] %s, %d CUs, float width %d, unified %d\n", i,
                      d.platform, d.device, d.device_name, d.device_type, d.version,
                      d.compute_units, d.preferred_float_width, d.host_unified_memory);
        assert_true(d.device_name[0] != 0);
        assert_true(d.compute_units >= 1);
    }
    qb_opencl_device_desc d;
    assert_int_equal(qb_opencl_device_info(-1, &d), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_opencl_device_info(n, &d), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_opencl_device_info(0, NULL), QB_ERR_INVALID_ARGUMENT);
}

static void test_create_basics(void **state)
{
    (void)state;
    need_device();
    unsetenv("QBATCH_BACKEND");
    qb_options o = {.backend = QB_BACKEND_OPENCL, .threads = 7}; /* threads: ignored */
    qb_context *c;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    assert_int_equal(qb_context_backend(c), QB_BACKEND_OPENCL);
    assert_non_null(qb_opencl_context(c));
    assert_non_null(qb_opencl_queue(c));
    assert_non_null(qb_opencl_device(c));
    qb_context_destroy(c);
    /* AUTO never picks OpenCL */
    assert_int_equal(qb_context_create(NULL, &c), QB_OK);
    assert_int_not_equal(qb_context_backend(c), QB_BACKEND_OPENCL);
    assert_null(qb_opencl_context(c));
    assert_null(qb_opencl_queue(c));
    qb_context_destroy(c);
}

static void device_name_of(qb_context *c, char *buf, size_t len)
{
    qb_opencl_stats st;
    assert_int_equal(qb_context_opencl_stats(c, &st), QB_OK);
    snprintf(buf, len, "%s", st.device_name);
}

static void test_select(void **state)
{
    (void)state;
    need_device();
    unsetenv("QBATCH_OPENCL_DEVICE");
    qb_opencl_device_desc d0;
    assert_int_equal(qb_opencl_device_info(0, &d0), QB_OK);
    char name[128];
    qb_context *c;

    /* by index */
    qb_options o = {.backend = QB_BACKEND_OPENCL, .opencl_use_index = 1,
                    .opencl_platform = d0.platform, .opencl_device = d0.device};
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    device_name_of(c, name, sizeof name);
    assert_string_equal(name, d0.device_name);
    qb_context_destroy(c);
    o.opencl_platform = 99;
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_INVALID_ARGUMENT);
    assert_contains(qb_last_error_global(), "no device 99/");
    assert_contains(qb_last_error_global(), d0.device_name); /* lists what exists */

    /* by name: a case-changed substring */
    char sub[8] = {0};
    for (int i = 0; i < 6 && d0.device_name[i]; i++) sub[i] = (char)toupper((unsigned char)d0.device_name[i]);
    qb_options on = {.backend = QB_BACKEND_OPENCL, .opencl_device_name = sub};
    assert_int_equal(qb_context_create(&on, &c), QB_OK);
    device_name_of(c, name, sizeof name);
    assert_non_null(strcasestr(name, sub));
    qb_context_destroy(c);
    on.opencl_device_name = "no-such-device-anywhere";
    assert_int_equal(qb_context_create(&on, &c), QB_ERR_INVALID_ARGUMENT);
    assert_contains(qb_last_error_global(), "no-such-device-anywhere");

    /* by QBATCH_OPENCL_DEVICE: "P/D" and a name; the options win over it */
    char pd[32];
    snprintf(pd, sizeof pd, "%d/%d", d0.platform, d0.device);
    setenv("QBATCH_OPENCL_DEVICE", pd, 1);
    qb_options oe = {.backend = QB_BACKEND_OPENCL};
    assert_int_equal(qb_context_create(&oe, &c), QB_OK);
    qb_context_destroy(c);
    setenv("QBATCH_OPENCL_DEVICE", sub, 1);
    assert_int_equal(qb_context_create(&oe, &c), QB_OK);
    qb_context_destroy(c);
    setenv("QBATCH_OPENCL_DEVICE", "no-such-device-anywhere", 1);
    assert_int_equal(qb_context_create(&oe, &c), QB_ERR_INVALID_ARGUMENT);
    assert_contains(qb_last_error_global(), "QBATCH_OPENCL_DEVICE");
    o.opencl_platform = d0.platform;
    assert_int_equal(qb_context_create(&o, &c), QB_OK); /* opencl_use_index first */
    qb_context_destroy(c);
    unsetenv("QBATCH_OPENCL_DEVICE");
}

static void test_build_failure(void **state)
{
    (void)state;
    need_device();
    setenv("QBATCH_OPENCL_EXTRA_SOURCE", "__kernel void broken(void) { this is not OpenCL C; }\n", 1);
    qb_options o = {.backend = QB_BACKEND_OPENCL};
    qb_context *c = (qb_context *)&o;
    qb_status st = qb_context_create(&o, &c);
    unsetenv("QBATCH_OPENCL_EXTRA_SOURCE");
    assert_int_equal(st, QB_ERR_OPENCL);
    assert_null(c);
    const char *msg = qb_last_error_global();
    print_message("message: %.300s...\n", msg);
    assert_contains(msg, "clBuildProgram");
    assert_contains(msg, "CL_BUILD_PROGRAM_FAILURE");
    assert_contains(msg, "build log");
    /* and a normal context still builds afterwards */
    c = cl_ctx(QB_ACCURACY_HIGH);
    qb_context_destroy(c);
}

/* ---- concurrent calls on one context ------------------------------------------------------ */

#define CT_THREADS 4
#define CT_N 30011
#define CT_ITERS 12

typedef struct {
    qb_context *ctx;
    qbt_buffers *ref;
    int failures;
} ct_arg;

static void *ct_worker(void *p)
{
    ct_arg *a = p;
    qbt_buffers b;
    if (qbt_alloc(&b, a->ref->op, CT_N, 1)) return a->failures = 1, NULL;
    for (int k = 0; k < a->ref->op->n_in; k++)
        memcpy(b.in[k], a->ref->in[k], CT_N * (size_t)a->ref->op->in_stride[k] * sizeof(float));
    for (int it = 0; it < CT_ITERS; it++) {
        for (int k = 0; k < b.op->n_out; k++) memset(b.out[k], 0, CT_N * (size_t)b.op->out_stride[k] * 4);
        if (qbt_run(a->ctx, &b) != QB_OK) a->failures++;
        for (int k = 0; k < b.op->n_out; k++)
            if (memcmp(b.out[k], a->ref->out[k], CT_N * (size_t)b.op->out_stride[k] * 4)) a->failures++;
    }
    qbt_free(&b);
    return NULL;
}

static void test_threads(void **state)
{
    (void)state;
    need_device();
    qb_context *c = cl_ctx(QB_ACCURACY_HIGH);
    const char *ops[] = {"slerp", "rotate_aos"};
    for (int o = 0; o < 2; o++) {
        qbt_buffers ref;
        assert_int_equal(qbt_alloc(&ref, qbt_find_op(ops[o]), CT_N, 0), 0);
        qbt_fill_mixed(&ref, 0, 11 + (uint64_t)o);
        assert_int_equal(qbt_run(c, &ref), QB_OK);
        pthread_t th[CT_THREADS];
        ct_arg args[CT_THREADS];
        for (int i = 0; i < CT_THREADS; i++) {
            args[i] = (ct_arg){c, &ref, 0};
            assert_int_equal(pthread_create(&th[i], NULL, ct_worker, &args[i]), 0);
        }
        int bad = 0;
        for (int i = 0; i < CT_THREADS; i++) pthread_join(th[i], NULL), bad += args[i].failures;
        qbt_free(&ref);
        if (bad) fail_msg("%s: %d failures in %d threads x %d calls on one context", ops[o], bad,
                          CT_THREADS, CT_ITERS);
    }
    qb_context_destroy(c);
}

/* ---- cl_mem interop ----------------------------------------------------------------------- */

static cl_mem upload(qb_context *c, const float *p, size_t floats)
{
    cl_int err;
    cl_mem m = clCreateBuffer(qb_opencl_context(c), CL_MEM_READ_WRITE, floats * sizeof(float), NULL, &err);
    assert_int_equal(err, CL_SUCCESS);
    if (p) {
        err = clEnqueueWriteBuffer(qb_opencl_queue(c), m, CL_TRUE, 0, floats * sizeof(float), p, 0, NULL, NULL);
        assert_int_equal(err, CL_SUCCESS);
    }
    return m;
}

static void download(qb_context *c, cl_mem m, float *p, size_t floats)
{
    assert_int_equal(clEnqueueReadBuffer(qb_opencl_queue(c), m, CL_TRUE, 0, floats * sizeof(float),
                                         p, 0, NULL, NULL), CL_SUCCESS);
}

static void test_interop(void **state)
{
    (void)state;
    need_device();
    for (int acc = 0; acc < 2; acc++) {
        qb_context *c = cl_ctx((qb_accuracy)acc);
        const size_t n = 10007;
        /* slerp SoA: host call and cl_mem call, bit-identical */
        qbt_buffers h;
        assert_int_equal(qbt_alloc(&h, qbt_find_op("slerp"), n, 0), 0);
        qbt_fill_mixed(&h, 0, 5);
        assert_int_equal(qbt_run(c, &h), QB_OK);
        cl_mem in[9], out[4];
        for (int k = 0; k < 9; k++) in[k] = upload(c, h.in[k], n);
        for (int k = 0; k < 4; k++) out[k] = upload(c, NULL, n);
        qb_cl_quat_soa q0 = {in[0], in[1], in[2], in[3]}, q1 = {in[4], in[5], in[6], in[7]};
        qb_cl_quat_soa qo = {out[0], out[1], out[2], out[3]};
        assert_int_equal(qb_slerp_cl(c, q0, q1, in[8], qo, n), QB_OK);
        float *got = malloc(n * sizeof(float));
        for (int k = 0; k < 4; k++) {
            download(c, out[k], got, n);
            assert_memory_equal(got, h.out[k], n * sizeof(float));
        }
        qb_opencl_stats st;
        assert_int_equal(qb_context_opencl_stats(c, &st), QB_OK);
        assert_true(st.last_kernel_seconds > 0);
        /* in place on the device: out = q0 */
        assert_int_equal(qb_slerp_cl(c, q0, q1, in[8], q0, n), QB_OK);
        for (int k = 0; k < 4; k++) {
            download(c, in[k], got, n);
            assert_memory_equal(got, h.out[k], n * sizeof(float));
        }
        /* errors: NULL, too small, n == 0 */
        qb_cl_quat_soa bad = qo;
        bad.z = NULL;
        assert_int_equal(qb_slerp_cl(c, q0, q1, in[8], bad, n), QB_ERR_INVALID_ARGUMENT);
        assert_contains(qb_context_last_error(c), "out.z is NULL");
        assert_int_equal(qb_slerp_cl(c, q0, q1, in[8], qo, n + 1), QB_ERR_INVALID_ARGUMENT);
        assert_contains(qb_context_last_error(c), "bytes");
        bad = qo;
        bad.y = bad.x;
        assert_int_equal(qb_slerp_cl(c, q0, q1, in[8], bad, n), QB_ERR_INVALID_ARGUMENT);
        assert_int_equal(qb_slerp_cl(c, q0, q1, in[8], qo, 0), QB_OK);
        for (int k = 0; k < 9; k++) clReleaseMemObject(in[k]);
        for (int k = 0; k < 4; k++) clReleaseMemObject(out[k]);
        free(got);
        qbt_free(&h);

        /* rotate AoS */
        assert_int_equal(qbt_alloc(&h, qbt_find_op("rotate_aos"), n, 0), 0);
        qbt_fill_mixed(&h, 0, 6);
        assert_int_equal(qbt_run(c, &h), QB_OK);
        cl_mem q = upload(c, h.in[0], 4 * n), p = upload(c, h.in[1], 3 * n), o = upload(c, NULL, 3 * n);
        assert_int_equal(qb_rotate_aos_cl(c, q, p, o, n), QB_OK);
        got = malloc(3 * n * sizeof(float));
        download(c, o, got, 3 * n);
        assert_memory_equal(got, h.out[0], 3 * n * sizeof(float));
        free(got);
        clReleaseMemObject(q), clReleaseMemObject(p), clReleaseMemObject(o);
        qbt_free(&h);
        qb_context_destroy(c);
    }
    /* a CPU context has no OpenCL state */
    qb_options o = {.backend = QB_BACKEND_SCALAR};
    qb_context *c;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    qb_cl_quat_soa z = {0};
    assert_int_equal(qb_slerp_cl(c, z, z, NULL, z, 1), QB_ERR_UNSUPPORTED);
    qb_context_destroy(c);
}

/* check_inputs on device data */
static void test_interop_checks(void **state)
{
    (void)state;
    need_device();
    qb_options o = {.backend = QB_BACKEND_OPENCL, .check_inputs = 1};
    qb_context *c;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    float q[4 * 3] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 2}; /* element 2 is not unit */
    float p[3 * 3] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    cl_mem mq = upload(c, q, 12), mp = upload(c, p, 9), mo = upload(c, NULL, 9);
    assert_int_equal(qb_rotate_aos_cl(c, mq, mp, mo, 2), QB_OK);
    assert_int_equal(qb_rotate_aos_cl(c, mq, mp, mo, 3), QB_ERR_INVALID_INPUT);
    assert_contains(qb_context_last_error(c), "element 2");
    clReleaseMemObject(mq), clReleaseMemObject(mp), clReleaseMemObject(mo);
    qb_context_destroy(c);
}

static void test_stats(void **state)
{
    (void)state;
    need_device();
    qb_context *c = cl_ctx(QB_ACCURACY_HIGH);
    qb_opencl_stats st;
    assert_int_equal(qb_context_opencl_stats(c, &st), QB_OK);
    assert_true(st.build_seconds > 0);
    assert_true(st.device_name[0] != 0);
    print_message("build %.3f s (%s)\n", st.build_seconds, st.build_cached ? "cached" : "compiled");
    qbt_buffers b;
    assert_int_equal(qbt_alloc(&b, qbt_find_op("rotate"), 200000, 0), 0);
    qbt_fill_mixed(&b, 0, 9);
    assert_int_equal(qbt_run(c, &b), QB_OK);
    assert_int_equal(qb_context_opencl_stats(c, &st), QB_OK);
    print_message("kernel %.6f s, total %.6f s\n", st.last_kernel_seconds, st.last_total_seconds);
    assert_true(st.last_kernel_seconds > 0);
    assert_true(st.last_total_seconds >= st.last_kernel_seconds);
    qbt_free(&b);
    assert_int_equal(qb_context_opencl_stats(c, NULL), QB_ERR_INVALID_ARGUMENT);
    qb_context_destroy(c);
    qb_options o = {.backend = QB_BACKEND_SCALAR};
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    assert_int_equal(qb_context_opencl_stats(c, &st), QB_ERR_UNSUPPORTED);
    qb_context_destroy(c);
}

/* host-array calls on unaligned pointers and in place */
static void test_in_place(void **state)
{
    (void)state;
    need_device();
    qb_context *c = cl_ctx(QB_ACCURACY_HIGH);
    qbt_buffers b;
    const size_t n = 777;
    assert_int_equal(qbt_alloc(&b, qbt_find_op("quat_normalize"), n, 3), 0);
    qbt_fill_mixed(&b, 0, 21);
    assert_int_equal(qbt_run(c, &b), QB_OK);
    qb_quat_soa io = {b.in[0], b.in[1], b.in[2], b.in[3]};
    qb_const_quat_soa ci = {b.in[0], b.in[1], b.in[2], b.in[3]};
    assert_int_equal(qb_quat_normalize(c, ci, io, n), QB_OK);
    for (int k = 0; k < 4; k++) assert_memory_equal(b.in[k], b.out[k], n * sizeof(float));
    qbt_free(&b);
    qb_context_destroy(c);
}

/* calls large enough for streaming stores give the same bits as small calls (aligned or not) */
static void test_streaming(void **state)
{
    (void)state;
    need_device();
    qb_context *c = cl_ctx(QB_ACCURACY_HIGH);
    const char *ops[] = {"slerp", "rotate_aos"};
    const size_t n = 1500007, piece = 4099;
    for (int o = 0; o < 2; o++)
        for (int skew = 0; skew <= 1; skew++) {
            const qbt_op *op = qbt_find_op(ops[o]);
            qbt_buffers big, sm;
            assert_int_equal(qbt_alloc(&big, op, n, skew), 0);
            assert_int_equal(qbt_alloc(&sm, op, piece, 0), 0);
            qbt_fill_mixed(&big, 0, 77);
            assert_int_equal(qbt_run(c, &big), QB_OK);
            size_t starts[] = {0, n / 2 + 3, n - piece};
            for (int p = 0; p < 3; p++) {
                for (int k = 0; k < op->n_in; k++)
                    memcpy(sm.in[k], big.in[k] + starts[p] * (size_t)op->in_stride[k],
                           piece * (size_t)op->in_stride[k] * sizeof(float));
                assert_int_equal(qbt_run(c, &sm), QB_OK);
                for (int k = 0; k < op->n_out; k++)
                    if (memcmp(sm.out[k], big.out[k] + starts[p] * (size_t)op->out_stride[k],
                               piece * (size_t)op->out_stride[k] * sizeof(float)))
                        fail_msg("%s (skew %d): a call of %zu differs from calls of %zu at %zu",
                                 ops[o], skew, n, piece, starts[p]);
            }
            qbt_free(&big), qbt_free(&sm);
        }
    qb_context_destroy(c);
}

int main(int argc, char **argv)
{
    const char *mode = argc > 1 ? argv[1] : "";
    if (!strcmp(mode, "nodevice")) {
        const char *v = getenv("OCL_ICD_VENDORS");
        if (!v || !*v) {
            fprintf(stderr, "test_opencl nodevice: set OCL_ICD_VENDORS to an empty folder\n");
            return 2;
        }
        mkdir(v, 0700); /* the empty vendors folder (it may exist already) */
        const struct CMUnitTest t[] = {cmocka_unit_test(test_no_device)};
        return cmocka_run_group_tests_name("opencl-no-device", t, NULL, NULL);
    }
    if (!strcmp(mode, "badcache") || !strcmp(mode, "badhome")) {
        if (!strcmp(mode, "badhome")) {
            /* before any OpenCL call: PoCL reads these when its platform starts */
            unsetenv("POCL_CACHE_DIR");
            unsetenv("XDG_CACHE_HOME");
            setenv("HOME", "/dev/null", 1);
        }
        const struct CMUnitTest t[] = {cmocka_unit_test(test_bad_cache)};
        int rc = cmocka_run_group_tests_name(mode, t, NULL, NULL);
        return g_skipped ? 77 : rc; /* one case: a skip is the whole result (cmocka counts it) */
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_listing),      cmocka_unit_test(test_create_basics),
        cmocka_unit_test(test_select),       cmocka_unit_test(test_build_failure),
        cmocka_unit_test(test_threads),      cmocka_unit_test(test_interop),
        cmocka_unit_test(test_interop_checks), cmocka_unit_test(test_stats),
        cmocka_unit_test(test_in_place),     cmocka_unit_test(test_streaming),
    };
    int have = qb_backend_available(QB_BACKEND_OPENCL);
    int rc = cmocka_run_group_tests_name("opencl", tests, NULL, NULL);
    return have ? rc : 77; /* no device: every case skipped, and meson says SKIP, not OK */
}
