/*
 * The asset layer (qb_asset_load) on Debian's assimp-testmodels: what each file holds
 * (joints in topological order, clips, key counts, meshes, influences), the skinning
 * streams' invariants (weights normalised, palette entries in range, the weld map exact),
 * the bind pose round trip (model-space rest matrix x inverse bind = the mesh's node, the
 * affine jobs of qbatch_anim.h), and the refusals: missing, directory, empty, truncated and
 * unreadable files, what the flags ask for, bad arguments. The models' directory is argv[1]
 * (or QBT_ASSET_MODELS); without it every case skips.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <setjmp.h>
#include <stdarg.h>

#include <cmocka.h>

#include "qbatch/qbatch_anim.h"
#include "qbatch/qbatch_asset.h"

static const char *g_models;
static char g_tmp[256];

static qb_context *ctx_new(void)
{
    qb_context *ctx = NULL;
    assert_int_equal(qb_context_create(NULL, &ctx), QB_OK);
    return ctx;
}

static const char *model(const char *rel)
{
    static char buf[1024];
    if (!g_models) skip();
    snprintf(buf, sizeof buf, "%s/%s", g_models, rel);
    if (access(buf, R_OK)) skip();
    return buf;
}

static qb_asset *load(qb_context *ctx, const char *rel, unsigned flags)
{
    qb_asset *a = NULL;
    qb_status st = qb_asset_load(ctx, model(rel), flags, &a);
    if (st) fail_msg("%s: %s", rel, qb_context_last_error(ctx));
    return a;
}

typedef struct {
    const char *file;
    size_t joints, clips, meshes;
    float duration;
    int influences; /* of mesh 0 */
    size_t source_vertices; /* of all meshes */
    const char *first_joint;
} expect;

/* what assimp 5.2 reads from the files (its own counts, checked once by hand with assimp's
 * C API): joints = bones, animated nodes and their ancestors below the scene root; a BVH
 * clip's ticks are its frames, its ticks per second 1 / Frame Time */
static const expect g_expect[] = {
    {"BVH/01_01.bvh", 38, 1, 1, 2751 * 0.0083333f, 1, 492, "Hips"},
    {"X/BCN_Epileptic.X", 57, 1, 3, 15840.0f / 4800, 3, 15378, "Torso"},
    {"FBX/animation_with_skeleton.fbx", 15, 1, 1, 20.0f / 24, 6, 4224, "Armature"},
    {"glTF2/simple_skin/simple_skin.gltf", 2, 1, 1, 5.5f, 2, 10, "nodes[1]"},
};

