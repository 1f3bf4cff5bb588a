/*
 * The OpenCL backend where the ICD loader cannot be used (src/opencl/loader.c): this program
 * links no OpenCL, and QBATCH_OPENCL_LIBRARY names a library that is missing (`missing`) or
 * has no OpenCL in it (`nosymbols`). OPENCL must report unavailable, context creation must say
 * why (libOpenCL.so.1, dlerror()'s words), and the CPU backends must work as ever.
 *
 *   test_opencl_loader missing|nosymbols
 */
#include <qbatch/qbatch.h>
#include <stdio.h>
#include <string.h>

static int failures;

static void check(int ok, const char *what, const char *detail)
{
    printf("%s - %s%s%s\n", ok ? "ok" : "FAILED", what, detail ? ": " : "", detail ? detail : "");
    if (!ok) failures++;
}

int main(int argc, char **argv)
{
    const char *mode = argc > 1 ? argv[1] : "missing";
    check(!qb_backend_available(QB_BACKEND_OPENCL), "qb_backend_available(OPENCL) is 0", NULL);
    check(qb_opencl_device_count() == 0, "qb_opencl_device_count() is 0", NULL);
    qb_options o = {.backend = QB_BACKEND_OPENCL};
    qb_context *c = NULL;
    qb_status st = qb_context_create(&o, &c);
    const char *msg = qb_last_error_global();
    check(st == QB_ERR_UNSUPPORTED && !c, "qb_context_create(OPENCL) is QB_ERR_UNSUPPORTED", msg);
    check(msg && strstr(msg, "libOpenCL.so.1"), "the message names libOpenCL.so.1", NULL);
    if (!strcmp(mode, "missing"))
        check(msg && strstr(msg, "cannot open shared object file"), "the message has dlerror()'s words", NULL);
    else
        check(msg && strstr(msg, "lacks clBuildProgram"), "the message names the missing entry point", NULL);
    qb_opencl_device_desc d;
    check(qb_opencl_device_info(0, &d) == QB_ERR_UNSUPPORTED, "qb_opencl_device_info(0) refused",
          qb_last_error_global());
    /* the CPU backends are untouched */
    const float x0 = 0, y0 = 0, z0 = 0, w0 = 1, t = 1;
    float x, y, z, w;
    qb_const_quat_soa q = {&x0, &y0, &z0, &w0};
    qb_quat_soa out = {&x, &y, &z, &w};
    check(qb_context_create(NULL, &c) == QB_OK && qb_slerp(c, q, q, &t, out, 1) == QB_OK && w == 1,
          "a CPU context works", NULL);
    qb_context_destroy(c);
    return failures ? 1 : 0;
}
