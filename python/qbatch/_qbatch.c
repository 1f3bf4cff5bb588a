/*
 * qbatch._qbatch: the CPython and numpy binding of qbatch (python/qbatch/__init__.py is its
 * public face). Every operation is an element-wise map over a batch of items (a (4,)
 * quaternion, a (3,) point, a (3, 3) matrix, a scalar): the inputs' leading "batch" axes
 * broadcast as numpy's do, float32 C-contiguous inputs are read in place (anything else is
 * converted once), results are float32, and the library runs with the GIL released.
 *
 * slerp, nlerp and rotate call the library's AoS entry points directly; the operations that
 * only have SoA forms (quat_mul, the conversions, normalize, conjugate, the rotation vectors,
 * interp_lie, the Euler angles) run over L1-sized chunks
 * transposed into SoA scratch, so one call is still one pass over the data.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qbatch/qbatch.h"
#include "outfile.h"
#include "tum.h"

#define MAX_IN 3
#define MAX_ND NPY_MAXDIMS

static PyObject *Error;            /* qbatch.Error(RuntimeError): OpenCL and other failures */
static PyObject *UnavailableError; /* qbatch.UnavailableError(qbatch.Error): backend not here */

/* ---------------------------------------------------------------------------------------- */
/* Contexts                                                                                   */

typedef struct {
    PyObject_HEAD
    qb_context *ctx[2]; /* [qb_accuracy]: the context's own accuracy first, the other lazily */
    qb_options opts;
    int accuracy;       /* the context's default qb_accuracy */
    int ready;          /* __init__ succeeded (contexts are never re-initialised: calls on
                           other threads may be running on them) */
} ContextObject;

static PyTypeObject ContextType;
static ContextObject *default_ctx;

static const char *accuracy_names[2] = {"high", "fast"};

/* Sets an exception from C text that may not be valid UTF-8 (file names, cut lines). */
static void set_error_text(PyObject *type, const char *msg)
{
    PyObject *u = PyUnicode_DecodeUTF8(msg, (Py_ssize_t)strlen(msg), "replace");
    if (u) PyErr_SetObject(type, u), Py_DECREF(u);
}

/* Maps a library status to a Python exception with the library's message. */
static PyObject *raise_status(qb_status st, const char *msg)
{
    PyObject *type = st == QB_ERR_INVALID_ARGUMENT || st == QB_ERR_INVALID_INPUT ? PyExc_ValueError
                     : st == QB_ERR_OUT_OF_MEMORY                               ? PyExc_MemoryError
                     : st == QB_ERR_UNSUPPORTED                                 ? UnavailableError
                                                                                : Error;
    char text[1200];
    snprintf(text, sizeof text, "%s: %s", qb_status_string(st), msg && *msg ? msg : "(no detail)");
    set_error_text(type, text);
    return NULL;
}

static int parse_accuracy(PyObject *o, int *out)
{
    if (o == NULL || o == Py_None) return 0;
    const char *s = PyUnicode_Check(o) ? PyUnicode_AsUTF8(o) : NULL;
    if (s && !strcmp(s, "high")) return *out = QB_ACCURACY_HIGH, 0;
    if (s && !strcmp(s, "fast")) return *out = QB_ACCURACY_FAST, 0;
    PyErr_SetString(PyExc_ValueError, "accuracy: expected 'high' or 'fast'");
    return -1;
}

static int Context_init(ContextObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"backend", "accuracy", "threads", "check_inputs", "unit_tolerance", NULL};
    const char *backend = "auto";
    PyObject *acc = NULL;
    int threads = 1, check = 1;
    double tol = 0;
    if (self->ready) {
        PyErr_SetString(PyExc_TypeError, "Context: already initialised (make a new Context instead)");
        return -1;
    }
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|sOipd:Context", kwlist, &backend, &acc, &threads, &check,
                                     &tol))
        return -1;
    int a = QB_ACCURACY_HIGH;
    if (parse_accuracy(acc, &a)) return -1;
    int b = qb_backend_from_name(backend);
    if (b < 0) {
        PyErr_Format(PyExc_ValueError, "backend '%s': expected auto, scalar, sse41, avx2, avx512 or opencl",
                     backend);
        return -1;
    }
    if (threads < QB_THREADS_ALL) {
        PyErr_Format(PyExc_ValueError, "threads %d: expected 1 or more, 0 (one), or -1 (every core)", threads);
        return -1;
    }
    if (!(tol >= 0) || !(tol < 1) || (tol > 0 && (float)tol < 1.1754944e-38f)) {
        PyErr_SetString(PyExc_ValueError,
                        "unit_tolerance: expected 0 (the default, 1e-3) or a float32 value in (0, 1)");
        return -1;
    }
    qb_options o = {.backend = (qb_backend)b, .accuracy = (qb_accuracy)a, .threads = threads,
                    .check_inputs = check, .unit_tolerance = (float)tol};
    qb_context *made = NULL;
    qb_status st;
    Py_BEGIN_ALLOW_THREADS
    st = qb_context_create(&o, &made);
    Py_END_ALLOW_THREADS
    if (st != QB_OK) {
        raise_status(st, qb_last_error_global());
        return -1;
    }
    if (self->ready) { /* another thread's __init__ won the race */
        qb_context_destroy(made);
        PyErr_SetString(PyExc_TypeError, "Context: already initialised (make a new Context instead)");
        return -1;
    }
    /* the other accuracy on the same backend (resolved, so QBATCH_BACKEND is read once) */
    o.backend = qb_context_backend(made);
    self->opts = o;
    self->accuracy = a;
    self->ctx[a] = made;
    self->ready = 1;
    return 0;
}