static void check_streams(const qb_asset *a, const char *file)
{
    for (size_t j = 0; j < a->joint_count; j++) {
        if (a->parents[j] < -1 || a->parents[j] >= (int)j) fail_msg("%s: joint %zu parent %d", file, j, a->parents[j]);
        if (!a->joint_names[j]) fail_msg("%s: joint %zu has no name", file, j);
        double n = 0;
        n += a->rest.rotation.x[j] * a->rest.rotation.x[j] + a->rest.rotation.y[j] * a->rest.rotation.y[j];
        n += a->rest.rotation.z[j] * a->rest.rotation.z[j] + a->rest.rotation.w[j] * a->rest.rotation.w[j];
        if (fabs(n - 1) > 1e-5) fail_msg("%s: joint %zu rest rotation norm^2 %g", file, j, n);
    }
    for (size_t m = 0; m < a->mesh_count; m++) {
        const qb_asset_mesh *me = &a->meshes[m];
        const int K = me->influences;
        assert_true(K >= 1 && K <= QB_ASSET_MAX_INFLUENCES);
        assert_true(me->vertex_count >= 1 && me->vertex_count <= me->source_vertex_count);
        for (size_t b = 0; b < me->palette_count; b++) assert_true(me->joint_remap[b] < a->joint_count);
        /* parts: contiguous, covering every vertex, by increasing influence count, the last
         * at the mesh's most; every influence of a part real (weight > 0), sorted, summing to 1 */
        size_t next = 0;
        for (size_t p = 0; p < me->part_count; p++) {
            const qb_asset_part *pt = &me->parts[p];
            const size_t k = (size_t)pt->influences;
            assert_int_equal(pt->first, next);
            assert_true(pt->count > 0 && k >= 1 && (p == 0 || pt->influences > me->parts[p - 1].influences));
            next += pt->count;
            for (size_t v = 0; v < pt->count; v++) {
                double sum = 0;
                for (size_t e = 0; e < k; e++) {
                    float w = pt->weights[v * k + e];
                    if (!(w > 0)) fail_msg("%s: mesh %zu vertex %zu weight %zu is %g", file, m, pt->first + v, e, (double)w);
                    if (e > 0 && w > pt->weights[v * k + e - 1])
                        fail_msg("%s: mesh %zu vertex %zu: weights not sorted", file, m, pt->first + v);
                    sum += w;
                    if (pt->joints[v * k + e] >= me->palette_count)
                        fail_msg("%s: mesh %zu vertex %zu: palette entry out of range", file, m, pt->first + v);
                }
                if (fabs(sum - 1) > 1e-6) fail_msg("%s: mesh %zu vertex %zu: weights sum to %.9g", file, m, pt->first + v, sum);
            }
        }
        assert_int_equal(next, me->vertex_count);
        assert_int_equal(me->parts[me->part_count - 1].influences, K);
        /* every source vertex maps to a welded one with its position */
        for (size_t v = 0; v < me->source_vertex_count; v++)
            assert_true(me->source_vertex[v] < me->vertex_count);
        for (size_t t = 0; t < 3 * me->triangle_count; t++) assert_true(me->triangles[t] < me->source_vertex_count);
    }
}

static void test_models(void **state)
{
    (void)state;
    qb_context *ctx = ctx_new();
    for (size_t i = 0; i < sizeof g_expect / sizeof g_expect[0]; i++) {
        const expect *e = &g_expect[i];
        qb_asset *a = load(ctx, e->file, QB_ASSET_NEED_SKELETON | QB_ASSET_NEED_ANIMATION | QB_ASSET_NEED_MESH);
        if (a->joint_count != e->joints) fail_msg("%s: %zu joints, expected %zu", e->file, a->joint_count, e->joints);
        assert_int_equal(a->clip_count, e->clips);
        assert_int_equal(a->mesh_count, e->meshes);
        assert_string_equal(a->joint_names[0], e->first_joint);
        assert_true(fabsf(a->clips[0].duration - e->duration) < 1e-6f * e->duration);
        assert_int_equal(qb_clip_track_count(a->clips[0].clip), a->joint_count);
        assert_int_equal(a->meshes[0].influences, e->influences);
        size_t src = 0;
        for (size_t m = 0; m < a->mesh_count; m++) src += a->meshes[m].source_vertex_count;
        assert_int_equal(src, e->source_vertices);
        check_streams(a, e->file);
        qb_asset_destroy(a);
    }
    qb_context_destroy(ctx);
}

/* key counts as the file gives them; the FBX weights' sums (0.94 to 1.38) renormalised */
static void test_details(void **state)
{
    (void)state;
    qb_context *ctx = ctx_new();
    qb_asset *a = load(ctx, "BVH/01_01.bvh", 0);
    assert_string_equal(a->joint_names[0], "Hips");
    assert_int_equal(a->clips[0].keys[0], 2752); /* Hips: position, rotation, scale */
    assert_int_equal(a->clips[0].keys[1], 2752);
    assert_int_equal(a->clips[0].keys[2], 1);
    assert_int_equal(a->clips[0].keys[3 * 1 + 0], 1); /* LHipJoint: its OFFSET only */
    assert_true(fabs(a->clips[0].ticks_per_second - 1 / 0.0083333) < 1e-3); /* Frame Time: .0083333, read as a float */
    assert_int_equal(a->parents[0], -1);
    assert_true(a->meshes[0].renormalised == 0 && a->meshes[0].truncated == 0);
    qb_asset_destroy(a);
    a = load(ctx, "FBX/animation_with_skeleton.fbx", 0);
    assert_true(a->meshes[0].renormalised > 0);
    assert_int_equal(a->meshes[0].truncated, 0);
    assert_int_equal(a->meshes[0].unweighted, 0);
    qb_asset_destroy(a);
    a = load(ctx, "glTF2/simple_skin/simple_skin.gltf", 0);
    assert_null(a->meshes[0].normals.x); /* the file has none */
    qb_asset_destroy(a);
    qb_context_destroy(ctx);
}

