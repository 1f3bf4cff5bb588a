/*
 * qbatch-anim: the command-line face of qbatch_asset.h. Reads a character (glTF, FBX, BVH,
 * X, Collada, ... through assimp) and prints what it holds, samples its joints, skins its
 * meshes, or renders them:
 *   info   joints, clips, meshes, and what the asset left out
 *   sample the joints' scene-root-space matrices at given times (CSV)
 *   skin   every vertex of every mesh at one time (CSV, PLY or OBJ)
 *   render the skinned meshes and bones at some times, side by side (PNG)
 * The pipeline is the library's: qb_sample_clip_instances3 (the times as a crowd),
 * qb_local_to_model_affine_batch, qb_palette_matrices_affine, qb_skin_lbs / qb_skin_dqs.
 * Errors: `FILE: message` and exit status 2, nothing left behind (tools/outfile.h).
 */
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "qbatch/qbatch.h"
#include "qbatch/qbatch_anim.h"
#include "qbatch/qbatch_asset.h"
#include "cli.h"
#include "outfile.h"
#include "render.h"

#define EXIT_DATA 2

static const char *usage_text =
    "usage: qbatch-anim COMMAND FILE [options]\n"
    "\n"
    "Reads a character (glTF 2.0, FBX, Collada, X, BVH, MD5, SMD, ... through assimp) and:\n"
    "  info FILE                      joints, clips (duration, keys per channel), meshes\n"
    "                                 (vertices, most influences), what was left out and why\n"
    "  sample FILE (--times T1,T2,...|--fps F) [-o OUT]\n"
    "                                 the joints' transforms at those times, CSV:\n"
    "                                 time,joint,name,m00,...,m23 (the top three rows of each\n"
    "                                 joint's 4x4 affine matrix in the scene root's space)\n"
    "  skin FILE --time T -o OUT      every vertex of every mesh, skinned at T, in the file's\n"
    "                                 order: OUT.csv (vertex,x,y,z,nx,ny,nz), .ply or .obj\n"
    "  render FILE --times T1,... -o OUT.png\n"
    "                                 the skinned meshes and the bones at those times, side\n"
    "                                 by side, framed over the whole clip\n"
    "\n"
    "  --clip K|NAME    the clip (index or name; default 0)\n"
    "  --interp MODE    slerp (default), nlerp or spline\n"
    "  --method M       skin and render: lbs (default) or dqs\n"
    "  --backend NAME   the backend (auto, scalar, sse41, avx2, avx512, opencl); default\n"
    "                   auto, the best CPU backend of this machine\n"
    "  --view YAW,PITCH render: the camera's direction in degrees (default 30,15)\n"
    "  --progress, --no-progress\n"
    "                   force or suppress the progress bar (default: on a terminal, for long\n"
    "                   work)\n"
    "  -o, --output F   output file ('-': standard output; sample writes there by default)\n"
    "  -h, --help       this text\n"
    "  --version        the version, then exit\n"
    "\n"
    "Times are in seconds, clamped to the clip. Exit status: 0 on success, 2 on any error\n"
    "(the message names the file; no output file is left behind).\n";

static qb_outfile g_out;

static void die(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));
static void die(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    qb_outfile_abort(&g_out);
    exit(EXIT_DATA);
}

static void on_signal(int sig)
{
    if (g_out.tmp[0]) unlink(g_out.tmp);
    signal(sig, SIG_DFL);
    raise(sig);
}

static int g_progress = -1;

static void progress(const char *stage, size_t done, size_t total)
{
    static int last = -1;
    static const char *last_stage;
    if (g_progress <= 0 || total == 0) return;
    int pct = (int)(100.0 * (double)done / (double)total);
    if (pct == last && stage == last_stage) return;
    last = pct, last_stage = stage;
    char bar[41];
    for (int i = 0; i < 40; i++) bar[i] = i < pct * 40 / 100 ? '#' : '.';
    bar[40] = 0;
    fprintf(stderr, "\r%-10s [%s] %3d%%", stage, bar, pct);
    if (done >= total) fputc('\n', stderr);
    fflush(stderr);
}