static void Context_dealloc(ContextObject *self)
{
    for (int k = 0; k < 2; k++) qb_context_destroy(self->ctx[k]);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* The library context for accuracy a (-1: the Python context's own), created on first use. */
static qb_context *context_for(ContextObject *c, int a)
{
    if (!c->ready) {
        PyErr_SetString(PyExc_TypeError, "Context: not initialised");
        return NULL;
    }
    if (a < 0) a = c->accuracy;
    if (!c->ctx[a]) {
        /* made outside the GIL into a local; a thread that lost the race drops its own */
        qb_options o = c->opts;
        o.accuracy = (qb_accuracy)a;
        qb_context *made = NULL;
        qb_status st;
        Py_BEGIN_ALLOW_THREADS
        st = qb_context_create(&o, &made);
        Py_END_ALLOW_THREADS
        if (st != QB_OK) return raise_status(st, qb_last_error_global()), NULL;
        if (c->ctx[a]) qb_context_destroy(made);
        else c->ctx[a] = made;
    }
    return c->ctx[a];
}

/* ctx=None: the module's default context (auto backend, high accuracy, one thread, checks). */
static ContextObject *get_context(PyObject *o)
{
    if (o && o != Py_None) {
        if (!PyObject_TypeCheck(o, &ContextType)) {
            PyErr_SetString(PyExc_TypeError, "ctx: expected a qbatch.Context or None");
            return NULL;
        }
        return (ContextObject *)o;
    }
    if (!default_ctx) {
        ContextObject *c = (ContextObject *)PyObject_CallNoArgs((PyObject *)&ContextType);
        if (!c) return NULL;
        if (default_ctx) Py_DECREF(c); /* made meanwhile by another thread (the GIL was released) */
        else default_ctx = c;
    }
    return default_ctx;
}

static PyObject *Context_get_backend(ContextObject *self, void *u)
{
    (void)u;
    return PyUnicode_FromString(qb_backend_name(self->opts.backend));
}
static PyObject *Context_get_accuracy(ContextObject *self, void *u)
{
    (void)u;
    return PyUnicode_FromString(accuracy_names[self->accuracy]);
}
static PyObject *Context_get_threads(ContextObject *self, void *u)
{
    (void)u;
    if (!self->ready) Py_RETURN_NONE;
    return PyLong_FromLong(qb_context_threads(self->ctx[self->accuracy]));
}
static PyObject *Context_get_check(ContextObject *self, void *u)
{
    (void)u;
    return PyBool_FromLong(self->opts.check_inputs);
}
static PyObject *Context_get_device(ContextObject *self, void *u)
{
    (void)u;
    qb_opencl_stats s;
    if (!self->ready || qb_context_opencl_stats(self->ctx[self->accuracy], &s) != QB_OK) Py_RETURN_NONE;
    return PyUnicode_FromString(s.device_name);
}

static PyObject *Context_repr(ContextObject *self)
{
    if (!self->ready) return PyUnicode_FromString("qbatch.Context(<not initialised>)");
    return PyUnicode_FromFormat("qbatch.Context(backend='%s', accuracy='%s', threads=%d, check_inputs=%s)",
                                qb_backend_name(self->opts.backend), accuracy_names[self->accuracy],
                                qb_context_threads(self->ctx[self->accuracy]),
                                self->opts.check_inputs ? "True" : "False");
}

static PyGetSetDef Context_getset[] = {
    {"backend", (getter)Context_get_backend, NULL, "the backend this context runs on (what auto resolved to)", NULL},
    {"accuracy", (getter)Context_get_accuracy, NULL, "'high' or 'fast': the accuracy of slerp by default", NULL},
    {"threads", (getter)Context_get_threads, NULL, "threads a large call is split across", NULL},
    {"check_inputs", (getter)Context_get_check, NULL, "every input element is validated before anything is written", NULL},
    {"device", (getter)Context_get_device, NULL, "the OpenCL device's name (None for CPU backends)", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject ContextType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "qbatch.Context",
    .tp_basicsize = sizeof(ContextObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Context(backend='auto', accuracy='high', threads=1, check_inputs=True, unit_tolerance=0)\n\n"
              "A qbatch context: the backend (auto, scalar, sse41, avx2, avx512, opencl; auto is the\n"
              "best CPU path, or the QBATCH_BACKEND environment variable), slerp's accuracy, the\n"
              "thread count (-1: every core) and the input checks (unit quaternions, finite values,\n"
              "rotation matrices; unit_tolerance 0 means 1e-3). Calls may come from several threads.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Context_init,
    .tp_dealloc = (destructor)Context_dealloc,
    .tp_repr = (reprfunc)Context_repr,
    .tp_getset = Context_getset,
};

/* ---------------------------------------------------------------------------------------- */
/* Arrays: conversion, item shapes and broadcasting                                           */

/* One operand: its array (float32, C-contiguous, aligned) and batch shape. */
typedef struct {
    PyArrayObject *a;
    int bnd;               /* batch dimensions */
    npy_intp *bshape;      /* points into a's shape */
} operand;

static void operands_release(operand *ops, int n)
{
    for (int i = 0; i < n; i++) Py_CLEAR(ops[i].a);
}

static const char *shape_str(char *buf, size_t len, int nd, const npy_intp *s, const char *tail)
{
    size_t o = 0;
    o += (size_t)snprintf(buf + o, len - o, "(");
    for (int i = 0; i < nd && o < len; i++)
        o += (size_t)snprintf(buf + o, len - o, "%s%ld", i ? ", " : "", (long)s[i]);
    if (o < len) snprintf(buf + o, len - o, "%s%s)", nd == 1 && !*tail ? "," : "", tail);
    return buf;
}

/* Converts o to a float32 C-contiguous array (no copy when it already is one) whose trailing
 * dimensions are item (item_nd of them); dtype must be real (float, int or bool). */
static int to_operand(PyObject *o, const char *name, int item_nd, const int *item, operand *out)
{
    if (PyArray_Check(o)) {
        char kind = PyArray_DESCR((PyArrayObject *)o)->kind;
        if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b') {
            PyObject *r = PyObject_Repr((PyObject *)PyArray_DESCR((PyArrayObject *)o));
            PyErr_Format(PyExc_ValueError, "%s: expected a real array (float32, float64 or integers), got dtype %S",
                         name, r);
            Py_XDECREF(r);
            return -1;
        }
    }
    PyArrayObject *a = (PyArrayObject *)PyArray_FROM_OTF(o, NPY_FLOAT32, NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
    if (!a) {
        if (PyErr_ExceptionMatches(PyExc_TypeError)) {
            PyErr_Clear();
            PyErr_Format(PyExc_ValueError, "%s: expected an array of numbers", name);
        }
        return -1;
    }
    int nd = PyArray_NDIM(a);
    npy_intp *s = PyArray_SHAPE(a);
    int ok = nd >= item_nd;
    for (int k = 0; ok && k < item_nd; k++) ok = s[nd - item_nd + k] == item[k];
    if (!ok) {
        char got[256];
        const char *want = item_nd == 0 ? "a scalar or (N,)" : item_nd == 2 ? "(..., 3, 3)"
                           : item[0] == 4                    ? "(..., 4)"
                                                             : "(..., 3)";
        PyErr_Format(PyExc_ValueError, "%s: expected shape %s, got %s", name, want,
                     shape_str(got, sizeof got, nd, s, ""));
        Py_DECREF(a);
        return -1;
    }
    out->a = a;
    out->bnd = nd - item_nd;
    out->bshape = s;
    return 0;
}

/* The broadcast of the operands' batch shapes (numpy's rule: right-aligned, 1 stretches). */
static int broadcast(operand *ops, int n, const char *const *names, int *bnd, npy_intp *bshape)
{
    *bnd = 0;
    for (int i = 0; i < n; i++)
        if (ops[i].bnd > *bnd) *bnd = ops[i].bnd;
    for (int d = 0; d < *bnd; d++) bshape[d] = 1;
    for (int i = 0; i < n; i++) {
        int off = *bnd - ops[i].bnd;
        for (int d = 0; d < ops[i].bnd; d++) {
            npy_intp v = ops[i].bshape[d], *r = &bshape[off + d];
            if (v == *r || v == 1) continue;
            if (*r == 1) {
                *r = v;
                continue;
            }
            char a[256], b[256];
            for (int j = 0; j < i; j++) {
                int offj = *bnd - ops[j].bnd, dj = off + d - offj;
                if (dj >= 0 && ops[j].bshape[dj] != 1) {
                    PyErr_Format(PyExc_ValueError, "%s %s and %s %s: batch shapes do not broadcast", names[j],
                                 shape_str(a, sizeof a, ops[j].bnd, ops[j].bshape, ""), names[i],
                                 shape_str(b, sizeof b, ops[i].bnd, ops[i].bshape, ""));
                    return -1;
                }
            }
            PyErr_Format(PyExc_ValueError, "%s: batch shape %s does not broadcast", names[i],
                         shape_str(a, sizeof a, ops[i].bnd, ops[i].bshape, ""));
            return -1;
        }
    }
    return 0;
}

/* Replaces an operand whose batch shape is not the full one by its broadcast copy. */
static int expand(operand *op, int bnd, const npy_intp *bshape, int item_nd, const int *item)
{
    int same = op->bnd == bnd;
    for (int d = 0; same && d < bnd; d++) same = op->bshape[d] == bshape[d];
    if (same) return 0;
    npy_intp dims[MAX_ND];
    memcpy(dims, bshape, sizeof(npy_intp) * (size_t)bnd);
    for (int k = 0; k < item_nd; k++) dims[bnd + k] = item[k];
    PyArrayObject *full = (PyArrayObject *)PyArray_SimpleNew(bnd + item_nd, dims, NPY_FLOAT32);
    if (!full) return -1;
    if (PyArray_CopyInto(full, op->a) < 0) return Py_DECREF(full), -1;
    Py_DECREF(op->a);
    op->a = full;
    op->bnd = bnd;
    op->bshape = PyArray_SHAPE(full);
    return 0;
}

/* The result: `out` when it is float32, C-contiguous and of the right shape (written in place),
 * else a new array; *copy_back is set when out must receive the result after success. */
static PyArrayObject *make_result(PyObject *out, int bnd, const npy_intp *bshape, int item_nd,
                                  const int *item, int direct, PyArrayObject **copy_back)
{
    npy_intp dims[MAX_ND];
    memcpy(dims, bshape, sizeof(npy_intp) * (size_t)bnd);
    for (int k = 0; k < item_nd; k++) dims[bnd + k] = item[k];
    int nd = bnd + item_nd;
    *copy_back = NULL;
    if (out && out != Py_None) {
        if (!PyArray_Check(out)) {
            PyErr_SetString(PyExc_TypeError, "out: expected a numpy array");
            return NULL;
        }
        PyArrayObject *o = (PyArrayObject *)out;
        if (PyArray_NDIM(o) != nd || !PyArray_CompareLists(PyArray_SHAPE(o), dims, nd)) {
            char a[256], b[256];
            PyErr_Format(PyExc_ValueError, "out: expected shape %s, got %s", shape_str(a, sizeof a, nd, dims, ""),
                         shape_str(b, sizeof b, PyArray_NDIM(o), PyArray_SHAPE(o), ""));
            return NULL;
        }
        int t = PyArray_TYPE(o);
        if (t != NPY_FLOAT32 && t != NPY_FLOAT64) {
            PyErr_SetString(PyExc_ValueError, "out: expected a float32 (or float64) array");
            return NULL;
        }
        if (!PyArray_ISWRITEABLE(o)) {
            PyErr_SetString(PyExc_ValueError, "out: the array is read-only");
            return NULL;
        }
        if (direct && t == NPY_FLOAT32 && PyArray_IS_C_CONTIGUOUS(o) && PyArray_ISALIGNED(o) &&
            PyArray_ISNOTSWAPPED(o)) {
            Py_INCREF(o);
            return o;
        }
        *copy_back = o;
    }
    return (PyArrayObject *)PyArray_SimpleNew(nd, dims, NPY_FLOAT32);
}

/* ---------------------------------------------------------------------------------------- */
/* Element-wise operations                                                                    */

/* arg: the operation's extra argument (the Euler sequence), NULL for the others */
typedef qb_status (*aos_fn)(qb_context *c, const float *const *in, float *out, size_t n, size_t base,
                            const void *arg, char *err, size_t errlen);

typedef struct {
    const char *name;
    int n_in;
    const char *in_names[MAX_IN];
    int in_nd[MAX_IN];     /* item dimensions: 0 scalar, 1 vector, 2 matrix */
    int in_item[MAX_IN][2];
    int out_nd, out_item[2];
    int uses_accuracy;
    int chunked;           /* an SoA-only operation: writes its output chunk by chunk */
    aos_fn run;
} op_spec;

/* A failed call's message; the library numbers elements from the start of the chunk it was
 * given, so "element K" is shifted by the chunk's base to name the caller's element. */
static qb_status fail_msg(qb_status st, qb_context *c, size_t base, char *err, size_t errlen)
{
    const char *m = qb_context_last_error(c);
    const char *e = base ? strstr(m, "element ") : NULL;
    if (e) {
        char *end;
        unsigned long long k = strtoull(e + 8, &end, 10);
        snprintf(err, errlen, "%.*selement %llu%s", (int)(e - m), m, k + (unsigned long long)base, end);
    } else {
        snprintf(err, errlen, "%s", m);
    }
    return st;
}

static qb_status run_slerp(qb_context *c, const float *const *in, float *out, size_t n, size_t base,
                           const void *arg, char *err, size_t len)
{
    (void)arg;
    qb_status st = qb_slerp_aos(c, in[0], in[1], in[2], out, n);
    return st == QB_OK ? st : fail_msg(st, c, base, err, len);
}
static qb_status run_nlerp(qb_context *c, const float *const *in, float *out, size_t n, size_t base,
                           const void *arg, char *err, size_t len)
{
    (void)arg;
    qb_status st = qb_nlerp_aos(c, in[0], in[1], in[2], out, n);
    return st == QB_OK ? st : fail_msg(st, c, base, err, len);
}
static qb_status run_rotate(qb_context *c, const float *const *in, float *out, size_t n, size_t base,
                            const void *arg, char *err, size_t len)
{
    (void)arg;
    qb_status st = qb_rotate_aos(c, in[0], in[1], out, n);
    return st == QB_OK ? st : fail_msg(st, c, base, err, len);
}

/* The SoA-only operations, over chunks: AoS inputs transposed into SoA scratch, the SoA call,
 * its outputs transposed back. CHUNK elements of up to 9 + 9 streams stay in L1/L2. */
enum { CHUNK = 512 };
typedef qb_status (*soa_fn)(qb_context *c, float **in, float **out, size_t n, const void *arg);

static qb_status soa_quat_mul(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    return qb_quat_mul(c, (qb_const_quat_soa){i[0], i[1], i[2], i[3]}, (qb_const_quat_soa){i[4], i[5], i[6], i[7]},
                       (qb_quat_soa){o[0], o[1], o[2], o[3]}, n);
}
static qb_status soa_to_mat3(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    qb_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = o[k];
    return qb_quat_to_mat3(c, (qb_const_quat_soa){i[0], i[1], i[2], i[3]}, m, n);
}
static qb_status soa_mat3_to_quat(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    qb_const_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = i[k];
    return qb_mat3_to_quat(c, m, (qb_quat_soa){o[0], o[1], o[2], o[3]}, n);
}
static qb_status soa_axis_angle(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    return qb_axis_angle_to_quat(c, (qb_const_vec3_soa){i[0], i[1], i[2]}, i[3], (qb_quat_soa){o[0], o[1], o[2], o[3]},
                                 n);
}
static qb_status soa_normalize(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    return qb_quat_normalize(c, (qb_const_quat_soa){i[0], i[1], i[2], i[3]}, (qb_quat_soa){o[0], o[1], o[2], o[3]}, n);
}

static qb_status soa_conjugate(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    return qb_quat_conjugate(c, (qb_const_quat_soa){i[0], i[1], i[2], i[3]}, (qb_quat_soa){o[0], o[1], o[2], o[3]}, n);
}
static qb_status soa_log(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    return qb_quat_log(c, (qb_const_quat_soa){i[0], i[1], i[2], i[3]}, (qb_vec3_soa){o[0], o[1], o[2]}, n);
}
static qb_status soa_exp(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    return qb_quat_exp(c, (qb_const_vec3_soa){i[0], i[1], i[2]}, (qb_quat_soa){o[0], o[1], o[2], o[3]}, n);
}
static qb_status soa_interp_lie(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    (void)arg;
    return qb_quat_interp_lie(c, (qb_const_quat_soa){i[0], i[1], i[2], i[3]},
                              (qb_const_quat_soa){i[4], i[5], i[6], i[7]}, i[8],
                              (qb_quat_soa){o[0], o[1], o[2], o[3]}, n);
}
/* arg: the Euler sequence (a NUL-terminated string, checked by the library) */
static qb_status soa_from_euler(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    return qb_quat_from_euler(c, (const char *)arg, (qb_const_vec3_soa){i[0], i[1], i[2]},
                              (qb_quat_soa){o[0], o[1], o[2], o[3]}, n);
}
static qb_status soa_to_euler(qb_context *c, float **i, float **o, size_t n, const void *arg)
{
    return qb_quat_to_euler(c, (const char *)arg, (qb_const_quat_soa){i[0], i[1], i[2], i[3]},
                            (qb_vec3_soa){o[0], o[1], o[2]}, n);
}

typedef struct {
    soa_fn fn;
    int n_in, in_w[MAX_IN]; /* floats per item of each input */
    int out_w;
} soa_spec;

static qb_status run_chunked(const soa_spec *sp, qb_context *c, const float *const *in, float *out, size_t n,
                             size_t base, const void *arg, char *err, size_t len)
{
    int streams_in = 0;
    for (int j = 0; j < sp->n_in; j++) streams_in += sp->in_w[j];
    /* with threads the library splits a call across cores, and an OpenCL device launches one
     * kernel a call: give them chunks worth it */
    size_t chunk = qb_context_backend(c) == QB_BACKEND_OPENCL ? (size_t)1 << 20
                   : qb_context_threads(c) > 1                ? (size_t)1 << 16
                                                              : CHUNK;
    if (chunk > n) chunk = n;
    float *scratch = malloc(sizeof(float) * chunk * (size_t)(streams_in + sp->out_w));
    if (!scratch) return snprintf(err, len, "no memory for the SoA scratch"), QB_ERR_OUT_OF_MEMORY;
    float *si[18], *so[9];
    for (int k = 0; k < streams_in; k++) si[k] = scratch + (size_t)k * chunk;
    for (int k = 0; k < sp->out_w; k++) so[k] = scratch + (size_t)(streams_in + k) * chunk;
    qb_status st = QB_OK;
    for (size_t b = 0; b < n && st == QB_OK; b += chunk) {
        size_t m = n - b < chunk ? n - b : chunk;
        int s0 = 0;
        for (int j = 0; j < sp->n_in; j++) {
            int w = sp->in_w[j];
            const float *src = in[j] + b * (size_t)w;
            for (size_t e = 0; e < m; e++)
                for (int k = 0; k < w; k++) si[s0 + k][e] = src[e * (size_t)w + (size_t)k];
            s0 += w;
        }
        st = sp->fn(c, si, so, m, arg);
        if (st != QB_OK) {
            fail_msg(st, c, base + b, err, len);
            break;
        }
        int w = sp->out_w;
        float *dst = out + b * (size_t)w;
        for (size_t e = 0; e < m; e++)
            for (int k = 0; k < w; k++) dst[e * (size_t)w + (size_t)k] = so[k][e];
    }
    free(scratch);
    return st;
}

static const soa_spec soa_mul = {soa_quat_mul, 2, {4, 4}, 4};
static const soa_spec soa_tomat = {soa_to_mat3, 1, {4}, 9};
static const soa_spec soa_toquat = {soa_mat3_to_quat, 1, {9}, 4};
static const soa_spec soa_aa = {soa_axis_angle, 2, {3, 1}, 4};
static const soa_spec soa_norm = {soa_normalize, 1, {4}, 4};
static const soa_spec soa_conj = {soa_conjugate, 1, {4}, 4};
static const soa_spec soa_qlog = {soa_log, 1, {4}, 3};
static const soa_spec soa_qexp = {soa_exp, 1, {3}, 4};
static const soa_spec soa_lie = {soa_interp_lie, 3, {4, 4, 1}, 4};
static const soa_spec soa_from_eul = {soa_from_euler, 1, {3}, 4};
static const soa_spec soa_to_eul = {soa_to_euler, 1, {4}, 3};

#define CHUNKED(fname, spec)                                                                          \
    static qb_status fname(qb_context *c, const float *const *in, float *out, size_t n, size_t base, \
                           const void *arg, char *err, size_t len)                                    \
    {                                                                                                 \
        return run_chunked(&spec, c, in, out, n, base, arg, err, len);                                \
    }
CHUNKED(run_quat_mul, soa_mul)
CHUNKED(run_to_matrix, soa_tomat)
CHUNKED(run_to_quat, soa_toquat)
CHUNKED(run_axis_angle, soa_aa)
CHUNKED(run_normalize, soa_norm)
CHUNKED(run_conjugate, soa_conj)
CHUNKED(run_to_rotvec, soa_qlog)
CHUNKED(run_from_rotvec, soa_qexp)
CHUNKED(run_interp_lie, soa_lie)
CHUNKED(run_from_euler, soa_from_eul)
CHUNKED(run_to_euler, soa_to_eul)

static const op_spec op_slerp = {"slerp", 3, {"q0", "q1", "t"}, {1, 1, 0}, {{4}, {4}, {0}}, 1, {4}, 1, 0, run_slerp};
static const op_spec op_nlerp = {"nlerp", 3, {"q0", "q1", "t"}, {1, 1, 0}, {{4}, {4}, {0}}, 1, {4}, 0, 0, run_nlerp};
static const op_spec op_rotate = {"rotate", 2, {"q", "points"}, {1, 1}, {{4}, {3}}, 1, {3}, 0, 0, run_rotate};
static const op_spec op_quat_mul = {"quat_mul", 2, {"a", "b"}, {1, 1}, {{4}, {4}}, 1, {4}, 0, 1, run_quat_mul};
static const op_spec op_to_matrix = {"quat_to_matrix", 1, {"q"}, {1}, {{4}}, 2, {3, 3}, 0, 1, run_to_matrix};
static const op_spec op_to_quat = {"matrix_to_quat", 1, {"m"}, {2}, {{3, 3}}, 1, {4}, 0, 1, run_to_quat};
static const op_spec op_axis_angle = {"axis_angle_to_quat", 2, {"axis", "angle"}, {1, 0}, {{3}, {0}}, 1, {4}, 0, 1,
                                      run_axis_angle};
static const op_spec op_normalize = {"normalize", 1, {"q"}, {1}, {{4}}, 1, {4}, 0, 1, run_normalize};
static const op_spec op_conjugate = {"conjugate", 1, {"q"}, {1}, {{4}}, 1, {4}, 0, 1, run_conjugate};
static const op_spec op_to_rotvec = {"quat_to_rotvec", 1, {"q"}, {1}, {{4}}, 1, {3}, 0, 1, run_to_rotvec};
static const op_spec op_from_rotvec = {"rotvec_to_quat", 1, {"rotvec"}, {1}, {{3}}, 1, {4}, 0, 1, run_from_rotvec};
static const op_spec op_interp_lie = {"interp_lie", 3, {"q0", "q1", "t"}, {1, 1, 0}, {{4}, {4}, {0}}, 1, {4}, 0, 1,
                                      run_interp_lie};
static const op_spec op_from_euler = {"euler_to_quat", 1, {"angles"}, {1}, {{3}}, 1, {4}, 0, 1, run_from_euler};
static const op_spec op_to_euler = {"quat_to_euler", 1, {"q"}, {1}, {{4}}, 1, {3}, 0, 1, run_to_euler};

/* The whole of one call: operands, broadcasting, the result, the library call without the GIL. */
static PyObject *call_op(const op_spec *sp, PyObject *const *args, PyObject *acc, PyObject *ctxo, PyObject *out,
                         const void *arg)
{
    int a = -1;
    if (parse_accuracy(acc, &a)) return NULL;
    ContextObject *co = get_context(ctxo);
    if (!co) return NULL;
    qb_context *c = context_for(co, sp->uses_accuracy ? a : -1);
    if (!c) return NULL;
    operand ops[MAX_IN] = {{0}};
    for (int i = 0; i < sp->n_in; i++)
        if (to_operand(args[i], sp->in_names[i], sp->in_nd[i], sp->in_item[i], &ops[i])) goto fail;
    int bnd;
    npy_intp bshape[MAX_ND];
    if (broadcast(ops, sp->n_in, sp->in_names, &bnd, bshape)) goto fail;
    int item_max = sp->out_nd;
    for (int i = 0; i < sp->n_in; i++) item_max = sp->in_nd[i] > item_max ? sp->in_nd[i] : item_max;
    if (bnd + item_max > MAX_ND) {
        PyErr_SetString(PyExc_ValueError, "too many batch dimensions");
        goto fail;
    }
    for (int i = 0; i < sp->n_in; i++)
        if (expand(&ops[i], bnd, bshape, sp->in_nd[i], sp->in_item[i])) goto fail;
    /* A user's out is written in place unless that could break "nothing is written on
     * failure" (a chunked operation with input checks) or it partially overlaps an input (then,
     * as numpy does, the result goes through a temporary). */
    int direct = !(sp->chunked && co->opts.check_inputs);
    if (direct && out && PyArray_Check(out)) {
        PyArrayObject *oa = (PyArrayObject *)out;
        const char *lo = PyArray_BYTES(oa), *hi = lo + PyArray_NBYTES(oa);
        for (int i = 0; i < sp->n_in; i++) {
            const char *l = PyArray_BYTES(ops[i].a), *h = l + PyArray_NBYTES(ops[i].a);
            int same = l == lo && h == hi && PyArray_IS_C_CONTIGUOUS(oa);
            if (!same && l < hi && lo < h) direct = 0;
        }
    }
    PyArrayObject *copy_back, *res = make_result(out, bnd, bshape, sp->out_nd, sp->out_item, direct, &copy_back);
    if (!res) goto fail;
    size_t n = 1;
    for (int d = 0; d < bnd; d++) n *= (size_t)bshape[d];
    const float *in[MAX_IN];
    for (int i = 0; i < sp->n_in; i++) in[i] = PyArray_DATA(ops[i].a);
    float *o = PyArray_DATA(res);
    char err[1024] = "";
    qb_status st;
    Py_BEGIN_ALLOW_THREADS
    st = sp->run(c, in, o, n, 0, arg, err, sizeof err);
    Py_END_ALLOW_THREADS
    operands_release(ops, sp->n_in);
    if (st != QB_OK) {
        Py_DECREF(res);
        return raise_status(st, err);
    }
    if (copy_back) {
        int r = PyArray_CopyInto(copy_back, res);
        Py_DECREF(res);
        if (r < 0) return NULL;
        Py_INCREF(copy_back);
        return (PyObject *)copy_back;
    }
    return (PyObject *)res;
fail:
    operands_release(ops, sp->n_in);
    return NULL;
}

static PyObject *py_slerp(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"q0", "q1", "t", "accuracy", "ctx", "out", NULL};
    PyObject *in[3], *acc = NULL, *ctx = NULL, *out = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOO|$OOO:slerp", kwlist, &in[0], &in[1], &in[2], &acc, &ctx, &out))
        return NULL;
    return call_op(&op_slerp, in, acc, ctx, out, NULL);
}

static PyObject *py_nlerp(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"q0", "q1", "t", "accuracy", "ctx", "out", NULL};
    PyObject *in[3], *acc = NULL, *ctx = NULL, *out = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOO|$OOO:nlerp", kwlist, &in[0], &in[1], &in[2], &acc, &ctx, &out))
        return NULL;
    return call_op(&op_nlerp, in, acc, ctx, out, NULL);
}

#define BINARY(pyname, spec, a0, a1)                                                                       \
    static PyObject *py_##pyname(PyObject *m, PyObject *args, PyObject *kw)                               \
    {                                                                                                      \
        (void)m;                                                                                           \
        static char *kwlist[] = {a0, a1, "ctx", "out", NULL};                                              \
        PyObject *in[2], *ctx = NULL, *out = NULL;                                                         \
        if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|$OO:" #pyname, kwlist, &in[0], &in[1], &ctx, &out)) \
            return NULL;                                                                                   \
        return call_op(&spec, in, NULL, ctx, out, NULL);                                                   \
    }
#define UNARY(pyname, spec, a0)                                                                \
    static PyObject *py_##pyname(PyObject *m, PyObject *args, PyObject *kw)                   \
    {                                                                                          \
        (void)m;                                                                               \
        static char *kwlist[] = {a0, "ctx", "out", NULL};                                      \
        PyObject *in[1], *ctx = NULL, *out = NULL;                                             \
        if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$OO:" #pyname, kwlist, &in[0], &ctx, &out)) \
            return NULL;                                                                       \
        return call_op(&spec, in, NULL, ctx, out, NULL);                                       \
    }
BINARY(rotate, op_rotate, "q", "points")
BINARY(quat_mul, op_quat_mul, "a", "b")
BINARY(axis_angle_to_quat, op_axis_angle, "axis", "angle")
UNARY(quat_to_matrix, op_to_matrix, "q")
UNARY(matrix_to_quat, op_to_quat, "m")
UNARY(normalize, op_normalize, "q")
UNARY(conjugate, op_conjugate, "q")
UNARY(quat_to_rotvec, op_to_rotvec, "q")
UNARY(rotvec_to_quat, op_from_rotvec, "rotvec")

static PyObject *py_interp_lie(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"q0", "q1", "t", "ctx", "out", NULL};
    PyObject *in[3], *ctx = NULL, *out = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOO|$OO:interp_lie", kwlist, &in[0], &in[1], &in[2], &ctx, &out))
        return NULL;
    return call_op(&op_interp_lie, in, NULL, ctx, out, NULL);
}

/* The Euler sequence of an euler call, checked by the library itself (so a bad one raises
 * ValueError with the library's message, whatever the batch size, before the arrays are
 * looked at). 0, or -1 with the exception set. */
static int check_seq(ContextObject *co, int to, const char *seq)
{
    qb_context *c = context_for(co, -1);
    if (!c) return -1;
    qb_status st = to ? qb_quat_to_euler(c, seq, (qb_const_quat_soa){0}, (qb_vec3_soa){0}, 0)
                      : qb_quat_from_euler(c, seq, (qb_const_vec3_soa){0}, (qb_quat_soa){0}, 0);
    if (st != QB_OK) return raise_status(st, qb_context_last_error(c)), -1;
    return 0;
}

/* o in radians: a new float64 array o * k (numbers only; anything else is passed on for
 * to_operand to refuse with its message) */
static PyObject *scaled(PyObject *o, double k)
{
    if (PyArray_Check(o)) {
        char kind = PyArray_DESCR((PyArrayObject *)o)->kind;
        if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'b') return Py_INCREF(o), o;
    }
    PyArrayObject *a = (PyArrayObject *)PyArray_FROM_OTF(o, NPY_FLOAT64,
                                                         NPY_ARRAY_CARRAY | NPY_ARRAY_ENSURECOPY | NPY_ARRAY_FORCECAST);
    if (!a) {
        if (!PyErr_ExceptionMatches(PyExc_TypeError) && !PyErr_ExceptionMatches(PyExc_ValueError)) return NULL;
        PyErr_Clear();
        return Py_INCREF(o), o;
    }
    double *d = PyArray_DATA(a);
    for (npy_intp i = 0, n = PyArray_SIZE(a); i < n; i++) d[i] *= k;
    return (PyObject *)a;
}

static const double DEG_PER_RAD = 57.295779513082320876798154814105170332405472466564; /* 180 / pi */

static PyObject *py_euler_to_quat(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"seq", "angles", "degrees", "ctx", "out", NULL};
    const char *seq;
    PyObject *angles, *ctx = NULL, *out = NULL;
    int degrees = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "sO|p$OO:euler_to_quat", kwlist, &seq, &angles, &degrees, &ctx, &out))
        return NULL;
    ContextObject *co = get_context(ctx);
    if (!co || check_seq(co, 0, seq)) return NULL;
    PyObject *in = degrees ? scaled(angles, 1 / DEG_PER_RAD) : (Py_INCREF(angles), angles);
    if (!in) return NULL;
    PyObject *r = call_op(&op_from_euler, &in, NULL, (PyObject *)co, out, seq);
    Py_DECREF(in);
    return r;
}

