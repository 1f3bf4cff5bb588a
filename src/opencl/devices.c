/*
 * OpenCL devices: enumeration over every platform, the availability probe, the choice of a
 * device (options, QBATCH_OPENCL_DEVICE, CPU first) and the public device listing; plus the
 * diagnosis of "no device", PoCL's unusable kernel cache folder included.
 */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cl_internal.h"

#define QB_INSTALL_HINT                                                                        \
    "for PoCL's CPU device install it (Debian/Ubuntu: apt install pocl-opencl-icd; other "    \
    "systems: your distribution's pocl package), or install your GPU vendor's OpenCL driver"

static int icontains(const char *hay, const char *needle)
{
    size_t n = strlen(needle);
    if (!n) return 0;
    for (; *hay; hay++) {
        size_t i = 0;
        while (i < n && hay[i] && tolower((unsigned char)hay[i]) == tolower((unsigned char)needle[i]))
            i++;
        if (i == n) return 1;
    }
    return 0;
}

/* A string property, truncated to fit (a too small buffer is an error to clGet*Info). */
static void dev_str(cl_device_id d, cl_device_info what, char *buf, size_t len)
{
    size_t need = 0;
    buf[0] = 0;
    if (clGetDeviceInfo(d, what, 0, NULL, &need) != CL_SUCCESS || need == 0) return;
    char *tmp = malloc(need + 1);
    if (!tmp) return;
    if (clGetDeviceInfo(d, what, need, tmp, NULL) == CL_SUCCESS) {
        tmp[need] = 0;
        snprintf(buf, len, "%s", tmp);
    }
    free(tmp);
}

static void plat_str(cl_platform_id p, cl_platform_info what, char *buf, size_t len)
{
    size_t need = 0;
    buf[0] = 0;
    if (clGetPlatformInfo(p, what, 0, NULL, &need) != CL_SUCCESS || need == 0) return;
    char *tmp = malloc(need + 1);
    if (!tmp) return;
    if (clGetPlatformInfo(p, what, need, tmp, NULL) == CL_SUCCESS) {
        tmp[need] = 0;
        snprintf(buf, len, "%s", tmp);
    }
    free(tmp);
}

int qb_cl_is_pocl(cl_platform_id p)
{
    char name[256];
    plat_str(p, CL_PLATFORM_NAME, name, sizeof name);
    return icontains(name, "Portable Computing Language") || icontains(name, "pocl");
}

/* PoCL 3.x: POCL_CACHE_DIR, else $XDG_CACHE_HOME/pocl/kcache, else $HOME/.cache/pocl/kcache,
 * else a folder in the temporary directory. */
void qb_cl_pocl_cache_dir(char *buf, size_t len)
{
    const char *e = getenv("POCL_CACHE_DIR");
    if (e && *e) {
        snprintf(buf, len, "%s", e);
        return;
    }
    e = getenv("XDG_CACHE_HOME");
    if (e && *e) {
        snprintf(buf, len, "%s/pocl/kcache", e);
        return;
    }
    e = getenv("HOME");
    if (e && *e) {
        snprintf(buf, len, "%s/.cache/pocl/kcache", e);
        return;
    }
    e = getenv("TMPDIR");
    snprintf(buf, len, "%s/pocl/kcache", e && *e ? e : "/tmp");
}

/* mkdir -p; 0 or an errno */
static int mkdirs(const char *path)
{
    char tmp[1024];
    if (snprintf(tmp, sizeof tmp, "%s", path) >= (int)sizeof tmp) return ENAMETOOLONG;
    for (char *p = tmp + 1; *p; p++) {
        if (*p != '/') continue;
        *p = 0;
        if (mkdir(tmp, 0700) != 0 && errno != EEXIST) return errno;
        *p = '/';
    }
    if (mkdir(tmp, 0700) != 0 && errno != EEXIST) return errno;
    struct stat st;
    if (stat(tmp, &st) != 0) return errno;
    if (!S_ISDIR(st.st_mode)) return ENOTDIR;
    if (access(tmp, W_OK | X_OK) != 0) return errno;
    return 0;
}