static void *xalloc(size_t bytes)
{
    void *p = calloc(1, bytes ? bytes : 1);
    if (!p) die("qbatch-anim: out of memory (%zu bytes)", bytes);
    return p;
}

/* ---- options (tools/cli.h) ---- */
typedef qb_anim_args options;

/* ---- the asset and its pipeline ---- */
typedef struct {
    qb_context *ctx;
    qb_asset *asset;
    const qb_asset_clip *clip; /* NULL: none (the rest pose) */
    const char *file;
    qb_sample_mode mode;
} character;

static void fail_lib(const character *c, const char *what)
{
    const char *msg = qb_context_last_error(c->ctx);
    /* the asset layer's messages start with the path already */
    if (!strncmp(msg, c->file, strlen(c->file))) die("%s", msg);
    die("%s: %s: %s", c->file, what, msg);
}

static character open_character(const options *o, unsigned flags)
{
    character c = {.file = o->file, .mode = {o->interp, QB_WRAP_CLAMP}};
    int be = qb_backend_from_name(o->backend);
    if (be < 0) die("qbatch-anim: --backend %s: expected auto, scalar, sse41, avx2, avx512 or opencl", o->backend);
    qb_options opts = {.backend = (qb_backend)be, .threads = QB_THREADS_ALL};
    if (qb_context_create(&opts, &c.ctx))
        die("qbatch-anim: --backend %s: %s", o->backend, qb_last_error_global());
    if (qb_asset_load(c.ctx, o->file, flags, &c.asset)) die("%s", qb_context_last_error(c.ctx));
    const qb_asset *a = c.asset;
    if (o->clip) {
        char *e;
        long k = strtol(o->clip, &e, 10);
        if (!*e && e != o->clip) {
            if (k < 0 || (size_t)k >= a->clip_count)
                die("%s: --clip %s: the file has %zu clips", o->file, o->clip, a->clip_count);
            c.clip = &a->clips[k];
        } else {
            for (size_t i = 0; i < a->clip_count && !c.clip; i++)
                if (!strcmp(a->clips[i].name, o->clip)) c.clip = &a->clips[i];
            if (!c.clip) die("%s: --clip %s: no clip of that name (see qbatch-anim info)", o->file, o->clip);
        }
    } else if (a->clip_count) c.clip = &a->clips[0];
    return c;
}

static void close_character(character *c)
{
    qb_asset_destroy(c->asset);
    qb_context_destroy(c->ctx);
}

/* a crowd of poses: instance i at times[i], SoA across instances */
typedef struct {
    size_t n, joints;
    float *buf;
    qb_pose3_soa pose;
    float *model; /* [n][joints][12] */
} poses;

static poses make_poses(size_t n, size_t joints)
{
    poses p = {.n = n, .joints = joints};
    size_t m = n * joints;
    p.buf = xalloc(10 * m * sizeof(float));
    float *b = p.buf;
    p.pose = (qb_pose3_soa){{b, b + m, b + 2 * m, b + 3 * m}, {b + 4 * m, b + 5 * m, b + 6 * m},
                            {b + 7 * m, b + 8 * m, b + 9 * m}};
    p.model = xalloc(12 * m * sizeof(float));
    return p;
}

