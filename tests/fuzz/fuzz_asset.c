/*
 * libFuzzer harness for the asset layer (src/asset/, qb_asset_load): bytes through assimp into
 * qbatch's import. The first byte picks the file's extension, and so assimp's reader (BVH,
 * glTF, OBJ, X, Collada, MD5); the rest is the file, written to a scratch file (the loader
 * reads paths). A refused file must leave a message and no asset; an accepted one must hold
 * its invariants (topological parents, parts covering the welded vertices, every index inside
 * its array, weights finite and summing to 1, clips of one track a joint), and its clips must
 * sample and go through local to model on the CPU. A broken invariant aborts.
 * FUZZ_ASSET_VERBOSE=1 prints what each input reached (loaded, or the refusal);
 * FUZZ_ASSET_EXTS=bvh,obj limits a run to those readers.
 *
 * assimp's own readers are not qbatch's to fix: .ci/run replays the seed corpus alone
 * (regression mode, -runs=0); tests/fuzz/run.sh explores, and README's reliability section
 * says what a longer run found.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "qbatch/qbatch.h"
#include "qbatch/qbatch_anim.h"
#include "qbatch/qbatch_asset.h"

#define FUZZ_NAME "fuzz_asset"
#include "fuzz_util.h"

static const char *const exts[] = {"bvh", "gltf", "obj", "x", "dae", "md5mesh"};

static qb_context *g_ctx;
static char g_path[4096];

static void check_mesh(const qb_asset *a, const qb_asset_mesh *m)
{
    CHECK(m->influences >= 1 && m->influences <= QB_ASSET_MAX_INFLUENCES);
    size_t next = 0;
    for (size_t p = 0; p < m->part_count; p++) {
        const qb_asset_part *part = &m->parts[p];
        CHECK(part->first == next && part->influences >= 1 && part->influences <= m->influences);
        CHECK(p == 0 || part->influences > m->parts[p - 1].influences);
        for (size_t i = 0; i < part->count * (size_t)part->influences; i++) {
            CHECK(part->joints[i] < m->palette_count);
            CHECK(isfinite(part->weights[i]) && part->weights[i] >= 0);
        }
        for (size_t v = 0; v < part->count; v++) {
            double s = 0;
            for (int k = 0; k < part->influences; k++) s += part->weights[v * (size_t)part->influences + k];
            CHECK(fabs(s - 1) < 1e-4);
        }
        next += part->count;
    }
    CHECK(next == m->vertex_count);
    for (size_t b = 0; b < m->palette_count; b++) CHECK(m->joint_remap[b] < a->joint_count);
    for (size_t v = 0; v < m->source_vertex_count; v++) CHECK(m->source_vertex[v] < m->vertex_count);
    for (size_t t = 0; t < 3 * m->triangle_count; t++) CHECK(m->triangles[t] < m->source_vertex_count);
    CHECK(m->node_joint >= -1 && m->node_joint < (int)a->joint_count);
    for (size_t v = 0; v < m->vertex_count; v++) {
        volatile float x = m->positions.x[v] + m->positions.y[v] + m->positions.z[v]; /* readable */
        (void)x;
    }
}

/* every clip at its ends and middle, then local to model: statuses only (the values of a
 * fuzzed file mean nothing, but no call may crash or read outside its arrays) */
static void run_clips(const qb_asset *a)
{
    size_t J = a->joint_count;
    float *buf = malloc(7 * J * sizeof(float) * 2);
    CHECK(buf);
    qb_pose_soa local = {{buf, buf + J, buf + 2 * J, buf + 3 * J}, {buf + 4 * J, buf + 5 * J, buf + 6 * J}, NULL};
    float *mb = buf + 7 * J;
    qb_pose_soa model = {{mb, mb + J, mb + 2 * J, mb + 3 * J}, {mb + 4 * J, mb + 5 * J, mb + 6 * J}, NULL};
    for (size_t c = 0; c < a->clip_count; c++) {
        const qb_asset_clip *ac = &a->clips[c];
        CHECK(ac->clip && qb_clip_track_count(ac->clip) == J);
        const float times[] = {0.0f, 0.5f * ac->duration, ac->duration};
        for (int k = 0; k < 3; k++) {
            qb_sample_mode mode = {QB_INTERP_SLERP, QB_WRAP_CLAMP};
            if (qb_sample_clip(g_ctx, ac->clip, times[k], mode, NULL, local) != QB_OK) continue;
            qb_const_pose_soa l = {{local.rotation.x, local.rotation.y, local.rotation.z, local.rotation.w},
                                   {local.translation.x, local.translation.y, local.translation.z}, NULL};
            (void)qb_local_to_model(g_ctx, a->parents, J, l, model);
        }
    }
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t n)
{
    if (n < 1) return 0;
    if (!g_ctx) {
        qb_options o = {0};
        o.backend = QB_BACKEND_SCALAR;
        CHECK(qb_context_create(&o, &g_ctx) == QB_OK);
    }
    const char *ext = exts[data[0] % (sizeof exts / sizeof exts[0])];
    /* FUZZ_ASSET_EXTS=bvh,obj: explore those readers alone (others return at once), to get
     * past readers of assimp's that crash on their own */
    const char *only = getenv("FUZZ_ASSET_EXTS");
    if (only && !strstr(only, ext)) return 0;
    const char *tmp = getenv("TMPDIR");
    snprintf(g_path, sizeof g_path, "%s/qbatch-fuzz-asset-%ld.%s", tmp ? tmp : "/tmp", (long)getpid(), ext);
    FILE *f = fopen(g_path, "wb");
    CHECK(f);
    CHECK(fwrite(data + 1, 1, n - 1, f) == n - 1);
    CHECK(fclose(f) == 0);
    qb_asset *a = (qb_asset *)1;
    qb_status st = qb_asset_load(g_ctx, g_path, 0, &a);
    unlink(g_path);
    if (getenv("FUZZ_ASSET_VERBOSE")) /* for corpus upkeep: what each input reached */
        fprintf(stderr, "fuzz_asset: .%s: %s%s\n", ext, st == QB_OK ? "loaded" : "refused: ",
                st == QB_OK ? "" : qb_context_last_error(g_ctx));
    if (st != QB_OK) {
        CHECK(a == NULL);
        CHECK(qb_context_last_error(g_ctx)[0] != 0);
        return 0;
    }
    CHECK(a != NULL && a->joint_count <= 32767);
    for (size_t j = 0; j < a->joint_count; j++) {
        CHECK(a->parents[j] >= -1 && a->parents[j] < (int)j);
        CHECK(a->joint_names[j] != NULL);
    }
    for (size_t m = 0; m < a->mesh_count; m++) check_mesh(a, &a->meshes[m]);
    for (size_t r = 0; r < a->refused_count; r++) CHECK(a->refused[r] && a->refused[r][0]);
    if (a->joint_count) run_clips(a);
    qb_asset_destroy(a);
    return 0;
}
