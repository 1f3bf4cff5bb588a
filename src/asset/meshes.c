/*
 * The file's meshes as skinning streams (src/asset/asset.h). Per mesh: a palette entry per
 * bone (its joint and its offset matrix, assimp's mesh-to-bone-space bind inverse), plus one
 * for the mesh's own node when some vertex has no weight; per vertex its influences sorted
 * by weight, the 8 largest kept and divided by their sum (as assimp's LimitBoneWeights step
 * and engines do); then vertices equal in position, normal and influences welded into one
 * (JoinIdenticalVertices, exact: equal bits only, so a welded vertex skins to exactly what
 * each of its copies would), ordered by influence count into parts, each part's streams
 * packed at its own count (ozz-animation's mesh parts).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../error.h"
#include "asset.h"

typedef struct {
    uint32_t entry;
    float w;
} influence;

#define OOM(b) qb_fail((b)->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", (b)->path)

/* influences by weight, largest first; equal weights keep the bone order (stable) */
static void sort_influences(influence *a, size_t n)
{
    for (size_t i = 1; i < n; i++) {
        influence x = a[i];
        size_t k = i;
        for (; k > 0 && a[k - 1].w < x.w; k--) a[k] = a[k - 1];
        a[k] = x;
    }
}

static uint64_t hash_words(const uint32_t *w, size_t n)
{
    uint64_t h = 1469598103934665603ull; /* FNV-1a */
    for (size_t i = 0; i < n; i++) {
        h ^= w[i];
        h *= 1099511628211ull;
    }
    return h ^ (h >> 29);
}

typedef struct {
    size_t verts;      /* welded */
    uint32_t *source;  /* [source count]: welded index */
    uint32_t *first;   /* [verts]: a source vertex of each welded one */
} weld_map;

/* welds identical records (words each); map->source and ->first are allocated here */
static int weld(const uint32_t *rec, size_t n, size_t words, int keep_all, weld_map *map)
{
    map->source = malloc(n * sizeof *map->source);
    map->first = malloc(n * sizeof *map->first);
    if (!map->source || !map->first) return -1;
    if (keep_all) {
        for (size_t v = 0; v < n; v++) map->source[v] = map->first[v] = (uint32_t)v;
        map->verts = n;
        return 0;
    }
    size_t cap = 16;
    while (cap < 2 * n) cap *= 2;
    uint32_t *slot = malloc(cap * sizeof *slot);
    if (!slot) return -1;
    memset(slot, 0xff, cap * sizeof *slot);
    size_t verts = 0;
    for (size_t v = 0; v < n; v++) {
        const uint32_t *r = rec + v * words;
        size_t h = (size_t)hash_words(r, words) & (cap - 1);
        for (;;) {
            uint32_t at = slot[h];
            if (at == UINT32_MAX) {
                slot[h] = (uint32_t)verts;
                map->first[verts] = (uint32_t)v;
                map->source[v] = (uint32_t)verts++;
                break;
            }
            if (!memcmp(rec + (size_t)map->first[at] * words, r, words * sizeof *r)) {
                map->source[v] = at;
                break;
            }
            h = (h + 1) & (cap - 1);
        }
    }
    free(slot);
    map->verts = verts;
    return 0;
}

static void put_matrix(float *o, const struct aiMatrix4x4 *m)
{
    const float r[12] = {m->a1, m->a2, m->a3, m->a4, m->b1, m->b2, m->b3, m->b4,
                         m->c1, m->c2, m->c3, m->c4};
    memcpy(o, r, sizeof r);
}

/* the node's scene-root-space matrix: its transform and its ancestors', the root's only when
 * the root is a joint (qbatch_asset.h) */
static void node_matrix(const qb_asset_build *b, int at, float *o)
{
    double m[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    for (; at >= 0 && (at > 0 || b->node_joint[0] >= 0); at = b->node_parent[at]) {
        const struct aiMatrix4x4 *n = &b->nodes[at]->mTransformation;
        const double a[12] = {n->a1, n->a2, n->a3, n->a4, n->b1, n->b2, n->b3, n->b4,
                              n->c1, n->c2, n->c3, n->c4};
        double r[12]; /* r = a m: the ancestor applied after what is below it */
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 4; k++)
                r[4 * i + k] = a[4 * i] * m[k] + a[4 * i + 1] * m[4 + k] + a[4 * i + 2] * m[8 + k] +
                               (k == 3 ? a[4 * i + 3] : 0);
        memcpy(m, r, sizeof m);
    }
    for (int e = 0; e < 12; e++) o[e] = (float)m[e];
}

static int node_index(const qb_asset_build *b, const struct aiNode *n)
{
    for (size_t i = 0; i < b->node_count; i++)
        if (b->nodes[i] == n) return (int)i;
    return -1;
}