/* model-space matrices of every joint at times[0..n) (clamped to the clip) */
static void pose_at(const character *c, const double *times, size_t n, poses *p)
{
    const qb_asset *a = c->asset;
    const size_t J = a->joint_count;
    if (c->clip) {
        float *t = xalloc(n * sizeof *t);
        for (size_t i = 0; i < n; i++)
            t[i] = (float)fmin(fmax(times[i], 0.0), (double)c->clip->duration);
        if (qb_sample_clip_instances3(c->ctx, c->clip->clip, t, n, c->mode, p->pose))
            fail_lib(c, "sampling");
        free(t);
    } else {
        const qb_const_pose3_soa *r = &a->rest;
        for (size_t j = 0; j < J; j++)
            for (size_t i = 0; i < n; i++) {
                size_t at = j * n + i;
                p->pose.rotation.x[at] = r->rotation.x[j], p->pose.rotation.y[at] = r->rotation.y[j];
                p->pose.rotation.z[at] = r->rotation.z[j], p->pose.rotation.w[at] = r->rotation.w[j];
                p->pose.translation.x[at] = r->translation.x[j];
                p->pose.translation.y[at] = r->translation.y[j];
                p->pose.translation.z[at] = r->translation.z[j];
                p->pose.scale.x[at] = r->scale.x[j], p->pose.scale.y[at] = r->scale.y[j];
                p->pose.scale.z[at] = r->scale.z[j];
            }
    }
    qb_const_pose3_soa local = {
        {p->pose.rotation.x, p->pose.rotation.y, p->pose.rotation.z, p->pose.rotation.w},
        {p->pose.translation.x, p->pose.translation.y, p->pose.translation.z},
        {p->pose.scale.x, p->pose.scale.y, p->pose.scale.z}};
    if (qb_local_to_model_affine_batch(c->ctx, a->parents, J, n, local, p->model))
        fail_lib(c, "local to model");
}

/* every mesh skinned with the model matrices of one pose; outputs per welded vertex */
typedef struct {
    float *pos, *nrm; /* [3 V] SoA per mesh, one block after another */
    size_t *first;    /* [mesh_count + 1]: first welded vertex of each mesh */
} skinned;

/* one skinning call a part of the mesh (qb_asset_part): outputs SoA over the mesh's
 * vertices; normals NULL: none */
static qb_status skin_parts(qb_context *ctx, const qb_asset_mesh *me, const float *palette, size_t P,
                            int dqs, const float *nx, const float *ny, const float *nz, float *op, float *on)
{
    const size_t n = me->vertex_count;
    for (size_t i = 0; i < me->part_count; i++) {
        const qb_asset_part *p = &me->parts[i];
        const size_t f = p->first, k = (size_t)p->influences;
        qb_skin_desc d = {
            .vertex_count = p->count, .influences = p->influences,
            .joints = p->joints, .joint_stride = 2 * k, .weights = p->weights, .weight_stride = 4 * k,
            .positions = {me->positions.x + f, me->positions.y + f, me->positions.z + f, 4},
            .normals = {nx ? nx + f : NULL, nx ? ny + f : NULL, nx ? nz + f : NULL, 4},
            .out_positions = {op + f, op + n + f, op + 2 * n + f, 4},
            .out_normals = {on + f, on + n + f, on + 2 * n + f, 4}};
        qb_status st = dqs ? qb_skin_dqs(ctx, palette, P, &d) : qb_skin_lbs(ctx, palette, P, &d);
        if (st) return st;
    }
    return QB_OK;
}