static PyObject *py_quat_to_euler(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"seq", "q", "degrees", "ctx", "out", NULL};
    const char *seq;
    PyObject *q, *ctx = NULL, *out = NULL;
    int degrees = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "sO|p$OO:quat_to_euler", kwlist, &seq, &q, &degrees, &ctx, &out))
        return NULL;
    ContextObject *co = get_context(ctx);
    if (!co || check_seq(co, 1, seq)) return NULL;
    PyObject *r = call_op(&op_to_euler, &q, NULL, (PyObject *)co, out, seq);
    if (r && degrees) {
        /* in place, in the result's own dtype (a float64 out= is scaled in double) */
        PyObject *k = PyFloat_FromDouble(DEG_PER_RAD);
        PyObject *s = k ? PyNumber_InPlaceMultiply(r, k) : NULL;
        Py_XDECREF(k);
        Py_DECREF(r);
        r = s;
    }
    return r;
}

/* ---------------------------------------------------------------------------------------- */
/* Keyframe slerp (qbatch.Slerp's call)                                                       */

/*
 * out[i] = slerp(keys[k], keys[k + 1], (t - times[k]) / (times[k + 1] - times[k])) with
 * times[k] <= t < times[k + 1] (t == times[-1]: the last key). The segment and the fraction are
 * found in double (epoch-second stamps need it); increasing queries walk, others bisect. Keys
 * are float32 (K, 4), already unit and sign-aligned (qbatch.Slerp); queries are validated
 * before anything is computed.
 */
