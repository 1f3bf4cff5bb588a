/*
 * The OpenCL ICD loader, opened at run time (src/opencl/cl_api.h): libOpenCL.so.1, then
 * libOpenCL.so, or QBATCH_OPENCL_LIBRARY; once per process, kept open until exit.
 *
 * Each entry point is looked up in the process's global scope first, then in the opened
 * library: where the program itself links an OpenCL loader, or preloads a layer over one (an
 * LD_PRELOAD tracer, tests/cl_leak_shim.c), qbatch calls what a direct link would have called.
 * With QBATCH_OPENCL_LIBRARY set, the named library alone is used. The loader is opened
 * RTLD_GLOBAL, as a link would have put it in the global scope: such a layer finds the real
 * functions with dlsym(RTLD_NEXT, ...) only there.
 */
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>

#include "cl_internal.h"

#define QB_CL_LOADER_HINT                                                                      \
    "install an OpenCL ICD loader providing libOpenCL.so.1 (Debian/Ubuntu: apt install "      \
    "ocl-icd-libopencl1, and pocl-opencl-icd for a CPU device)"

qb_cl_api_table qb_cl_api;

static pthread_once_t load_once = PTHREAD_ONCE_INIT;
static int loaded;
static char load_msg[768];

static void load(void)
{
    const char *env = getenv("QBATCH_OPENCL_LIBRARY");
    int explicit_lib = env && *env;
    const char *names[2] = {explicit_lib ? env : "libOpenCL.so.1", explicit_lib ? NULL : "libOpenCL.so"};
    void *h = NULL;
    const char *lib = NULL;
    char first_error[400] = "";
    for (int k = 0; k < 2 && names[k] && !h; k++) {
        h = dlopen(names[k], RTLD_NOW | RTLD_GLOBAL);
        lib = names[k];
        if (!h && k == 0) {
            const char *e = dlerror();
            snprintf(first_error, sizeof first_error, "%s", e ? e : "unknown dlopen error");
        }
    }
    if (!h) {
        snprintf(load_msg, sizeof load_msg, "could not load the OpenCL ICD loader %s%s: %s; %s",
                 names[0], explicit_lib ? " (QBATCH_OPENCL_LIBRARY)" : " (nor libOpenCL.so)",
                 first_error, QB_CL_LOADER_HINT);
        return;
    }
#define QB_CL_RESOLVE(name)                                                                    \
    {                                                                                          \
        void *p = explicit_lib ? NULL : dlsym(RTLD_DEFAULT, "cl" #name);                       \
        if (!p) p = dlsym(h, "cl" #name);                                                      \
        if (!p) {                                                                              \
            snprintf(load_msg, sizeof load_msg,                                                \
                     "the OpenCL ICD loader %s lacks cl" #name " (OpenCL 1.2 is needed); %s",  \
                     lib, QB_CL_LOADER_HINT);                                                  \
            dlclose(h);                                                                        \
            return;                                                                            \
        }                                                                                      \
        qb_cl_api.name = (__typeof__(qb_cl_api.name))p;                                        \
    }
    QB_CL_FUNCTIONS(QB_CL_RESOLVE)
#undef QB_CL_RESOLVE
    loaded = 1;
}

int qb_cl_load(char *msg, size_t len)
{
    pthread_once(&load_once, load);
    if (!loaded && msg && len) snprintf(msg, len, "%s", load_msg);
    return loaded;
}