static skinned skin_all(const character *c, const float *model, int dqs)
{
    const qb_asset *a = c->asset;
    skinned s = {.first = xalloc((a->mesh_count + 1) * sizeof(size_t))};
    for (size_t m = 0; m < a->mesh_count; m++) s.first[m + 1] = s.first[m] + a->meshes[m].vertex_count;
    size_t V = s.first[a->mesh_count];
    s.pos = xalloc(3 * V * sizeof(float) + 1);
    s.nrm = xalloc(3 * V * sizeof(float) + 1);
    for (size_t m = 0; m < a->mesh_count; m++) {
        const qb_asset_mesh *me = &a->meshes[m];
        const size_t n = me->vertex_count, P = me->palette_count;
        float *pal = xalloc(12 * P * sizeof(float));
        if (qb_palette_matrices_affine(c->ctx, model, a->joint_count, me->joint_remap, me->inverse_bind, P, pal))
            fail_lib(c, "palette");
        float *op = s.pos + 3 * s.first[m], *on = s.nrm + 3 * s.first[m];
        if (dqs) {
            float *dq = xalloc(8 * P * sizeof(float));
            if (qb_palette_dual_quats_from_matrices(c->ctx, pal, P, dq)) fail_lib(c, "dqs palette");
            if (skin_parts(c->ctx, me, dq, P, 1, me->normals.x, me->normals.y, me->normals.z, op, on))
                fail_lib(c, "dqs skinning");
            free(dq);
        } else if (!me->normals.x) {
            if (skin_parts(c->ctx, me, pal, P, 0, NULL, NULL, NULL, op, on)) fail_lib(c, "lbs skinning");
        } else {
            /* A normal goes by the inverse transpose of the blended matrix A_v (A_v n is only
             * parallel to it when A_v is a similarity; rigs carry per-axis scales): skinning the
             * basis vectors e_x, e_y, e_z as normals gives A_v's columns from the library's own
             * blend, and cof(A_v) = det(A_v) A_v^-T turns the file's normal. */
            float *basis = xalloc(3 * n * sizeof(float)), *col = xalloc(9 * n * sizeof(float));
            for (int k = 0; k < 3; k++) {
                for (size_t v = 0; v < 3 * n; v++) basis[v] = v / n == (size_t)k;
                if (skin_parts(c->ctx, me, pal, P, 0, basis, basis + n, basis + 2 * n, op,
                               col + 3 * n * (size_t)k))
                    fail_lib(c, "lbs skinning");
            }
            for (size_t v = 0; v < n; v++) {
                double A[3][3]; /* A[r][k]: row r, column k */
                for (int k = 0; k < 3; k++)
                    for (int r = 0; r < 3; r++) A[r][k] = col[3 * n * (size_t)k + (size_t)r * n + v];
                double C[3][3];
                for (int r = 0; r < 3; r++)
                    for (int k = 0; k < 3; k++)
                        C[r][k] = A[(r + 1) % 3][(k + 1) % 3] * A[(r + 2) % 3][(k + 2) % 3] -
                                  A[(r + 1) % 3][(k + 2) % 3] * A[(r + 2) % 3][(k + 1) % 3];
                double det = A[0][0] * C[0][0] + A[0][1] * C[0][1] + A[0][2] * C[0][2];
                double nv[3] = {me->normals.x[v], me->normals.y[v], me->normals.z[v]};
                for (int r = 0; r < 3; r++)
                    on[(size_t)r * n + v] = (float)((det < 0 ? -1 : 1) *
                                                    (C[r][0] * nv[0] + C[r][1] * nv[1] + C[r][2] * nv[2]));
            }
            free(basis), free(col);
        }
        free(pal);
        /* unit normals out */
        if (me->normals.x)
            for (size_t v = 0; v < n; v++) {
                double x = on[v], y = on[n + v], z = on[2 * n + v], l = sqrt(x * x + y * y + z * z);
                if (l > 0) on[v] = (float)(x / l), on[n + v] = (float)(y / l), on[2 * n + v] = (float)(z / l);
            }
    }
    return s;
}

static void free_skinned(skinned *s)
{
    free(s->pos);
    free(s->nrm);
    free(s->first);
}

/* ---- output ---- */
static void open_out(const char *path)
{
    char err[4400];
    if (qb_outfile_open(&g_out, path, err, sizeof err)) die("%s", err);
}

static void commit_out(void)
{
    char err[4400];
    if (qb_outfile_commit(&g_out, err, sizeof err)) die("%s", err);
}

/* a CSV field: quoted (RFC 4180) when it holds a comma, a quote or a line break */
static void put_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"') fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