void qb_cl_pocl_cache_problem(char *buf, size_t len)
{
    char dir[1024];
    buf[0] = 0;
    qb_cl_pocl_cache_dir(dir, sizeof dir);
    int e = mkdirs(dir);
    if (!e) return;
    const char *set = getenv("POCL_CACHE_DIR");
    snprintf(buf, len,
             "PoCL cannot create or write its kernel cache folder %s (%s)%s, and then reports no "
             "device; set POCL_CACHE_DIR to a folder you can write (e.g. export "
             "POCL_CACHE_DIR=$HOME/.cache/pocl, or a folder in your build tree)",
             dir, strerror(e), set && *set ? ", set by POCL_CACHE_DIR" : "");
}

void qb_cl_list_free(qb_cl_devlist *l)
{
    free(l->devs);
    l->devs = NULL;
    l->count = 0;
}

static qb_status list_devices(qb_cl_devlist *out, char *msg, size_t len)
{
    out->devs = NULL, out->count = 0;
    msg[0] = 0;
    if (!qb_cl_load(msg, len)) return QB_ERR_UNSUPPORTED; /* no ICD loader (loader.c) */
    cl_uint np = 0;
    cl_int err = clGetPlatformIDs(0, NULL, &np);
    if (err == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (err == CL_SUCCESS && np == 0)) {
        const char *v = getenv("OCL_ICD_VENDORS");
        snprintf(msg, len,
                 "no OpenCL platform found (clGetPlatformIDs: %s): the ICD loader found no "
                 "usable vendor file (*.icd) in %s%s; %s",
                 err == CL_SUCCESS ? "0 platforms" : qb_cl_error_name(err),
                 v && *v ? v : "/etc/OpenCL/vendors", v && *v ? " (set by OCL_ICD_VENDORS)" : "",
                 QB_INSTALL_HINT);
        return QB_ERR_UNSUPPORTED;
    }
    if (err != CL_SUCCESS) {
        snprintf(msg, len, "OpenCL: clGetPlatformIDs failed: %s (%d)", qb_cl_error_name(err), (int)err);
        return QB_ERR_OPENCL;
    }
    cl_platform_id *plats = calloc(np, sizeof *plats);
    if (!plats) return snprintf(msg, len, "out of memory listing OpenCL platforms"), QB_ERR_OUT_OF_MEMORY;
    err = clGetPlatformIDs(np, plats, NULL);
    if (err != CL_SUCCESS) {
        free(plats);
        snprintf(msg, len, "OpenCL: clGetPlatformIDs failed: %s (%d)", qb_cl_error_name(err), (int)err);
        return QB_ERR_OPENCL;
    }
    char empty[768] = "";
    size_t el = 0;
    int pocl_empty = 0;
    for (cl_uint p = 0; p < np; p++) {
        char pname[128];
        plat_str(plats[p], CL_PLATFORM_NAME, pname, sizeof pname);
        cl_uint nd = 0;
        err = clGetDeviceIDs(plats[p], CL_DEVICE_TYPE_ALL, 0, NULL, &nd);
        if (err == CL_DEVICE_NOT_FOUND || (err == CL_SUCCESS && nd == 0)) {
            if (el < sizeof empty)
                el += (size_t)snprintf(empty + el, sizeof empty - el, "%splatform %u (%s)",
                                       el ? ", " : "", p, pname);
            if (qb_cl_is_pocl(plats[p])) pocl_empty = 1;
            continue;
        }
        if (err != CL_SUCCESS) {
            free(plats);
            free(out->devs);
            out->devs = NULL, out->count = 0;
            snprintf(msg, len, "OpenCL: clGetDeviceIDs failed on platform %u (%s): %s (%d)", p,
                     pname, qb_cl_error_name(err), (int)err);
            return QB_ERR_OPENCL;
        }
        cl_device_id *ids = calloc(nd, sizeof *ids);
        qb_cl_dev *grown = realloc(out->devs, (size_t)(out->count + (int)nd) * sizeof *grown);
        if (!ids || !grown) {
            free(ids);
            free(grown ? grown : out->devs);
            free(plats);
            out->devs = NULL, out->count = 0;
            snprintf(msg, len, "out of memory listing OpenCL devices");
            return QB_ERR_OUT_OF_MEMORY;
        }
        out->devs = grown;
        err = clGetDeviceIDs(plats[p], CL_DEVICE_TYPE_ALL, nd, ids, NULL);
        if (err != CL_SUCCESS) nd = 0;
        for (cl_uint d = 0; d < nd; d++) {
            qb_cl_dev *x = &out->devs[out->count++];
            memset(x, 0, sizeof *x);
            x->platform = plats[p], x->device = ids[d], x->p = (int)p, x->d = (int)d;
            clGetDeviceInfo(ids[d], CL_DEVICE_TYPE, sizeof x->type, &x->type, NULL);
            dev_str(ids[d], CL_DEVICE_NAME, x->name, sizeof x->name);
            snprintf(x->platform_name, sizeof x->platform_name, "%s", pname);
        }
        free(ids);
    }
    free(plats);
    if (out->count > 0) return QB_OK;
    char cache[768] = "";
    if (pocl_empty) qb_cl_pocl_cache_problem(cache, sizeof cache);
    if (cache[0])
        snprintf(msg, len, "no OpenCL device found (clGetDeviceIDs: CL_DEVICE_NOT_FOUND on %s): %s",
                 empty, cache);
    else
        snprintf(msg, len,
                 "no OpenCL device found (clGetDeviceIDs: CL_DEVICE_NOT_FOUND on %s)%s; %s", empty,
                 pocl_empty ? "; POCL_DEBUG=all clinfo shows why PoCL has none" : "",
                 QB_INSTALL_HINT);
    return QB_ERR_UNSUPPORTED;
}