/* welding is exact: without it every file vertex is one vertex (a permutation, by influence
 * count); with it each file vertex's welded vertex holds its position, normal and influences
 * bit for bit */
/* vertex v's influences: its part's count, palette entries and weights */
static int influences_of(const qb_asset_mesh *me, size_t v, const uint16_t **j, const float **w)
{
    for (size_t p = 0; p < me->part_count; p++) {
        const qb_asset_part *pt = &me->parts[p];
        if (v >= pt->first && v < pt->first + pt->count) {
            *j = pt->joints + (v - pt->first) * (size_t)pt->influences;
            *w = pt->weights + (v - pt->first) * (size_t)pt->influences;
            return pt->influences;
        }
    }
    fail_msg("vertex %zu is in no part", v);
    return 0;
}

static void test_weld(void **state)
{
    (void)state;
    qb_context *ctx = ctx_new();
    qb_asset *w = load(ctx, "X/BCN_Epileptic.X", 0), *r = load(ctx, "X/BCN_Epileptic.X", QB_ASSET_NO_WELD);
    assert_int_equal(w->mesh_count, r->mesh_count);
    for (size_t m = 0; m < w->mesh_count; m++) {
        const qb_asset_mesh *a = &w->meshes[m], *b = &r->meshes[m];
        assert_int_equal(b->vertex_count, b->source_vertex_count);
        char *seen = calloc(b->vertex_count, 1);
        for (size_t v = 0; v < b->source_vertex_count; v++) {
            assert_false(seen[b->source_vertex[v]]); /* a permutation */
            seen[b->source_vertex[v]] = 1;
        }
        free(seen);
        assert_true(a->vertex_count < b->vertex_count); /* the X file repeats corners */
        assert_int_equal(a->influences, b->influences);
        for (size_t v = 0; v < b->source_vertex_count; v++) {
            size_t u = a->source_vertex[v], t = b->source_vertex[v];
            assert_memory_equal(&a->positions.x[u], &b->positions.x[t], sizeof(float));
            assert_memory_equal(&a->positions.y[u], &b->positions.y[t], sizeof(float));
            assert_memory_equal(&a->positions.z[u], &b->positions.z[t], sizeof(float));
            assert_memory_equal(&a->normals.z[u], &b->normals.z[t], sizeof(float));
            const uint16_t *ja, *jb;
            const float *wa, *wb;
            int ka = influences_of(a, u, &ja, &wa), kb = influences_of(b, t, &jb, &wb);
            assert_int_equal(ka, kb);
            assert_memory_equal(wa, wb, (size_t)ka * sizeof(float));
            assert_memory_equal(ja, jb, (size_t)ka * sizeof(uint16_t));
        }
    }
    qb_asset_destroy(w);
    qb_asset_destroy(r);
    qb_context_destroy(ctx);
}

/* the bind pose round trip: the rest pose's model-space matrices times each palette entry's
 * inverse bind give the mesh's node matrix, for a file whose rest pose is its bind pose (the
 * BVH: assimp builds its mesh from the rest pose; the X, FBX and glTF test files were posed
 * after binding, so their rest poses skin elsewhere); bound relative to the matrix's size
 * (float inputs, one product of two affine maps) */