static PyObject *py_sample_keys(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"times", "keys", "query", "ctx", "out", NULL};
    PyObject *to, *ko, *qo, *ctxo = NULL, *out = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOO|$OO:_sample_keys", kwlist, &to, &ko, &qo, &ctxo, &out))
        return NULL;
    ContextObject *co = get_context(ctxo);
    if (!co) return NULL;
    qb_context *c = context_for(co, -1);
    if (!c) return NULL;
    PyArrayObject *ta = (PyArrayObject *)PyArray_FROM_OTF(to, NPY_FLOAT64, NPY_ARRAY_IN_ARRAY);
    PyArrayObject *ka = ta ? (PyArrayObject *)PyArray_FROM_OTF(ko, NPY_FLOAT32, NPY_ARRAY_IN_ARRAY) : NULL;
    PyArrayObject *qa = ka ? (PyArrayObject *)PyArray_FROM_OTF(qo, NPY_FLOAT64, NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST)
                           : NULL;
    PyArrayObject *res = NULL, *copy_back = NULL;
    if (!qa) goto done;
    size_t kn = (size_t)PyArray_SIZE(ta);
    if (PyArray_NDIM(ta) != 1 || kn == 0 || PyArray_NDIM(ka) != 2 || PyArray_DIM(ka, 0) != (npy_intp)kn ||
        PyArray_DIM(ka, 1) != 4) {
        PyErr_SetString(PyExc_ValueError, "_sample_keys: times (K,) and keys (K, 4) expected");
        goto done;
    }
    if (PyArray_NDIM(qa) + 1 > MAX_ND) {
        PyErr_SetString(PyExc_ValueError, "Slerp: too many dimensions in the query times");
        goto done;
    }
    /* out is written in place only when no input check can fail half-way and it overlaps
     * none of the arrays read */
    int direct = !co->opts.check_inputs, item[1] = {4};
    if (direct && out && PyArray_Check(out)) {
        PyArrayObject *oa = (PyArrayObject *)out, *ins[3] = {ta, ka, qa};
        const char *lo = PyArray_BYTES(oa), *hi = lo + PyArray_NBYTES(oa);
        for (int i = 0; i < 3; i++) {
            const char *l = PyArray_BYTES(ins[i]), *h = l + PyArray_NBYTES(ins[i]);
            if (l < hi && lo < h) direct = 0;
        }
    }
    res = make_result(out, PyArray_NDIM(qa), PyArray_SHAPE(qa), 1, item, direct, &copy_back);
    if (!res) goto done;
    const double *kt = PyArray_DATA(ta), *qt = PyArray_DATA(qa);
    const float *kq = PyArray_DATA(ka);
    float *o = PyArray_DATA(res);
    size_t n = (size_t)PyArray_SIZE(qa), bad = (size_t)-1;
    const double t0 = kt[0], t1 = kt[kn - 1];
    char err[1024] = "";
    qb_status st = QB_OK;
    Py_BEGIN_ALLOW_THREADS
    for (size_t i = 0; i < n; i++)
        if (!(qt[i] >= t0 && qt[i] <= t1)) { /* NaN fails too */
            bad = i;
            break;
        }
    if (bad == (size_t)-1 && n) {
        float *buf = malloc(sizeof(float) * 9 * CHUNK);
        if (!buf) {
            st = QB_ERR_OUT_OF_MEMORY;
            snprintf(err, sizeof err, "no memory for the gather buffers");
        }
        size_t k = 0;
        double prev = -INFINITY;
        for (size_t b = 0; b < n && st == QB_OK; b += CHUNK) {
            size_t mm = n - b < CHUNK ? n - b : CHUNK;
            float *q0 = buf, *q1 = buf + 4 * CHUNK, *al = buf + 8 * CHUNK;
            for (size_t e = 0; e < mm; e++) {
                double t = qt[b + e];
                if (t >= prev) {
                    while (k + 1 < kn && kt[k + 1] <= t) k++;
                } else {
                    size_t lo = 0, hi = kn - 1;
                    while (lo < hi) {
                        size_t mid = lo + (hi - lo + 1) / 2;
                        if (kt[mid] <= t) lo = mid;
                        else hi = mid - 1;
                    }
                    k = lo;
                }
                prev = t;
                size_t k1 = k + 1 < kn ? k + 1 : k;
                al[e] = k1 > k ? (float)((t - kt[k]) / (kt[k1] - kt[k])) : 0.0f;
                memcpy(q0 + 4 * e, kq + 4 * k, 4 * sizeof(float));
                memcpy(q1 + 4 * e, kq + 4 * k1, 4 * sizeof(float));
            }
            st = qb_slerp_aos(c, q0, q1, al, o + 4 * b, mm);
            if (st != QB_OK) fail_msg(st, c, b, err, sizeof err);
        }
        free(buf);
    }
    Py_END_ALLOW_THREADS
    if (bad != (size_t)-1) {
        char *a = PyOS_double_to_string(qt[bad], 'r', 0, 0, NULL);
        char *b = PyOS_double_to_string(t0, 'r', 0, 0, NULL), *e = PyOS_double_to_string(t1, 'r', 0, 0, NULL);
        PyErr_Format(PyExc_ValueError, "Slerp: query time %s (element %zu) is outside the key times [%s, %s]",
                     a ? a : "?", bad, b ? b : "?", e ? e : "?");
        PyMem_Free(a), PyMem_Free(b), PyMem_Free(e);
        Py_CLEAR(res);
        goto done;
    }
    if (st != QB_OK) {
        raise_status(st, err);
        Py_CLEAR(res);
        goto done;
    }
    if (copy_back) {
        int r = PyArray_CopyInto(copy_back, res);
        Py_CLEAR(res);
        if (r == 0) Py_INCREF(copy_back), res = copy_back;
    }