/* Serialised: ICDs enumerate their devices with process-wide state (PoCL's hwloc topology
 * load), and two threads creating OpenCL contexts at once crash inside it. */
qb_status qb_cl_list(qb_cl_devlist *out, char *msg, size_t len)
{
    static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
    pthread_mutex_lock(&lock);
    qb_status st = list_devices(out, msg, len);
    pthread_mutex_unlock(&lock);
    return st;
}

/* ---- the probe and the public listing --------------------------------------------------- */

static pthread_once_t probe_once = PTHREAD_ONCE_INIT;
static int probe_count;

static void probe(void)
{
    qb_cl_devlist l;
    char msg[1024];
    if (qb_cl_list(&l, msg, sizeof msg) == QB_OK) probe_count = l.count;
    qb_cl_list_free(&l);
}

int qb_opencl_available(void)
{
    pthread_once(&probe_once, probe);
    return probe_count > 0;
}

int qb_opencl_device_count(void)
{
    qb_cl_devlist l;
    char msg[1024];
    int n = qb_cl_list(&l, msg, sizeof msg) == QB_OK ? l.count : 0;
    qb_cl_list_free(&l);
    return n;
}

static const char *type_name(cl_device_type t)
{
    if (t & CL_DEVICE_TYPE_GPU) return "GPU";
    if (t & CL_DEVICE_TYPE_CPU) return "CPU";
    if (t & CL_DEVICE_TYPE_ACCELERATOR) return "ACCELERATOR";
    return "OTHER";
}

static void describe(const qb_cl_dev *x, qb_opencl_device_desc *o)
{
    memset(o, 0, sizeof *o);
    o->platform = x->p, o->device = x->d;
    snprintf(o->platform_name, sizeof o->platform_name, "%s", x->platform_name);
    snprintf(o->device_name, sizeof o->device_name, "%s", x->name);
    snprintf(o->device_type, sizeof o->device_type, "%s", type_name(x->type));
    dev_str(x->device, CL_DEVICE_VERSION, o->version, sizeof o->version);
    cl_uint u = 0;
    if (clGetDeviceInfo(x->device, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof u, &u, NULL) == CL_SUCCESS)
        o->compute_units = (int)u;
    u = 0;
    if (clGetDeviceInfo(x->device, CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT, sizeof u, &u, NULL) == CL_SUCCESS)
        o->preferred_float_width = (int)u;
    cl_ulong g = 0;
    if (clGetDeviceInfo(x->device, CL_DEVICE_GLOBAL_MEM_SIZE, sizeof g, &g, NULL) == CL_SUCCESS)
        o->global_mem_bytes = (size_t)g;
    cl_bool hum = CL_FALSE;
    if (clGetDeviceInfo(x->device, CL_DEVICE_HOST_UNIFIED_MEMORY, sizeof hum, &hum, NULL) == CL_SUCCESS)
        o->host_unified_memory = hum == CL_TRUE;
}