typedef struct {
    size_t *start;     /* [V + 1] CSR offsets into inf */
    size_t *count;     /* [V]: influences kept (at most 8) */
    influence *inf;
} influences;

/* every vertex's influences from the bones, checked, sorted, kept and normalised */
static qb_status gather(qb_asset_build *b, unsigned mi, const struct aiMesh *m, influences *in,
                        qb_asset_mesh *out, int *most)
{
    const size_t V = m->mNumVertices;
    in->start = calloc(V + 1, sizeof *in->start);
    in->count = calloc(V + 1, sizeof *in->count);
    if (!in->start || !in->count) return OOM(b);
    for (unsigned k = 0; k < m->mNumBones; k++) {
        const struct aiBone *bone = m->mBones[k];
        for (unsigned w = 0; w < bone->mNumWeights; w++) {
            const struct aiVertexWeight *vw = &bone->mWeights[w];
            if (vw->mVertexId >= V)
                return qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                               "%s: mesh %u '%s', bone '%s': a weight on vertex %u, but the mesh has "
                               "%zu vertices", b->path, mi, m->mName.data, bone->mName.data,
                               vw->mVertexId, V);
            if (!isfinite(vw->mWeight) || vw->mWeight < 0)
                return qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                               "%s: mesh %u '%s', bone '%s', vertex %u: weight %g is negative or not "
                               "finite", b->path, mi, m->mName.data, bone->mName.data, vw->mVertexId,
                               (double)vw->mWeight);
            if (vw->mWeight > 0) in->start[vw->mVertexId + 1]++;
        }
    }
    for (size_t v = 0; v < V; v++) in->start[v + 1] += in->start[v];
    in->inf = malloc((in->start[V] + 1) * sizeof *in->inf);
    size_t *fill = malloc((V + 1) * sizeof *fill);
    if (!in->inf || !fill) {
        free(fill);
        return OOM(b);
    }
    memcpy(fill, in->start, V * sizeof *fill);
    for (unsigned k = 0; k < m->mNumBones; k++)
        for (unsigned w = 0; w < m->mBones[k]->mNumWeights; w++) {
            const struct aiVertexWeight *vw = &m->mBones[k]->mWeights[w];
            if (vw->mWeight > 0) in->inf[fill[vw->mVertexId]++] = (influence){k, vw->mWeight};
        }
    free(fill);
    *most = 1;
    for (size_t v = 0; v < V; v++) {
        influence *a = in->inf + in->start[v];
        size_t n = in->start[v + 1] - in->start[v];
        if (n == 0) {
            if (b->gltf && m->mNumBones)
                return qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                               "%s: mesh %u '%s', vertex %zu: no weight in a skinned glTF mesh (a joint "
                               "index outside the skin, whose influence assimp drops, or zero weights)",
                               b->path, mi, m->mName.data, v);
            out->unweighted++;
            continue;
        }
        sort_influences(a, n);
        double all = 0;
        for (size_t i = 0; i < n; i++) all += a[i].w;
        if (n > QB_ASSET_MAX_INFLUENCES) {
            if (b->flags & QB_ASSET_NO_TRUNCATE)
                return qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                               "%s: mesh %u '%s', vertex %zu: %zu influences, more than %d", b->path,
                               mi, m->mName.data, v, n, QB_ASSET_MAX_INFLUENCES);
            out->truncated++;
            n = QB_ASSET_MAX_INFLUENCES;
        }
        in->count[v] = n;
        /* glTF requires each vertex's weights to sum to 1 (quantised weights: within a few
         * 1/255); assimp drops an influence whose joint index lies outside the skin, without
         * a word, which leaves the sum short: refuse that instead of skinning a broken vertex */
        if (b->gltf && fabs(all - 1) > 1e-2)
            return qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                           "%s: mesh %u '%s', vertex %zu: its weights sum to %g, not 1 as glTF "
                           "requires (a joint index outside the skin, whose influence assimp drops, "
                           "or bad weights)", b->path, mi, m->mName.data, v, all);
        double kept = 0;
        for (size_t i = 0; i < n; i++) kept += a[i].w;
        if (fabs(all - 1) > 1e-5) out->renormalised++;
        for (size_t i = 0; i < n; i++) a[i].w = (float)(a[i].w / kept);
        if ((int)n > *most) *most = (int)n;
    }
    return QB_OK;
}