static void test_bind_round_trip(void **state)
{
    (void)state;
    static const char *const files[] = {"BVH/01_01.bvh", "BVH/Boxing_Toes.bvh"};
    qb_context *ctx = ctx_new();
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
        qb_asset *a = load(ctx, files[f], 0);
        float *model = malloc(12 * a->joint_count * sizeof(float));
        assert_int_equal(qb_local_to_model_affine(ctx, a->parents, a->joint_count, a->rest, model), QB_OK);
        for (size_t m = 0; m < a->mesh_count; m++) {
            const qb_asset_mesh *me = &a->meshes[m];
            float *pal = malloc(12 * me->palette_count * sizeof(float));
            assert_int_equal(qb_palette_matrices_affine(ctx, model, a->joint_count, me->joint_remap,
                                                        me->inverse_bind, me->palette_count, pal), QB_OK);
            double size = 0;
            for (int e = 0; e < 12; e++) size = fmax(size, fabs(me->node_matrix[e]));
            for (size_t b = 0; b < me->palette_count; b++)
                for (int e = 0; e < 12; e++) {
                    double d = fabs((double)pal[12 * b + e] - me->node_matrix[e]);
                    if (d > 2e-5 * (1 + size))
                        fail_msg("%s mesh %zu entry %zu [%d]: %.9g, node %.9g", files[f], m, b, e,
                                 (double)pal[12 * b + e], (double)me->node_matrix[e]);
                }
            free(pal);
        }
        free(model);
        qb_asset_destroy(a);
    }
    qb_context_destroy(ctx);
}

static void expect_refusal(qb_context *ctx, const char *path, unsigned flags, const char *needle)
{
    qb_asset *a = (qb_asset *)(uintptr_t)1;
    qb_status st = qb_asset_load(ctx, path, flags, &a);
    if (st != QB_ERR_INVALID_INPUT) fail_msg("%s: status %d (%s)", path, st, qb_context_last_error(ctx));
    assert_null(a);
    const char *msg = qb_context_last_error(ctx);
    if (strncmp(msg, path, strlen(path))) fail_msg("message does not start with the path: %s", msg);
    if (needle && !strstr(msg, needle)) fail_msg("message lacks '%s': %s", needle, msg);
}

static const char *tmp_file(const char *name, const void *data, size_t len)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", g_tmp, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    if (len) assert_int_equal(fwrite(data, 1, len, f), len);
    fclose(f);
    return path;
}

/* more than 8 influences: the 8 largest kept, divided by their sum (0.95 here), counted as
 * truncated; QB_ASSET_NO_TRUNCATE refuses instead (an SMD file: assimp keeps all its links) */
static void test_truncation(void **state)
{
    (void)state;
    static const float w[10] = {0.3f, 0.2f, 0.1f, 0.1f, 0.08f, 0.07f, 0.06f, 0.04f, 0.03f, 0.02f};
    char smd[4096];
    int n = snprintf(smd, sizeof smd, "version 1\nnodes\n");
    for (int b = 0; b < 10; b++) n += snprintf(smd + n, sizeof smd - (size_t)n, "%d \"bone%d\" %d\n", b, b, b - 1);
    n += snprintf(smd + n, sizeof smd - (size_t)n, "end\nskeleton\ntime 0\n");
    for (int b = 0; b < 10; b++) n += snprintf(smd + n, sizeof smd - (size_t)n, "%d %d 0 0 0 0 0\n", b, b > 0);
    n += snprintf(smd + n, sizeof smd - (size_t)n, "end\ntriangles\nmat.bmp\n0 0 0 0 0 0 1 0 0 10");
    for (int b = 0; b < 10; b++) n += snprintf(smd + n, sizeof smd - (size_t)n, " %d %g", b, (double)w[b]);
    n += snprintf(smd + n, sizeof smd - (size_t)n, "\n0 1 0 0 0 0 1 1 0 1 1 1.0\n0 0 1 0 0 0 1 0 1 1 2 1.0\nend\n");
    const char *path = tmp_file("ten.smd", smd, (size_t)n);
    qb_context *ctx = ctx_new();
    qb_asset *a;
    if (qb_asset_load(ctx, path, 0, &a)) fail_msg("%s", qb_context_last_error(ctx));
    const qb_asset_mesh *me = &a->meshes[0];
    assert_int_equal(me->truncated, 1);
    assert_int_equal(me->renormalised, 0); /* the file's ten weights sum to 1 */
    assert_int_equal(me->influences, 8);
    const qb_asset_part *p = &me->parts[me->part_count - 1];
    assert_int_equal(p->influences, 8);
    assert_int_equal(p->count, 1);
    for (int k = 0; k < 8; k++) {
        assert_true(fabsf(p->weights[k] - w[k] / 0.95f) < 1e-6f);
        char name[8];
        snprintf(name, sizeof name, "bone%d", k);
        assert_string_equal(a->joint_names[me->joint_remap[p->joints[k]]], name);
    }
    qb_asset_destroy(a);
    expect_refusal(ctx, path, QB_ASSET_NO_TRUNCATE, "more than 8");
    qb_context_destroy(ctx);
}