qb_status qb_opencl_device_info(int index, qb_opencl_device_desc *out)
{
    if (!out) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_opencl_device_info: out is NULL");
    qb_cl_devlist l;
    char msg[1024];
    qb_status st = qb_cl_list(&l, msg, sizeof msg);
    if (st != QB_OK) return qb_fail(NULL, st, "qb_opencl_device_info(%d): %s", index, msg);
    if (index < 0 || index >= l.count) {
        int c = l.count;
        qb_cl_list_free(&l);
        return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT,
                       "qb_opencl_device_info(%d): index out of range, %d device(s)", index, c);
    }
    describe(&l.devs[index], out);
    qb_cl_list_free(&l);
    return QB_OK;
}

/* ---- the choice of a device ---------------------------------------------------------------- */

static void list_names(const qb_cl_devlist *l, char *buf, size_t len)
{
    size_t k = 0;
    buf[0] = 0;
    for (int i = 0; i < l->count && k < len; i++)
        k += (size_t)snprintf(buf + k, len - k, "%s%d/%d %s (%s)", i ? ", " : "", l->devs[i].p,
                              l->devs[i].d, l->devs[i].name, type_name(l->devs[i].type));
}

static int find_index(const qb_cl_devlist *l, int p, int d)
{
    for (int i = 0; i < l->count; i++)
        if (l->devs[i].p == p && l->devs[i].d == d) return i;
    return -1;
}

static int find_name(const qb_cl_devlist *l, const char *s)
{
    for (int i = 0; i < l->count; i++)
        if (icontains(l->devs[i].name, s)) return i;
    return -1;
}

/* "P/D" (two integers) or NULL */
static int parse_pair(const char *s, int *p, int *d)
{
    char *e;
    long a = strtol(s, &e, 10);
    if (e == s || *e != '/') return 0;
    const char *s2 = e + 1;
    long b = strtol(s2, &e, 10);
    if (e == s2 || *e) return 0;
    if (a < 0 || b < 0 || a > 1000000 || b > 1000000) return 0;
    *p = (int)a, *d = (int)b;
    return 1;
}

qb_status qb_cl_select(qb_context *ctx, const qb_options *o, qb_cl_dev *out)
{
    qb_cl_devlist l;
    char msg[1024], names[700];
    qb_status st = qb_cl_list(&l, msg, sizeof msg);
    if (st != QB_OK) return qb_fail(ctx, st, "OpenCL backend: %s", msg);
    list_names(&l, names, sizeof names);
    int i = -1;
    const char *env = getenv("QBATCH_OPENCL_DEVICE");
    if (o->opencl_use_index) {
        i = find_index(&l, o->opencl_platform, o->opencl_device);
        if (i < 0) {
            qb_cl_list_free(&l);
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           "OpenCL backend: no device %d/%d (opencl_platform/opencl_device); "
                           "devices found: %s", o->opencl_platform, o->opencl_device, names);
        }
    } else if (o->opencl_device_name && *o->opencl_device_name) {
        i = find_name(&l, o->opencl_device_name);
        if (i < 0) {
            qb_cl_list_free(&l);
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           "OpenCL backend: no device name contains \"%s\" (opencl_device_name); "
                           "devices found: %s", o->opencl_device_name, names);
        }
    } else if (env && *env) {
        int p, d;
        i = parse_pair(env, &p, &d) ? find_index(&l, p, d) : find_name(&l, env);
        if (i < 0) {
            qb_cl_list_free(&l);
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           "OpenCL backend: QBATCH_OPENCL_DEVICE=%s matches no device (use "
                           "\"P/D\" indices or a part of the name); devices found: %s", env, names);
        }
    } else {
        for (int k = 0; k < l.count && i < 0; k++)
            if (l.devs[k].type & CL_DEVICE_TYPE_CPU) i = k;
        if (i < 0) i = 0;
    }
    *out = l.devs[i];
    qb_cl_list_free(&l);
    return QB_OK;
}