/* ---- commands ---- */
static int cmd_info(const options *o)
{
    character c = open_character(o, 0);
    const qb_asset *a = c.asset;
    printf("%s\n", o->file);
    printf("joints: %zu%s\n", a->joint_count, a->rest_uniform ? "" : " (per-axis scales)");
    for (size_t j = 0; j < a->joint_count; j++)
        printf("  %4zu  parent %5d  %s\n", j, a->parents[j], a->joint_names[j]);
    printf("clips: %zu\n", a->clip_count);
    for (size_t k = 0; k < a->clip_count; k++) {
        const qb_asset_clip *cl = &a->clips[k];
        size_t tot[3] = {0, 0, 0}, animated = 0;
        for (size_t j = 0; j < a->joint_count; j++) {
            animated += cl->keys[3 * j] + cl->keys[3 * j + 1] + cl->keys[3 * j + 2] > 0;
            for (int ch = 0; ch < 3; ch++) tot[ch] += cl->keys[3 * j + ch];
        }
        printf("  %zu '%s': %.6g s (%.6g ticks a second), %zu joints animated, keys: position %zu, "
               "rotation %zu, scale %zu\n", k, cl->name, (double)cl->duration, cl->ticks_per_second,
               animated, tot[0], tot[1], tot[2]);
        for (size_t j = 0; j < a->joint_count; j++)
            if (cl->keys[3 * j] + cl->keys[3 * j + 1] + cl->keys[3 * j + 2])
                printf("      %-32s position %6zu  rotation %6zu  scale %6zu\n", a->joint_names[j],
                       cl->keys[3 * j], cl->keys[3 * j + 1], cl->keys[3 * j + 2]);
    }
    printf("meshes: %zu\n", a->mesh_count);
    for (size_t m = 0; m < a->mesh_count; m++) {
        const qb_asset_mesh *me = &a->meshes[m];
        printf("  %zu '%s': %zu vertices (%zu after welding), %zu triangles, at most %d influences, "
               "%zu palette entries%s\n", m, me->name, me->source_vertex_count, me->vertex_count,
               me->triangle_count, me->influences, me->palette_count, me->normals.x ? "" : ", no normals");
        printf("      parts:");
        for (size_t p = 0; p < me->part_count; p++)
            printf(" %zu vertices with %d influence%s%s", me->parts[p].count, me->parts[p].influences,
                   me->parts[p].influences > 1 ? "s" : "", p + 1 < me->part_count ? "," : "\n");
        printf("      weights renormalised on %zu vertices, truncated to 8 on %zu, %zu vertices "
               "without weight follow the mesh's node\n", me->renormalised, me->truncated, me->unweighted);
    }
    printf("left out: %zu\n", a->refused_count);
    for (size_t r = 0; r < a->refused_count; r++) printf("  %s\n", a->refused[r]);
    close_character(&c);
    return 0;
}

static int cmd_sample(const options *o)
{
    if (!o->times == !(o->fps > 0)) die("qbatch-anim: sample: give exactly one of --times and --fps");
    character c = open_character(o, QB_ASSET_NEED_SKELETON);
    const qb_asset *a = c.asset;
    size_t n = o->time_count;
    double *times = o->times;
    if (o->fps > 0) {
        double dur = c.clip ? c.clip->duration : 0;
        double cnt = floor(dur * o->fps * (1 + 1e-12)) + 1;
        if (cnt > 1e8) die("qbatch-anim: --fps %g over %g s is more than 1e8 times", o->fps, dur);
        n = (size_t)cnt;
        times = xalloc(n * sizeof *times);
        for (size_t i = 0; i < n; i++) times[i] = (double)i / o->fps;
    }
    const size_t J = a->joint_count, chunk = 4096;
    if (g_progress < 0) g_progress = isatty(2) && n * J > 2000000;
    poses p = make_poses(n < chunk ? n : chunk, J);
    open_out(o->out ? o->out : "-");
    FILE *f = g_out.f;
    fputs("time,joint,name,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23\n", f);
    for (size_t i0 = 0; i0 < n; i0 += chunk) {
        size_t m = n - i0 < chunk ? n - i0 : chunk;
        p.n = m;
        poses q = p;
        /* the crowd layout of m instances inside the chunk-sized buffer */
        size_t mm = m * J;
        float *b = p.buf;
        q.pose = (qb_pose3_soa){{b, b + mm, b + 2 * mm, b + 3 * mm}, {b + 4 * mm, b + 5 * mm, b + 6 * mm},
                                {b + 7 * mm, b + 8 * mm, b + 9 * mm}};
        pose_at(&c, times + i0, m, &q);
        for (size_t i = 0; i < m; i++) {
            double t = times[i0 + i];
            if (c.clip) t = fmin(fmax(t, 0.0), (double)c.clip->duration);
            for (size_t j = 0; j < J; j++) {
                const float *M = q.model + 12 * (i * J + j);
                fprintf(f, "%.9g,%zu,", t, j);
                put_field(f, a->joint_names[j]);
                for (int e = 0; e < 12; e++) fprintf(f, ",%.9g", (double)M[e]);
                fputc('\n', f);
            }
        }
        progress("sampling", i0 + m, n);
    }
    commit_out();
    free(p.buf);
    free(p.model);
    if (times != o->times) free(times);
    close_character(&c);
    return 0;
}