done:
    Py_XDECREF(ta);
    Py_XDECREF(ka);
    Py_XDECREF(qa);
    return (PyObject *)res;
}

/* ---------------------------------------------------------------------------------------- */
/* TUM trajectories (tools/tum.h: the reader and number format qbatch-traj uses)              */

/* TUM numbers are read and written in the C locale whatever the program set with
 * locale.setlocale (a comma locale would change strtod's and printf's decimal point). */
static locale_t c_numeric(void)
{
    static locale_t loc;
    if (!loc) loc = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    return loc;
}

static PyObject *py_read_tum(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *po;
    if (!PyArg_ParseTuple(args, "O&:read_tum", PyUnicode_FSConverter, &po)) return NULL;
    const char *path = PyBytes_AS_STRING(po);
    FILE *f = fopen(path, "rb");
    if (!f) {
        PyErr_SetFromErrnoWithFilenameObject(PyExc_OSError, po);
        Py_DECREF(po);
        return NULL;
    }
    size_t cap = 1 << 16, len = 0, got;
    char *data = malloc(cap + 1);
    while (data && (got = fread(data + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap) {
            char *d = realloc(data, 2 * cap + 1);
            if (!d) free(data);
            data = d, cap *= 2;
        }
    }
    int rerr = ferror(f);
    fclose(f);
    if (!data) {
        Py_DECREF(po);
        return PyErr_NoMemory();
    }
    if (rerr) {
        free(data);
        PyErr_SetFromErrnoWithFilenameObject(PyExc_OSError, po);
        Py_DECREF(po);
        return NULL;
    }
    data[len] = 0;
    qb_tum tr;
    char err[512];
    int r;
    Py_BEGIN_ALLOW_THREADS
    locale_t old = c_numeric() ? uselocale(c_numeric()) : (locale_t)0;
    r = qb_tum_parse(data, len, 1, path, &tr, err, sizeof err, NULL, NULL, NULL);
    if (old) uselocale(old);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (r != 0) {
        set_error_text(PyExc_ValueError, err);
        goto out;
    }
    npy_intp n = (npy_intp)tr.n, d3[2] = {n, 3}, d4[2] = {n, 4};
    PyArrayObject *t = (PyArrayObject *)PyArray_SimpleNew(1, &n, NPY_FLOAT64);
    PyArrayObject *p = (PyArrayObject *)PyArray_SimpleNew(2, d3, NPY_FLOAT64);
    PyArrayObject *q = (PyArrayObject *)PyArray_SimpleNew(2, d4, NPY_FLOAT64);
    if (t && p && q) {
        if (n) {
            memcpy(PyArray_DATA(t), tr.t, sizeof(double) * tr.n);
            memcpy(PyArray_DATA(p), tr.pos, sizeof(double) * 3 * tr.n);
            memcpy(PyArray_DATA(q), tr.q, sizeof(double) * 4 * tr.n);
        }
        result = PyTuple_Pack(3, t, p, q);
    }
    Py_XDECREF(t), Py_XDECREF(p), Py_XDECREF(q);
    qb_tum_free(&tr);
out:
    free(data);
    Py_DECREF(po);
    return result;
}

static PyObject *py_write_tum(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"path", "times", "positions", "quats", "header", NULL};
    PyObject *po, *to, *pso, *qo, *header = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O&OOO|$O:write_tum", kwlist, PyUnicode_FSConverter, &po, &to, &pso,
                                     &qo, &header))
        return NULL;
    const char *htext = "timestamp tx ty tz qx qy qz qw";
    if (header && header != Py_None) {
        if (!PyUnicode_Check(header)) {
            Py_DECREF(po);
            PyErr_SetString(PyExc_TypeError, "header: expected a str or None");
            return NULL;
        }
        htext = PyUnicode_AsUTF8(header);
        if (!htext) {
            Py_DECREF(po);
            return NULL;
        }
    } else if (header == Py_None) {
        htext = NULL;
    }
    PyArrayObject *t = (PyArrayObject *)PyArray_FROM_OTF(to, NPY_FLOAT64, NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST);
    PyArrayObject *p = t ? (PyArrayObject *)PyArray_FROM_OTF(pso, NPY_FLOAT64, NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST)
                         : NULL;
    PyArrayObject *q = p ? (PyArrayObject *)PyArray_FROM_OTF(qo, NPY_FLOAT64, NPY_ARRAY_IN_ARRAY | NPY_ARRAY_FORCECAST)
                         : NULL;
    PyObject *ret = NULL;
    char *line = NULL;
    qb_outfile of = {0};
    int opened = 0;
    if (!q) goto done;
    size_t n = (size_t)PyArray_SIZE(t);
    if (PyArray_NDIM(t) != 1 || PyArray_NDIM(p) != 2 || PyArray_DIM(p, 0) != (npy_intp)n || PyArray_DIM(p, 1) != 3 ||
        PyArray_NDIM(q) != 2 || PyArray_DIM(q, 0) != (npy_intp)n || PyArray_DIM(q, 1) != 4) {
        char a[64], b[64], c[64];
        PyErr_Format(PyExc_ValueError, "write_tum: expected times (N,), positions (N, 3), quats (N, 4); got %s, %s, %s",
                     shape_str(a, sizeof a, PyArray_NDIM(t), PyArray_SHAPE(t), ""),
                     shape_str(b, sizeof b, PyArray_NDIM(p), PyArray_SHAPE(p), ""),
                     shape_str(c, sizeof c, PyArray_NDIM(q), PyArray_SHAPE(q), ""));
        goto done;
    }
    const double *tv = PyArray_DATA(t), *pv = PyArray_DATA(p), *qv = PyArray_DATA(q);
    /* what read_tum (and qbatch-traj) would refuse is refused here, before the file is touched */
    for (size_t i = 0; i < n; i++) {
        int fin = isfinite(tv[i]);
        for (int k = 0; k < 3; k++) fin &= isfinite(pv[3 * i + k]) != 0;
        for (int k = 0; k < 4; k++) fin &= isfinite(qv[4 * i + k]) != 0;
        if (!fin) {
            PyErr_Format(PyExc_ValueError, "write_tum: pose %zu is not finite", i);
            goto done;
        }
        if (i && !(tv[i] > tv[i - 1])) {
            PyErr_Format(PyExc_ValueError, "write_tum: time of pose %zu is not after pose %zu's", i, i - 1);
            goto done;
        }
        const double *e = qv + 4 * i;
        double nn = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3]);
        if (!(fabs(nn - 1) <= 1e-3)) {
            char *v = PyOS_double_to_string(nn, 'g', 7, 0, NULL);
            PyErr_Format(PyExc_ValueError, "write_tum: quaternion of pose %zu has norm %s (not within 1e-3 of 1)", i,
                         v ? v : "?");
            PyMem_Free(v);
            goto done;
        }
    }
    const char *path = PyBytes_AS_STRING(po);
    char err[4400];
    if (qb_outfile_open(&of, path, err, sizeof err) != 0) {
        set_error_text(PyExc_OSError, err);
        goto done;
    }
    opened = 1;
    if (htext) {
        for (const char *h = htext; *h;) {
            const char *nl = strchr(h, '\n');
            size_t l = nl ? (size_t)(nl - h) : strlen(h);
            fprintf(of.f, "# %.*s\n", (int)l, h);
            h += l + (nl != NULL);
        }
    }
    enum { LINEBUF = 1 << 16 };
    line = malloc(LINEBUF);
    if (!line) {
        PyErr_NoMemory();
        goto done;
    }
    int werr = 0;
    Py_BEGIN_ALLOW_THREADS
    locale_t old = c_numeric() ? uselocale(c_numeric()) : (locale_t)0;
    size_t used = 0;
    for (size_t i = 0; i < n && !werr; i++) {
        char *w = qb_tum_put_time(line + used, tv[i]);
        for (int k = 0; k < 3; k++) *w++ = ' ', w = qb_tum_put_num(w, pv[3 * i + k]);
        for (int k = 0; k < 4; k++) *w++ = ' ', w = qb_tum_put_num(w, qv[4 * i + k]);
        *w++ = '\n';
        used = (size_t)(w - line);
        if (used > LINEBUF - 512) werr = fwrite(line, 1, used, of.f) != used, used = 0;
    }
    if (!werr && used) werr = fwrite(line, 1, used, of.f) != used;
    if (old) uselocale(old);
    Py_END_ALLOW_THREADS
    if (werr) {
        PyErr_SetFromErrnoWithFilenameObject(PyExc_OSError, po);
        goto done;
    }
    opened = 0;
    if (qb_outfile_commit(&of, err, sizeof err) != 0) {
        set_error_text(PyExc_OSError, err);
        goto done;
    }
    Py_INCREF(Py_None);
    ret = Py_None;