static qb_status build_one(qb_asset_build *b, unsigned mi, qb_asset_mesh *out, int *skip)
{
    qb_asset_store *s = b->store;
    const struct aiMesh *m = b->scene->mMeshes[mi];
    const size_t V = m->mNumVertices;
    *skip = 0;
    if (V == 0 || !m->mVertices) {
        *skip = 1;
        return qb_asset_refuse(s, "mesh %u '%s': no vertices, left out", mi, m->mName.data) ? OOM(b)
                                                                                          : QB_OK;
    }
    influences in = {0};
    int most = 1;
    qb_status st = gather(b, mi, m, &in, out, &most);
    weld_map map = {0};
    uint32_t *rec = NULL;
    if (st) goto done;
    /* the mesh's own node joins the palette when some vertex follows it */
    const size_t bones = m->mNumBones, entries = bones + (out->unweighted ? 1 : 0);
    int at = b->mesh_node[mi] ? node_index(b, b->mesh_node[mi]) : -1;
    int node_joint = at >= 0 ? b->node_joint[at] : -1;
    out->node_joint = node_joint;
    node_matrix(b, at, out->node_matrix);
    if (out->unweighted) {
        if (node_joint < 0) {
            *skip = 1;
            st = qb_asset_refuse(s, "mesh %u '%s': %zu vertices have no weight and no node places "
                                    "the mesh, left out", mi, m->mName.data, out->unweighted)
                     ? OOM(b) : QB_OK;
            goto done;
        }
    }
    if (entries > 65536) {
        st = qb_fail(b->ctx, QB_ERR_INVALID_INPUT, "%s: mesh %u '%s': %zu bones, more than 65536",
                     b->path, mi, m->mName.data, bones);
        goto done;
    }
    uint16_t *remap = qb_asset_grab(s, entries * sizeof *remap);
    float *ibm = qb_asset_grab(s, 12 * entries * sizeof *ibm);
    if (!remap || !ibm) {
        st = OOM(b);
        goto done;
    }
    for (size_t k = 0; k < bones; k++) {
        int at = qb_asset_node_named(b, &m->mBones[k]->mName); /* found: load.c checked it */
        remap[k] = (uint16_t)b->node_joint[at];
        put_matrix(ibm + 12 * k, &m->mBones[k]->mOffsetMatrix);
        for (int e = 0; e < 12; e++)
            if (!isfinite(ibm[12 * k + e])) {
                st = qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                             "%s: mesh %u '%s', bone '%s': the offset matrix is not finite", b->path,
                             mi, m->mName.data, m->mBones[k]->mName.data);
                goto done;
            }
    }
    if (out->unweighted) {
        remap[bones] = (uint16_t)node_joint;
        static const float id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
        memcpy(ibm + 12 * bones, id, sizeof id);
    }
    /* one record a vertex: position, normal, influences (padded), as words to weld on */
    const int K = most, normals = m->mNormals != NULL;
    const size_t words = 3 + (normals ? 3 : 0) + 2 * (size_t)K;
    rec = calloc(V * words, sizeof *rec);
    if (!rec) {
        st = OOM(b);
        goto done;
    }
    for (size_t v = 0; v < V; v++) {
        uint32_t *r = rec + v * words;
        float f[6] = {m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z, 0, 0, 0};
        if (normals) f[3] = m->mNormals[v].x, f[4] = m->mNormals[v].y, f[5] = m->mNormals[v].z;
        memcpy(r, f, (normals ? 6 : 3) * sizeof *r);
        uint32_t *ij = r + (normals ? 6 : 3);
        size_t n = in.count[v];
        const influence *a = in.inf + in.start[v];
        for (int k = 0; k < K; k++) {
            float w = 0;
            uint32_t e = 0;
            if (n == 0 && k == 0) e = (uint32_t)bones, w = 1; /* follows the mesh's node */
            else if ((size_t)k < n) e = a[k].entry, w = a[k].w;
            ij[2 * k] = e;
            memcpy(&ij[2 * k + 1], &w, sizeof w);
        }
    }
    if (weld(rec, V, words, (b->flags & QB_ASSET_NO_WELD) != 0, &map)) {
        st = OOM(b);
        goto done;
    }
    /* the welded vertices by influence count (a counting sort, stable): part k holds those
     * with k influences, so none pays for the padding of another's */
    const size_t W = map.verts;
    size_t per[QB_ASSET_MAX_INFLUENCES + 2] = {0};
    for (size_t w = 0; w < W; w++) {
        size_t n = in.count[map.first[w]];
        per[(n ? n : 1) + 1]++;
    }
    for (int k = 1; k <= QB_ASSET_MAX_INFLUENCES + 1; k++) per[k] += per[k - 1];
    /* per[k]: the first vertex with k influences */
    float *pos = qb_asset_grab(s, 3 * W * sizeof *pos);
    float *nrm = normals ? qb_asset_grab(s, 3 * W * sizeof *nrm) : NULL;
    uint16_t *joints = qb_asset_grab(s, W * (size_t)K * sizeof *joints);
    float *weights = qb_asset_grab(s, W * (size_t)K * sizeof *weights);
    uint32_t *source = qb_asset_grab(s, V * sizeof *source);
    qb_asset_part *parts = qb_asset_grab(s, (size_t)K * sizeof *parts);
    uint32_t *place = malloc((W + 1) * sizeof *place);
    if (!pos || (normals && !nrm) || !joints || !weights || !source || !parts || !place) {
        free(place);
        st = OOM(b);
        goto done;
    }
    size_t part_count = 0, fill[QB_ASSET_MAX_INFLUENCES + 1];
    for (int k = 1; k <= K; k++) {
        fill[k] = per[k];
        if (per[k + 1] == per[k]) continue;
        /* a part's streams start at k * first: each part is packed at its own stride */
        parts[part_count++] = (qb_asset_part){per[k], per[k + 1] - per[k], k,
                                              joints + per[k] * (size_t)K, weights + per[k] * (size_t)K};
    }
    for (size_t w = 0; w < W; w++) {
        size_t n = in.count[map.first[w]];
        int k = n ? (int)n : 1;
        size_t at = fill[k]++;
        place[w] = (uint32_t)at;
        const uint32_t *r = rec + (size_t)map.first[w] * words;
        float f[6];
        memcpy(f, r, (normals ? 6 : 3) * sizeof *f);
        for (int e = 0; e < 3; e++) pos[e * W + at] = f[e];
        if (normals)
            for (int e = 0; e < 3; e++) nrm[e * W + at] = f[3 + e];
        const uint32_t *ij = r + (normals ? 6 : 3);
        size_t base = per[k] * (size_t)K + (at - per[k]) * (size_t)k;
        for (int i = 0; i < k; i++) {
            joints[base + (size_t)i] = (uint16_t)ij[2 * i];
            memcpy(&weights[base + (size_t)i], &ij[2 * i + 1], sizeof(float));
        }
    }
    for (size_t v = 0; v < V; v++) source[v] = place[map.source[v]];
    free(place);
    /* triangles: faces of three corners as they are, larger polygons as fans */
    size_t tris = 0;
    for (unsigned f = 0; f < m->mNumFaces; f++)
        if (m->mFaces[f].mNumIndices >= 3) tris += m->mFaces[f].mNumIndices - 2;
    uint32_t *tri = qb_asset_grab(s, 3 * tris * sizeof *tri);
    if (!tri) {
        st = OOM(b);
        goto done;
    }
    size_t t = 0;
    for (unsigned f = 0; f < m->mNumFaces; f++) {
        const struct aiFace *fc = &m->mFaces[f];
        for (unsigned c = 0; c < fc->mNumIndices; c++)
            if (fc->mIndices[c] >= V) {
                st = qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                             "%s: mesh %u '%s', face %u: vertex %u, but the mesh has %zu", b->path, mi,
                             m->mName.data, f, fc->mIndices[c], V);
                goto done;
            }
        for (unsigned c = 2; c < fc->mNumIndices; c++, t++) {
            tri[3 * t] = fc->mIndices[0];
            tri[3 * t + 1] = fc->mIndices[c - 1];
            tri[3 * t + 2] = fc->mIndices[c];
        }
    }
    if (!(out->name = qb_asset_copy_name(s, &m->mName))) {
        st = OOM(b);
        goto done;
    }
    out->vertex_count = W;
    out->influences = K;
    out->part_count = part_count;
    out->parts = parts;
    out->positions = (qb_const_vec3_soa){pos, pos + W, pos + 2 * W};
    out->normals = normals ? (qb_const_vec3_soa){nrm, nrm + W, nrm + 2 * W} : (qb_const_vec3_soa){0};
    out->palette_count = entries;
    out->joint_remap = remap;
    out->inverse_bind = ibm;
    out->source_vertex_count = V;
    out->source_vertex = source;
    out->triangle_count = tris;
    out->triangles = tri;
done:
    free(in.start);
    free(in.count);
    free(in.inf);
    free(rec);
    free(map.source);
    free(map.first);
    return st;
}

qb_status qb_asset_build_meshes(qb_asset_build *b)
{
    qb_asset_store *s = b->store;
    const struct aiScene *sc = b->scene;
    if (sc->mNumMeshes == 0) return QB_OK;
    qb_asset_mesh *meshes = qb_asset_grab(s, sc->mNumMeshes * sizeof *meshes);
    if (!meshes) return OOM(b);
    size_t n = 0;
    for (unsigned m = 0; m < sc->mNumMeshes; m++) {
        int skip;
        memset(&meshes[n], 0, sizeof meshes[n]);
        qb_status st = build_one(b, m, &meshes[n], &skip);
        if (st) return st;
        if (!skip) n++;
    }
    s->pub.meshes = meshes;
    s->pub.mesh_count = n;
    return QB_OK;
}