static const char *extension(const char *path)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    return dot && (!slash || dot > slash) ? dot + 1 : "";
}

static int cmd_skin(const options *o)
{
    if (!o->have_time) die("qbatch-anim: skin: give --time T");
    if (!o->out) die("qbatch-anim: skin: give -o OUT (.csv, .ply or .obj)");
    const char *ext = extension(o->out);
    int fmt = !strcasecmp(ext, "csv") ? 0 : !strcasecmp(ext, "ply") ? 1 : !strcasecmp(ext, "obj") ? 2 : -1;
    if (fmt < 0 && !strcmp(o->out, "-")) fmt = 0;
    if (fmt < 0) die("qbatch-anim: -o %s: expected a .csv, .ply or .obj file", o->out);
    character c = open_character(o, QB_ASSET_NEED_MESH);
    const qb_asset *a = c.asset;
    poses p = make_poses(1, a->joint_count);
    pose_at(&c, &o->time, 1, &p);
    skinned s = skin_all(&c, p.model, o->dqs);
    size_t total = 0, tris = 0;
    for (size_t m = 0; m < a->mesh_count; m++)
        total += a->meshes[m].source_vertex_count, tris += a->meshes[m].triangle_count;
    open_out(o->out);
    FILE *f = g_out.f;
    if (fmt == 0) fputs("vertex,x,y,z,nx,ny,nz\n", f);
    else if (fmt == 1)
        fprintf(f, "ply\nformat ascii 1.0\ncomment qbatch-anim skin %s\nelement vertex %zu\n"
                   "property float x\nproperty float y\nproperty float z\nproperty float nx\n"
                   "property float ny\nproperty float nz\nelement face %zu\n"
                   "property list uchar int vertex_indices\nend_header\n", o->file, total, tris);
    else fprintf(f, "# qbatch-anim skin %s at %g s\n", o->file, o->time);
    size_t vbase = 0;
    for (size_t m = 0; m < a->mesh_count; m++) {
        const qb_asset_mesh *me = &a->meshes[m];
        const size_t n = me->vertex_count;
        const float *P = s.pos + 3 * s.first[m], *N = s.nrm + 3 * s.first[m];
        if (fmt == 2) fprintf(f, "o %s\n", me->name[0] ? me->name : "mesh");
        for (size_t v = 0; v < me->source_vertex_count; v++) {
            size_t w = me->source_vertex[v];
            double x = P[w], y = P[n + w], z = P[2 * n + w];
            if (fmt == 0) {
                fprintf(f, "%zu,%.9g,%.9g,%.9g,", vbase + v, x, y, z);
                if (me->normals.x) fprintf(f, "%.9g,%.9g,%.9g\n", (double)N[w], (double)N[n + w], (double)N[2 * n + w]);
                else fputs(",,\n", f);
            } else if (fmt == 1) {
                fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g\n", x, y, z, me->normals.x ? (double)N[w] : 0.0,
                        me->normals.x ? (double)N[n + w] : 0.0, me->normals.x ? (double)N[2 * n + w] : 0.0);
            } else {
                fprintf(f, "v %.9g %.9g %.9g\n", x, y, z);
                if (me->normals.x) fprintf(f, "vn %.9g %.9g %.9g\n", (double)N[w], (double)N[n + w], (double)N[2 * n + w]);
            }
        }
        if (fmt == 2)
            for (size_t t = 0; t < me->triangle_count; t++) {
                const uint32_t *tr = me->triangles + 3 * t;
                size_t i0 = vbase + tr[0] + 1, i1 = vbase + tr[1] + 1, i2 = vbase + tr[2] + 1;
                if (me->normals.x) fprintf(f, "f %zu//%zu %zu//%zu %zu//%zu\n", i0, i0, i1, i1, i2, i2);
                else fprintf(f, "f %zu %zu %zu\n", i0, i1, i2);
            }
        vbase += me->source_vertex_count;
    }
    if (fmt == 1) {
        vbase = 0;
        for (size_t m = 0; m < a->mesh_count; m++) {
            const qb_asset_mesh *me = &a->meshes[m];
            for (size_t t = 0; t < me->triangle_count; t++) {
                const uint32_t *tr = me->triangles + 3 * t;
                fprintf(f, "3 %zu %zu %zu\n", vbase + tr[0], vbase + tr[1], vbase + tr[2]);
            }
            vbase += me->source_vertex_count;
        }
    }
    commit_out();
    free_skinned(&s);
    free(p.buf);
    free(p.model);
    close_character(&c);
    return 0;
}