done:
    if (opened) qb_outfile_abort(&of);
    free(line);
    Py_XDECREF(t), Py_XDECREF(p), Py_XDECREF(q);
    Py_DECREF(po);
    return ret;
}

/* ---------------------------------------------------------------------------------------- */
/* The module                                                                                 */

static PyObject *py_backends(PyObject *m, PyObject *unused)
{
    (void)m, (void)unused;
    static const qb_backend order[] = {QB_BACKEND_AVX512, QB_BACKEND_AVX2, QB_BACKEND_SSE41, QB_BACKEND_SCALAR,
                                       QB_BACKEND_OPENCL};
    PyObject *l = PyList_New(0);
    for (size_t i = 0; l && i < sizeof order / sizeof *order; i++) {
        int avail;
        Py_BEGIN_ALLOW_THREADS
        avail = qb_backend_available(order[i]);
        Py_END_ALLOW_THREADS
        if (!avail) continue;
        PyObject *s = PyUnicode_FromString(qb_backend_name(order[i]));
        if (!s || PyList_Append(l, s) < 0) Py_CLEAR(l);
        Py_XDECREF(s);
    }
    return l;
}

/* The docstrings (the public ones; qbatch/__init__.py re-exports these functions). */
PyDoc_STRVAR(doc_slerp,
    "slerp(q0, q1, t, *, accuracy=None, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Spherical linear interpolation along the shortest arc: when dot(q0, q1) < 0 it runs towards\n"
    "-q1. t outside [0, 1] extrapolates along the same great arc. accuracy: None (the context's),\n"
    "'high' or 'fast'. Shapes: q0 (..., 4), q1 (..., 4), t (...), broadcast together.");
