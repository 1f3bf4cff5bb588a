/*
 * qb_asset_load: reads a file with assimp (no post-processing step but the validation of
 * its data structures, so vertices stay in the file's order and number), finds the
 * skeleton, then hands the animations to clips.c and the meshes to meshes.c.
 *
 * Joints: every node that is a bone of a mesh, animated by a channel, or the node of a mesh
 * with a vertex no bone weighs, and all their ancestors but the scene root (which is a
 * joint only when it is one of those itself), in the depth-first pre-order of the node tree,
 * so that every parent comes before its children.
 */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "../error.h"
#include "../ref/quat_double.h"
#include "asset.h"

void *qb_asset_grab(qb_asset_store *s, size_t bytes)
{
    if (s->block_count == s->block_cap) {
        size_t cap = s->block_cap ? 2 * s->block_cap : 32;
        void **b = realloc(s->blocks, cap * sizeof *b);
        if (!b) return NULL;
        s->blocks = b, s->block_cap = cap;
    }
    void *p = calloc(1, bytes ? bytes : 1);
    if (p) s->blocks[s->block_count++] = p;
    return p;
}

int qb_asset_refuse(qb_asset_store *s, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (s->refused_count == s->refused_cap) {
        size_t cap = s->refused_cap ? 2 * s->refused_cap : 8;
        char **r = realloc(s->refused, cap * sizeof *r);
        if (!r) return -1;
        s->refused = r, s->refused_cap = cap;
    }
    char *line = qb_asset_grab(s, strlen(buf) + 1);
    if (!line) return -1;
    memcpy(line, buf, strlen(buf) + 1);
    s->refused[s->refused_count++] = line;
    return 0;
}

const char *qb_asset_copy_name(qb_asset_store *s, const struct aiString *name)
{
    char *c = qb_asset_grab(s, name->length + 1);
    if (c) memcpy(c, name->data, name->length);
    return c;
}

static int same_name(const struct aiString *a, const struct aiString *b)
{
    return a->length == b->length && memcmp(a->data, b->data, a->length) == 0;
}

int qb_asset_node_named(const qb_asset_build *b, const struct aiString *name)
{
    for (size_t i = 0; i < b->node_count; i++)
        if (same_name(&b->nodes[i]->mName, name)) return (int)i;
    return -1;
}

int qb_asset_decompose(const struct aiMatrix4x4 *m, double q[4], double t[3], double s[3])
{
    const double a[9] = {m->a1, m->a2, m->a3, m->b1, m->b2, m->b3, m->c1, m->c2, m->c3};
    t[0] = m->a4, t[1] = m->b4, t[2] = m->c4;
    double r[9];
    for (int c = 0; c < 3; c++) {
        s[c] = sqrt(a[c] * a[c] + a[3 + c] * a[3 + c] + a[6 + c] * a[6 + c]);
        if (!(s[c] > 1e-30) || !isfinite(s[c])) return -1;
        for (int i = 0; i < 3; i++) r[3 * i + c] = a[3 * i + c] / s[c];
    }
    double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                 r[2] * (r[3] * r[7] - r[4] * r[6]);
    if (det < 0) return -1;
    for (int i = 0; i < 3; i++)
        for (int k = i; k < 3; k++) {
            double d = r[i] * r[k] + r[3 + i] * r[3 + k] + r[6 + i] * r[6 + k];
            if (fabs(d - (i == k)) > 1e-4) return -1;
        }
    qb_dmat3_to_quat(r, q); /* Shepperd 1978, then made unit */
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int e = 0; e < 4; e++) q[e] /= n;
    return 0;
}

static void collect(qb_asset_build *b, const struct aiNode *n, int parent)
{
    int at = (int)b->node_count++;
    b->nodes[at] = n, b->node_parent[at] = parent, b->node_joint[at] = -1;
    for (unsigned c = 0; c < n->mNumChildren; c++) collect(b, n->mChildren[c], at);
}

static size_t count_nodes(const struct aiNode *n)
{
    size_t k = 1;
    for (unsigned c = 0; c < n->mNumChildren; c++) k += count_nodes(n->mChildren[c]);
    return k;
}

/* non-zero when some vertex of the mesh has no positive weight */
static int has_unweighted(const struct aiMesh *m, unsigned char *seen)
{
    memset(seen, 0, m->mNumVertices);
    for (unsigned k = 0; k < m->mNumBones; k++)
        for (unsigned w = 0; w < m->mBones[k]->mNumWeights; w++) {
            const struct aiVertexWeight *vw = &m->mBones[k]->mWeights[w];
            if (vw->mVertexId < m->mNumVertices && vw->mWeight > 0) seen[vw->mVertexId] = 1;
        }
    for (unsigned v = 0; v < m->mNumVertices; v++)
        if (!seen[v]) return 1;
    return 0;
}