static void test_refusals(void **state)
{
    (void)state;
    qb_context *ctx = ctx_new();
    char path[1024];
    snprintf(path, sizeof path, "%s/no-such-file.gltf", g_tmp);
    expect_refusal(ctx, path, 0, "No such file");
    expect_refusal(ctx, g_tmp, 0, "directory");
    expect_refusal(ctx, tmp_file("empty.fbx", "", 0), 0, "empty");
    expect_refusal(ctx, tmp_file("garbage.gltf", "{ \"asset\": ", 11), 0, "assimp");
    /* a real file cut in half */
    FILE *f = fopen(model("FBX/animation_with_skeleton.fbx"), "rb");
    assert_non_null(f);
    static char buf[1 << 20];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    expect_refusal(ctx, tmp_file("half.fbx", buf, n / 2), 0, "assimp");
    /* what the flags ask for and the file lacks: a still mesh */
    static const char obj[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    const char *tri = tmp_file("triangle.obj", obj, sizeof obj - 1);
    expect_refusal(ctx, tri, QB_ASSET_NEED_SKELETON, "no skeleton");
    expect_refusal(ctx, tri, QB_ASSET_NEED_ANIMATION, "no animation");
    qb_asset *a;
    assert_int_equal(qb_asset_load(ctx, tri, QB_ASSET_NEED_MESH, &a), QB_OK);
    /* the mesh follows its node (no bones): one joint, weight 1 */
    assert_int_equal(a->mesh_count, 1);
    assert_int_equal(a->meshes[0].unweighted, 3);
    assert_int_equal(a->meshes[0].palette_count, 1);
    assert_true(a->meshes[0].parts[0].weights[0] == 1.0f);
    qb_asset_destroy(a);
    /* arguments */
    assert_int_equal(qb_asset_load(ctx, NULL, 0, &a), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_asset_load(ctx, tri, 0, NULL), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_asset_load(NULL, tri, 0, &a), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_asset_load(ctx, tri, 1u << 20, &a), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(ctx), "flags"));
    qb_asset_destroy(NULL);
    qb_context_destroy(ctx);
}

int main(int argc, char **argv)
{
    g_models = argc > 1 ? argv[1] : getenv("QBT_ASSET_MODELS");
    snprintf(g_tmp, sizeof g_tmp, "/tmp/qbatch-test-asset-XXXXXX");
    if (!mkdtemp(g_tmp)) return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_models),   cmocka_unit_test(test_details),
        cmocka_unit_test(test_weld),     cmocka_unit_test(test_bind_round_trip),
        cmocka_unit_test(test_truncation), cmocka_unit_test(test_refusals),
    };
    int r = cmocka_run_group_tests_name("asset", tests, NULL, NULL);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", g_tmp);
    if (system(cmd)) r |= 1;
    return r;
}