PyDoc_STRVAR(doc_nlerp,
    "nlerp(q0, q1, t, *, accuracy=None, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Normalised linear interpolation normalize((1 - t) q0 + t q1'), q1' = +-q1 as in slerp.");
PyDoc_STRVAR(doc_rotate,
    "rotate(q, points, *, ctx=None, out=None) -> (..., 3) float32\n"
    "\n"
    "Rotates points by unit quaternions, p' = q p q̄ (scipy's Rotation.from_quat(q).apply(p));\n"
    "q may be one (4,) quaternion for all points.");
PyDoc_STRVAR(doc_quat_mul,
    "quat_mul(a, b, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Hamilton product a b, so that R(a b) = R(a) R(b) (scipy: Rotation(a) * Rotation(b)).");
PyDoc_STRVAR(doc_quat_to_matrix,
    "quat_to_matrix(q, *, ctx=None, out=None) -> (..., 3, 3) float32\n"
    "\n"
    "Rotation matrices of unit quaternions (scipy's as_matrix).");
PyDoc_STRVAR(doc_matrix_to_quat,
    "matrix_to_quat(m, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Quaternions of rotation matrices by Shepperd's method, w >= 0 (scipy's from_matrix for\n"
    "orthonormal input; qbatch does not orthogonalise: with check_inputs a matrix further than\n"
    "2e-3 from orthonormal is refused).");
PyDoc_STRVAR(doc_axis_angle_to_quat,
    "axis_angle_to_quat(axis, angle, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Quaternions of rotations by angle radians about axis (normalised here; a zero axis is\n"
    "refused). scipy: Rotation.from_rotvec(unit_axis * angle).");