/* marks the joints; returns how many nodes are bones or animated (the skeleton proper) */
static qb_status mark_joints(qb_asset_build *b, char *mark, size_t *skeletal)
{
    const struct aiScene *sc = b->scene;
    *skeletal = 0;
    for (unsigned m = 0; m < sc->mNumMeshes; m++)
        for (unsigned k = 0; k < sc->mMeshes[m]->mNumBones; k++) {
            const struct aiBone *bone = sc->mMeshes[m]->mBones[k];
            int at = qb_asset_node_named(b, &bone->mName);
            if (at < 0)
                return qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                               "%s: mesh %u '%s': bone '%s' names no node of the scene", b->path, m,
                               sc->mMeshes[m]->mName.data, bone->mName.data);
            mark[at] = 1;
        }
    for (unsigned a = 0; a < sc->mNumAnimations; a++)
        for (unsigned c = 0; c < sc->mAnimations[a]->mNumChannels; c++) {
            int at = qb_asset_node_named(b, &sc->mAnimations[a]->mChannels[c]->mNodeName);
            if (at >= 0) mark[at] = 1; /* a channel of no node: clips.c says so */
        }
    for (size_t i = 0; i < b->node_count; i++) *skeletal += mark[i] != 0;
    size_t most = 1;
    for (unsigned m = 0; m < sc->mNumMeshes; m++)
        if (sc->mMeshes[m]->mNumVertices > most) most = sc->mMeshes[m]->mNumVertices;
    unsigned char *seen = malloc(most);
    if (!seen) return qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
    for (size_t i = 0; i < b->node_count; i++) {
        const struct aiNode *n = b->nodes[i];
        for (unsigned k = 0; k < n->mNumMeshes; k++) {
            unsigned m = n->mMeshes[k];
            if (m >= sc->mNumMeshes) continue;
            if (!b->mesh_node[m]) b->mesh_node[m] = n;
            if (b->mesh_node[m] == n && sc->mMeshes[m]->mNumVertices && has_unweighted(sc->mMeshes[m], seen))
                mark[i] = 1;
        }
    }
    free(seen);
    /* ancestors, up to but not including the scene root */
    for (size_t i = b->node_count; i-- > 0;)
        if (mark[i] && b->node_parent[i] > 0) mark[b->node_parent[i]] = 1;
    return QB_OK;
}

static qb_status build_skeleton(qb_asset_build *b)
{
    qb_asset_store *s = b->store;
    char *mark = calloc(b->node_count, 1);
    if (!mark) return qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
    size_t skeletal;
    qb_status st = mark_joints(b, mark, &skeletal);
    size_t joints = 0;
    for (size_t i = 0; i < b->node_count; i++) joints += mark[i] != 0;
    if (!st && (b->flags & QB_ASSET_NEED_SKELETON) && skeletal == 0)
        st = qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                     "%s: no skeleton: no node is a bone of a mesh or animated", b->path);
    if (!st && joints > 32767)
        st = qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: %zu joints, more than 32767", b->path,
                     joints);
    if (st) {
        free(mark);
        return st;
    }
    b->joint_count = joints;
    b->joint_node = qb_asset_grab(s, joints * sizeof *b->joint_node);
    int16_t *parents = qb_asset_grab(s, joints * sizeof *parents);
    const char **names = qb_asset_grab(s, joints * sizeof *names);
    float *rest = qb_asset_grab(s, 10 * joints * sizeof(float));
    if (!b->joint_node || !parents || !names || !rest) {
        free(mark);
        return qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
    }
    int uniform = 1;
    size_t j = 0;
    for (size_t i = 0; i < b->node_count; i++) {
        if (!mark[i]) continue;
        const struct aiNode *n = b->nodes[i];
        b->node_joint[i] = (int)j;
        b->joint_node[j] = n;
        int p = b->node_parent[i];
        parents[j] = (int16_t)(p >= 0 && b->node_joint[p] >= 0 ? b->node_joint[p] : -1);
        if (!(names[j] = qb_asset_copy_name(s, &n->mName))) {
            free(mark);
            return qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
        }
        double q[4], t[3], sc[3];
        if (qb_asset_decompose(&n->mTransformation, q, t, sc)) {
            free(mark);
            return qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                           "%s: joint '%s': its node transform is not translation, rotation and "
                           "positive scale (shear or a mirror), which qbatch's joints cannot hold",
                           b->path, n->mName.data);
        }
        for (int e = 0; e < 4; e++) rest[e * joints + j] = (float)q[e];
        for (int e = 0; e < 3; e++) rest[(4 + e) * joints + j] = (float)t[e];
        for (int e = 0; e < 3; e++) rest[(7 + e) * joints + j] = (float)sc[e];
        double big = fmax(sc[0], fmax(sc[1], sc[2]));
        if (fabs(sc[0] - sc[1]) > 1e-6 * big || fabs(sc[0] - sc[2]) > 1e-6 * big) uniform = 0;
        j++;
    }
    free(mark);
    qb_asset *a = &s->pub;
    a->joint_count = joints;
    a->joint_names = names;
    a->parents = parents;
    a->rest = (qb_const_pose3_soa){
        {rest, rest + joints, rest + 2 * joints, rest + 3 * joints},
        {rest + 4 * joints, rest + 5 * joints, rest + 6 * joints},
        {rest + 7 * joints, rest + 8 * joints, rest + 9 * joints}};
    a->rest_uniform = uniform;
    return QB_OK;
}