/* the bones of one pose as segments from each joint's parent to it */
static size_t bones_of(const qb_asset *a, const float *model, float *seg)
{
    size_t n = 0;
    for (size_t j = 0; j < a->joint_count; j++) {
        int p = a->parents[j];
        if (p < 0) continue;
        const float *A = model + 12 * (size_t)p, *B = model + 12 * j;
        float s[6] = {A[3], A[7], A[11], B[3], B[7], B[11]};
        memcpy(seg + 6 * n++, s, sizeof s);
    }
    return n;
}

static int cmd_render(const options *o)
{
    if (!o->times || o->time_count == 0) die("qbatch-anim: render: give --times T1,T2,...");
    if (o->time_count > 16) die("qbatch-anim: render: at most 16 times (got %zu)", o->time_count);
    if (!o->out) die("qbatch-anim: render: give -o OUT.png");
    if (strcasecmp(extension(o->out), "png")) die("qbatch-anim: -o %s: expected a .png file", o->out);
    character c = open_character(o, QB_ASSET_NEED_SKELETON);
    const qb_asset *a = c.asset;
    const size_t panels = o->time_count, J = a->joint_count;
    if (g_progress < 0) g_progress = isatty(2);
    /* framing: the skinned meshes (or the joints) at 24 times over the whole clip */
    enum { FRAMES = 24 };
    size_t V = 0;
    for (size_t m = 0; m < a->mesh_count; m++) V += a->meshes[m].vertex_count;
    size_t per = V ? V : J;
    float *frame = xalloc(3 * per * FRAMES * sizeof(float));
    double ft[FRAMES];
    for (int k = 0; k < FRAMES; k++) ft[k] = c.clip ? c.clip->duration * k / (FRAMES - 1) : 0;
    poses fp = make_poses(FRAMES, J);
    pose_at(&c, ft, FRAMES, &fp);
    size_t fc = 0;
    for (int k = 0; k < FRAMES; k++) {
        const float *model = fp.model + 12 * J * (size_t)k;
        if (V) {
            skinned s = skin_all(&c, model, o->dqs);
            for (size_t v = 0; v < V; v++) {
                size_t m = 0;
                while (v >= s.first[m + 1]) m++;
                size_t n = a->meshes[m].vertex_count, w = v - s.first[m];
                const float *P = s.pos + 3 * s.first[m];
                frame[3 * fc] = P[w], frame[3 * fc + 1] = P[n + w], frame[3 * fc + 2] = P[2 * n + w];
                fc++;
            }
            free_skinned(&s);
        } else
            for (size_t j = 0; j < J; j++, fc++)
                for (int e = 0; e < 3; e++) frame[3 * fc + e] = model[12 * j + 4 * e + 3];
        progress("framing", (size_t)k + 1, FRAMES);
    }
    free(fp.buf);
    free(fp.model);
    /* the panels */
    poses p = make_poses(panels, J);
    pose_at(&c, o->times, panels, &p);
    qb_render_panel *pan = xalloc(panels * sizeof *pan);
    skinned *sk = xalloc(panels * sizeof *sk);
    qb_render_mesh *meshes = xalloc((panels * a->mesh_count + 1) * sizeof *meshes);
    float *bones = xalloc(6 * (J + 1) * panels * sizeof(float));
    char (*labels)[48] = xalloc(panels * sizeof *labels);
    uint32_t **tris = xalloc((a->mesh_count + 1) * sizeof *tris);
    /* triangles over welded vertices */
    for (size_t m = 0; m < a->mesh_count; m++) {
        const qb_asset_mesh *me = &a->meshes[m];
        tris[m] = xalloc(3 * me->triangle_count * sizeof(uint32_t) + 1);
        for (size_t t = 0; t < 3 * me->triangle_count; t++) tris[m][t] = me->source_vertex[me->triangles[t]];
    }
    for (size_t i = 0; i < panels; i++) {
        const float *model = p.model + 12 * J * i;
        sk[i] = skin_all(&c, model, o->dqs);
        for (size_t m = 0; m < a->mesh_count; m++) {
            const qb_asset_mesh *me = &a->meshes[m];
            const size_t n = me->vertex_count;
            const float *P = sk[i].pos + 3 * sk[i].first[m];
            meshes[i * a->mesh_count + m] = (qb_render_mesh){n, P, P + n, P + 2 * n, me->triangle_count, tris[m]};
        }
        double t = c.clip ? fmin(fmax(o->times[i], 0.0), (double)c.clip->duration) : 0;
        snprintf(labels[i], sizeof labels[i], "t = %.2f s", t);
        pan[i] = (qb_render_panel){.mesh_count = a->mesh_count, .meshes = meshes + i * a->mesh_count,
                                   .bone_count = bones_of(a, model, bones + 6 * J * i),
                                   .bones = bones + 6 * J * i, .label = labels[i]};
    }
    qb_render_view view = {.width = 480, .height = 640, .yaw_deg = o->yaw, .pitch_deg = o->pitch, .up_axis = 1};
    char err[4400];
    if (qb_render_png(o->out, pan, panels, &view, frame, fc, err, sizeof err)) die("%s", err);
    for (size_t i = 0; i < panels; i++) free_skinned(&sk[i]);
    for (size_t m = 0; m < a->mesh_count; m++) free(tris[m]);
    free(tris), free(sk), free(pan), free(meshes), free(bones), free(labels), free(frame);
    free(p.buf), free(p.model);
    close_character(&c);
    return 0;
}

int main(int argc, char **argv)
{
    options o;
    char err[512];
    switch (qb_anim_parse_args(argc, argv, &o, err, sizeof err)) {
    case QB_CLI_HELP: fputs(usage_text, stdout); return 0;
    case QB_CLI_VERSION: printf("qbatch-anim %s\n", qb_version_string()); return 0;
    case QB_CLI_ERROR: die("qbatch-anim: %s", err);
    default: break;
    }
    if (o.progress >= 0) g_progress = o.progress;
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    int rc = !strcmp(o.cmd, "info")     ? cmd_info(&o)
             : !strcmp(o.cmd, "sample") ? cmd_sample(&o)
             : !strcmp(o.cmd, "skin")   ? cmd_skin(&o)
                                        : cmd_render(&o);
    qb_anim_args_free(&o);
    return rc;
}