PyDoc_STRVAR(doc_normalize,
    "normalize(q, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "q / |q|; a zero quaternion is refused.");
PyDoc_STRVAR(doc_conjugate,
    "conjugate(q, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "(-x, -y, -z, w): the inverse of a unit quaternion (scipy's Rotation.inv()), exact. With\n"
    "check_inputs, q must be finite and non-zero (of any length).");
PyDoc_STRVAR(doc_quat_to_rotvec,
    "quat_to_rotvec(q, *, ctx=None, out=None) -> (..., 3) float32\n"
    "\n"
    "Rotation vectors (unit axis times angle, radians) of unit quaternions: the logarithm map of\n"
    "SO(3), scipy's as_rotvec. The angle is in [0, pi]: q and -q give the same vector, except at\n"
    "an exact half turn, where q is negated when w's sign bit is set ((0, 0, 1, -0.0) gives\n"
    "(0, 0, -pi), scipy (0, 0, pi): the same rotation). Accurate at angle 0 (relative to the\n"
    "angle) and near pi. The angle comes from the ratio of |(x, y, z)| to |w|, so without\n"
    "check_inputs any non-zero length of q gives the rotation of q / |q|.");
PyDoc_STRVAR(doc_rotvec_to_quat,
    "rotvec_to_quat(rotvec, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Unit quaternions of rotation vectors (axis times angle, radians): the exponential map,\n"
    "(sin(a/2) axis, cos(a/2)) with a = |rotvec|, as scipy's from_rotvec. No sign is chosen:\n"
    "w = cos(|rotvec| / 2), so vectors longer than pi give w < 0 (the same rotation as -q).\n"
    "Exact at rotvec = 0; |rotvec| must stay below 25000.");
PyDoc_STRVAR(doc_interp_lie,
    "interp_lie(q0, q1, t, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Interpolation in the Lie group: exp(t log(q1 q0^-1)) q0, i.e. R = (R1 R0^-1)^t R0, along\n"
    "the shorter arc (q1 and -q1 give the same result); t outside [0, 1] extrapolates. The same\n"
    "curve as slerp (and scipy's Slerp between two keys), computed through quat_to_rotvec and\n"
    "rotvec_to_quat. Shapes: q0 (..., 4), q1 (..., 4), t (...), broadcast together.");
PyDoc_STRVAR(doc_euler_to_quat,
    "euler_to_quat(seq, angles, degrees=False, *, ctx=None, out=None) -> (..., 4) float32\n"
    "\n"
    "Quaternions of Euler angles, as scipy's Rotation.from_euler(seq, angles, degrees).as_quat():\n"
    "seq is three of 'xyz' (extrinsic: rotations about the fixed axes, in that order) or three\n"
    "of 'XYZ' (intrinsic: about the rotating axes), no axis twice in a row: 6 Tait-Bryan (e.g.\n"
    "'xyz', 'ZYX') and 6 proper (e.g. 'zxz', 'ZXZ') sequences of each kind, 24 in all; a bad\n"
    "seq raises ValueError. angles (..., 3): the first, second and third angle of the sequence,\n"
    "in radians (degrees=True: in degrees), |angle| < 25000 rad. 'xyz' with angles (a, b, c) is\n"
    "R = Rz(c) Ry(b) Rx(a); 'XYZ' is R = Rx(a) Ry(b) Rz(c). The quaternion is the product of the\n"
    "three elementary ones (sin(angle/2) axis, cos(angle/2)), with scipy's sign.");
PyDoc_STRVAR(doc_quat_to_euler,
    "quat_to_euler(seq, q, degrees=False, *, ctx=None, out=None) -> (..., 3) float32\n"
    "\n"
    "Euler angles of unit quaternions, as scipy's Rotation.from_quat(q).as_euler(seq, degrees)\n"
    "(seq as for euler_to_quat): radians, or degrees with degrees=True. The first and third\n"
    "angles are in [-pi, pi], the second in [-pi/2, pi/2] (Tait-Bryan, e.g. 'xyz') or [0, pi]\n"
    "(proper, e.g. 'zxz'). At gimbal lock (the second angle within 1e-7 of an end of its range)\n"
    "the third angle is 0 and the first carries the whole rotation about the locked axis, as\n"
    "scipy does (without its warning). q and -q give the same angles.");
PyDoc_STRVAR(doc_backends,
    "backends() -> list of str\n"
    "\n"
    "The backends this machine can run, best CPU path first, then 'opencl' when an OpenCL device\n"
    "is there.");
PyDoc_STRVAR(doc_read_tum,
    "read_tum(path) -> (times, positions, quats)\n"
    "\n"
    "Reads a TUM RGB-D trajectory ('timestamp tx ty tz qx qy qz qw' lines, '#' comments): times\n"
    "float64 (N,), positions float64 (N, 3), quats float64 (N, 4) as written in the file (a norm\n"
    "off 1 by more than 1e-3 is refused; qbatch.Slerp and qbatch.normalize normalise), so that\n"
    "write_tum gives the same file back. Timestamps must increase. A malformed line raises\n"
    "ValueError naming the file and line.");
PyDoc_STRVAR(doc_write_tum,
    "write_tum(path, times, positions, quats, *, header='timestamp tx ty tz qx qy qz qw')\n"
    "\n"
    "Writes a TUM RGB-D trajectory in qbatch-traj's format: a '# header' line (None: none), then\n"
    "one pose a line, timestamps with the fewest decimals (at least 6) that read back as the same\n"
    "double, the other fields with 9 significant digits. A regular file is replaced only by a\n"
    "complete one (written beside it and renamed). What read_tum would refuse (non-finite values,\n"
    "times not increasing, quaternion norms off by more than 1e-3) raises ValueError before the\n"
    "file is touched.");

static PyMethodDef methods[] = {
    {"backends", py_backends, METH_NOARGS, doc_backends},
    {"slerp", (PyCFunction)(void (*)(void))py_slerp, METH_VARARGS | METH_KEYWORDS, doc_slerp},
    {"nlerp", (PyCFunction)(void (*)(void))py_nlerp, METH_VARARGS | METH_KEYWORDS, doc_nlerp},
    {"rotate", (PyCFunction)(void (*)(void))py_rotate, METH_VARARGS | METH_KEYWORDS, doc_rotate},
    {"quat_mul", (PyCFunction)(void (*)(void))py_quat_mul, METH_VARARGS | METH_KEYWORDS, doc_quat_mul},
    {"quat_to_matrix", (PyCFunction)(void (*)(void))py_quat_to_matrix, METH_VARARGS | METH_KEYWORDS, doc_quat_to_matrix},
    {"matrix_to_quat", (PyCFunction)(void (*)(void))py_matrix_to_quat, METH_VARARGS | METH_KEYWORDS, doc_matrix_to_quat},
    {"axis_angle_to_quat", (PyCFunction)(void (*)(void))py_axis_angle_to_quat, METH_VARARGS | METH_KEYWORDS, doc_axis_angle_to_quat},
    {"normalize", (PyCFunction)(void (*)(void))py_normalize, METH_VARARGS | METH_KEYWORDS, doc_normalize},
    {"conjugate", (PyCFunction)(void (*)(void))py_conjugate, METH_VARARGS | METH_KEYWORDS, doc_conjugate},
    {"quat_to_rotvec", (PyCFunction)(void (*)(void))py_quat_to_rotvec, METH_VARARGS | METH_KEYWORDS, doc_quat_to_rotvec},
    {"rotvec_to_quat", (PyCFunction)(void (*)(void))py_rotvec_to_quat, METH_VARARGS | METH_KEYWORDS, doc_rotvec_to_quat},
    {"interp_lie", (PyCFunction)(void (*)(void))py_interp_lie, METH_VARARGS | METH_KEYWORDS, doc_interp_lie},
    {"euler_to_quat", (PyCFunction)(void (*)(void))py_euler_to_quat, METH_VARARGS | METH_KEYWORDS, doc_euler_to_quat},
    {"quat_to_euler", (PyCFunction)(void (*)(void))py_quat_to_euler, METH_VARARGS | METH_KEYWORDS, doc_quat_to_euler},
    {"_sample_keys", (PyCFunction)(void (*)(void))py_sample_keys, METH_VARARGS | METH_KEYWORDS, NULL},
    {"read_tum", py_read_tum, METH_VARARGS, doc_read_tum},
    {"write_tum", (PyCFunction)(void (*)(void))py_write_tum, METH_VARARGS | METH_KEYWORDS, doc_write_tum},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "qbatch._qbatch", "qbatch's C extension (see the qbatch package)", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__qbatch(void)
{
    import_array();
    if (PyType_Ready(&ContextType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    Error = PyErr_NewExceptionWithDoc("qbatch.Error", "A qbatch call failed (an OpenCL error, ...).",
                                      PyExc_RuntimeError, NULL);
    UnavailableError = PyErr_NewExceptionWithDoc(
        "qbatch.UnavailableError", "The backend is not built into qbatch or cannot run on this machine.", Error, NULL);
    Py_INCREF(&ContextType);
    if (!Error || !UnavailableError || PyModule_AddObject(m, "Context", (PyObject *)&ContextType) < 0 ||
        PyModule_AddObject(m, "Error", Error) < 0 || PyModule_AddObject(m, "UnavailableError", UnavailableError) < 0 ||
        PyModule_AddStringConstant(m, "__version__", qb_version_string()) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    Py_INCREF(Error), Py_INCREF(UnavailableError);
    return m;
}