void qb_asset_destroy(qb_asset *asset)
{
    if (!asset) return;
    qb_asset_store *s = (qb_asset_store *)asset;
    for (size_t c = 0; c < s->clip_count; c++) qb_clip_destroy(s->clips[c]);
    for (size_t k = 0; k < s->block_count; k++) free(s->blocks[k]);
    free(s->blocks);
    free(s->refused);
    free(s);
}

static qb_status import(qb_asset_build *b)
{
    struct stat sb;
    if (stat(b->path, &sb) != 0)
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: %s", b->path, strerror(errno));
    if (S_ISDIR(sb.st_mode))
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: is a directory, not a file", b->path);
    if (sb.st_size == 0 && S_ISREG(sb.st_mode))
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: the file is empty", b->path);
    b->scene = aiImportFile(b->path, aiProcess_ValidateDataStructure);
    if (!b->scene) {
        const char *why = aiGetErrorString();
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: assimp cannot read it: %s", b->path,
                       why && *why ? why : "no reason given");
    }
    if (!b->scene->mRootNode || (b->scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: assimp read an incomplete scene (%s)",
                       b->path, b->scene->mRootNode ? "flagged incomplete" : "no root node");
    return QB_OK;
}

static qb_status load(qb_asset_build *b)
{
    qb_status st;
    if ((st = import(b))) return st;
    const struct aiScene *sc = b->scene;
    size_t n = count_nodes(sc->mRootNode);
    b->nodes = malloc(n * sizeof *b->nodes);
    b->node_parent = malloc(n * sizeof *b->node_parent);
    b->node_joint = malloc(n * sizeof *b->node_joint);
    b->mesh_node = calloc(sc->mNumMeshes + 1, sizeof *b->mesh_node);
    if (!b->nodes || !b->node_parent || !b->node_joint || !b->mesh_node)
        return qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
    collect(b, sc->mRootNode, -1);
    if ((st = build_skeleton(b))) return st;
    if ((b->flags & QB_ASSET_NEED_ANIMATION) && sc->mNumAnimations == 0)
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: the file has no animation", b->path);
    if ((st = qb_asset_build_clips(b))) return st;
    if ((st = qb_asset_build_meshes(b))) return st;
    if ((b->flags & QB_ASSET_NEED_ANIMATION) && b->store->pub.clip_count == 0)
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: no animation could be used (%s)", b->path,
                       b->store->refused_count ? b->store->refused[0] : "none animates a joint");
    if ((b->flags & QB_ASSET_NEED_MESH) && b->store->pub.mesh_count == 0)
        return qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: the file has no mesh with vertices", b->path);
    return QB_OK;
}

qb_status qb_asset_load(qb_context *ctx, const char *path, unsigned flags, qb_asset **out)
{
    static const char fn[] = "qb_asset_load";
    if (out) *out = NULL;
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    if (!path || !out)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s is NULL", fn, path ? "out" : "path");
    const unsigned known = QB_ASSET_NEED_SKELETON | QB_ASSET_NEED_ANIMATION | QB_ASSET_NEED_MESH |
                           QB_ASSET_NO_WELD | QB_ASSET_NO_TRUNCATE;
    if (flags & ~known)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: unknown flags 0x%x", fn, flags & ~known);
    qb_asset_store *s = calloc(1, sizeof *s);
    if (!s) return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    qb_asset_build b = {.ctx = ctx, .path = path, .flags = flags, .store = s};
    const char *dot = strrchr(path, '.');
    b.gltf = dot && (!strcasecmp(dot, ".gltf") || !strcasecmp(dot, ".glb"));
    qb_status st = load(&b);
    if (!st) {
        s->pub.refused = (const char *const *)s->refused;
        s->pub.refused_count = s->refused_count;
        s->pub.internal = s;
    }
    if (b.scene) aiReleaseImport(b.scene);
    free(b.nodes);
    free(b.node_parent);
    free(b.node_joint);
    free(b.mesh_node);
    if (st) {
        qb_asset_destroy(&s->pub);
        return st;
    }
    *out = &s->pub;
    return QB_OK;
}
