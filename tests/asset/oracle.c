/*
 * asset-oracle: an independent double-precision evaluator of an asset file, the reference
 * the qbatch-anim tests compare against (tests/asset/asset_test.sh).
 *
 * assimp (aiImportFile with no post-processing step) only parses the file; the hierarchy
 * walk, the key search, slerp, TRS to matrix, the matrix products and the skinning are this
 * file's own, in double, sharing nothing with qbatch.
 *
 *   asset-oracle sample FILE [--clip K|NAME | --rest | --rest-trs] --times T1,T2,...
 *   asset-oracle skin   FILE [--clip K|NAME | --rest] --time T [--method lbs|dqs]
 *   asset-oracle extent FILE [--clip K|NAME | --rest]
 *   asset-oracle bbox   FILE
 *   asset-oracle info   FILE [--clip K|NAME]
 *
 * sample and skin print qbatch-anim's CSV (the formats in asset_test.sh) with %.17g; --rest
 * applies no animation (the nodes' own transforms); sample --rest-trs is the rest pose with
 * every node's transform decomposed into T R S and recomposed (the path of an animated
 * node's channel without keys, checked on every node). Errors: "FILE: message" on stderr,
 * exit 2; dqs on a skinning matrix that is not a rotation and translation: exit 3.
 *
 * Conventions (those of qbatch_asset.h): space = the file's scene root (the root's own
 * transform left out unless the root is a joint); times in seconds, ticks / ticks per second
 * (25 where the file says 0), clamped to [0, duration].
 */
#include <assimp/cimport.h>
#include <assimp/scene.h>

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_INFLUENCES 8

static const char *g_path = "asset-oracle";

static void fail(int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", g_path);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(status);
}

static void *xcalloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size);
    if (!p) fail(2, "out of memory");
    return p;
}

/* ---- maths: affine 3x4 matrices [A | t] (row-major, bottom row 0 0 0 1), quaternions ---- */

typedef struct { double m[3][4]; } aff;
typedef struct { double w, x, y, z; } quat;
typedef struct { double x, y, z; } vec3;

static aff aff_identity(void)
{
    aff r = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};
    return r;
}

/* (a b) x = a (b x): A = Aa Ab, t = Aa tb + ta */
static aff aff_mul(const aff *a, const aff *b)
{
    aff r;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            double s = j == 3 ? a->m[i][3] : 0.0;
            for (int k = 0; k < 3; k++) s += a->m[i][k] * b->m[k][j];
            r.m[i][j] = s;
        }
    return r;
}

static aff aff_from_ai(const struct aiMatrix4x4 *m, const char *what)
{
    /* assimp's matrices are row-major with the translation in a4 b4 c4; a projective bottom
     * row has no TRS meaning */
    if (fabs(m->d1) > 1e-6 || fabs(m->d2) > 1e-6 || fabs(m->d3) > 1e-6 || fabs(m->d4 - 1) > 1e-6)
        fail(2, "%s: the matrix's bottom row is not 0 0 0 1", what);
    aff r = {{{m->a1, m->a2, m->a3, m->a4}, {m->b1, m->b2, m->b3, m->b4},
              {m->c1, m->c2, m->c3, m->c4}}};
    return r;
}

static vec3 aff_point(const aff *a, vec3 p)
{
    vec3 r = {a->m[0][0] * p.x + a->m[0][1] * p.y + a->m[0][2] * p.z + a->m[0][3],
              a->m[1][0] * p.x + a->m[1][1] * p.y + a->m[1][2] * p.z + a->m[1][3],
              a->m[2][0] * p.x + a->m[2][1] * p.y + a->m[2][2] * p.z + a->m[2][3]};
    return r;
}

static double det3(const aff *a)
{
    const double (*m)[4] = a->m;
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
         - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
         + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

static vec3 normalise3(vec3 v)
{
    double l = sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    if (!(l > 0)) return v;
    vec3 r = {v.x / l, v.y / l, v.z / l};
    return r;
}

/* n' = A^-T n = cof(A) n / det A: the cofactor matrix is the inverse-transpose up to the
 * determinant's factor, whose sign matters (a mirror flips the normal) and whose size the
 * normalisation removes */
static vec3 normal_transform(const aff *a, vec3 n)
{
    const double (*m)[4] = a->m;
    double c[3][3] = {
        {m[1][1] * m[2][2] - m[1][2] * m[2][1], m[1][2] * m[2][0] - m[1][0] * m[2][2],
         m[1][0] * m[2][1] - m[1][1] * m[2][0]},
        {m[0][2] * m[2][1] - m[0][1] * m[2][2], m[0][0] * m[2][2] - m[0][2] * m[2][0],
         m[0][1] * m[2][0] - m[0][0] * m[2][1]},
        {m[0][1] * m[1][2] - m[0][2] * m[1][1], m[0][2] * m[1][0] - m[0][0] * m[1][2],
         m[0][0] * m[1][1] - m[0][1] * m[1][0]}};
    double d = det3(a) < 0 ? -1.0 : 1.0;
    vec3 r = {d * (c[0][0] * n.x + c[0][1] * n.y + c[0][2] * n.z),
              d * (c[1][0] * n.x + c[1][1] * n.y + c[1][2] * n.z),
              d * (c[2][0] * n.x + c[2][1] * n.y + c[2][2] * n.z)};
    return normalise3(r);
}

static double qdot(quat a, quat b) { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }

static quat qscale(quat a, double s)
{
    quat r = {a.w * s, a.x * s, a.y * s, a.z * s};
    return r;
}

static quat qnormalise(quat q)
{
    double l = sqrt(qdot(q, q));
    if (!(l > 0)) fail(2, "a rotation key is the zero quaternion");
    return qscale(q, 1.0 / l);
}

static quat qmul(quat a, quat b)
{
    quat r = {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
              a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
              a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
              a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
    return r;
}

/* slerp on the shorter arc: q(f) = (sin((1-f) th) a + sin(f th) b) / sin th, th the angle
 * between a and b (b negated when a.b < 0); th from atan2 of |a-b| and |a+b|, which keeps
 * its precision for nearly equal keys, and the plain lerp below 1e-9 where sin th ~ th */
static quat qslerp(quat a, quat b, double f)
{
    a = qnormalise(a);
    b = qnormalise(b);
    if (qdot(a, b) < 0) b = qscale(b, -1);
    quat d = {a.w - b.w, a.x - b.x, a.y - b.y, a.z - b.z};
    quat s = {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z};
    double th = 2 * atan2(sqrt(qdot(d, d)), sqrt(qdot(s, s)));
    double ka, kb;
    if (th < 1e-9) {
        ka = 1 - f;
        kb = f;
    } else {
        ka = sin((1 - f) * th) / sin(th);
        kb = sin(f * th) / sin(th);
    }
    quat r = {ka * a.w + kb * b.w, ka * a.x + kb * b.x, ka * a.y + kb * b.y, ka * a.z + kb * b.z};
    return qnormalise(r);
}

/* R(q) for a unit q (the usual 1 - 2(y^2 + z^2) ... expansion) */
static void quat_to_rot(quat q, double r[3][3])
{
    double w = q.w, x = q.x, y = q.y, z = q.z;
    r[0][0] = 1 - 2 * (y * y + z * z); r[0][1] = 2 * (x * y - w * z); r[0][2] = 2 * (x * z + w * y);
    r[1][0] = 2 * (x * y + w * z); r[1][1] = 1 - 2 * (x * x + z * z); r[1][2] = 2 * (y * z - w * x);
    r[2][0] = 2 * (x * z - w * y); r[2][1] = 2 * (y * z + w * x); r[2][2] = 1 - 2 * (x * x + y * y);
}

/* q of a rotation matrix (Shepperd: the largest of 4w^2, 4x^2, 4y^2, 4z^2 taken from the
 * trace and diagonal, the others from the off-diagonal sums and differences) */
static quat rot_to_quat(double r[3][3])
{
    double tr = r[0][0] + r[1][1] + r[2][2];
    quat q;
    if (tr >= r[0][0] && tr >= r[1][1] && tr >= r[2][2]) {
        double s = 2 * sqrt(1 + tr);
        q = (quat){s / 4, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s};
    } else if (r[0][0] >= r[1][1] && r[0][0] >= r[2][2]) {
        double s = 2 * sqrt(1 + r[0][0] - r[1][1] - r[2][2]);
        q = (quat){(r[2][1] - r[1][2]) / s, s / 4, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s};
    } else if (r[1][1] >= r[2][2]) {
        double s = 2 * sqrt(1 - r[0][0] + r[1][1] - r[2][2]);
        q = (quat){(r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, s / 4, (r[1][2] + r[2][1]) / s};
    } else {
        double s = 2 * sqrt(1 - r[0][0] - r[1][1] + r[2][2]);
        q = (quat){(r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, s / 4};
    }
    return qnormalise(q);
}

/* T R S: A = R(q) diag(s), t */
static aff trs(vec3 t, quat q, vec3 s)
{
    double r[3][3];
    quat_to_rot(qnormalise(q), r);
    aff a;
    for (int i = 0; i < 3; i++) {
        a.m[i][0] = r[i][0] * s.x;
        a.m[i][1] = r[i][1] * s.y;
        a.m[i][2] = r[i][2] * s.z;
    }
    a.m[0][3] = t.x;
    a.m[1][3] = t.y;
    a.m[2][3] = t.z;
    return a;
}

/* [A | t] = T R S: s = the column lengths (the first negated when det A < 0, a mirror),
 * R = the columns divided by s. A shear (columns not orthogonal) has no such form. */
static void decompose(const aff *a, vec3 *t, quat *q, vec3 *s, const char *what)
{
    double c[3][3], len[3];
    for (int j = 0; j < 3; j++) {
        len[j] = sqrt(a->m[0][j] * a->m[0][j] + a->m[1][j] * a->m[1][j] + a->m[2][j] * a->m[2][j]);
        if (!(len[j] > 0)) fail(2, "%s: a transform with a zero scale", what);
    }
    if (det3(a) < 0) len[0] = -len[0];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) c[i][j] = a->m[i][j] / len[j];
    for (int j = 0; j < 3; j++)
        for (int k = j + 1; k < 3; k++) {
            double d = c[0][j] * c[0][k] + c[1][j] * c[1][k] + c[2][j] * c[2][k];
            if (fabs(d) > 1e-4) fail(2, "%s: the transform has a shear (columns %d, %d: cos %g)",
                                     what, j, k, d);
        }
    *t = (vec3){a->m[0][3], a->m[1][3], a->m[2][3]};
    *q = rot_to_quat(c);
    *s = (vec3){len[0], len[1], len[2]};
}

/* ---- the scene ------------------------------------------------------------------------- */

typedef struct {
    const struct aiNode *node;
    int parent;                       /* index into nodes, -1 for the root */
    const struct aiNodeAnim *channel; /* of the selected clip, or NULL */
    int joint;                        /* index in the joint order, -1 if not a joint */
} node_info;

typedef struct {
    const struct aiScene *scene;
    size_t node_count;
    node_info *nodes;      /* depth-first pre-order, nodes[0] = the root */
    size_t joint_count;
    int *joints;           /* node index of each joint, in pre-order */
    int root_is_joint;
    const struct aiAnimation *anim; /* NULL: rest pose */
    double tps, duration;  /* ticks per second as used; duration in seconds */
    int *mesh_node;        /* the first node (pre-order) holding each mesh, -1 if none */
    int rest_trs;          /* --rest-trs: nodes without a channel decomposed and recomposed */
} model;

static size_t count_nodes(const struct aiNode *n)
{
    size_t c = 1;
    for (unsigned i = 0; i < n->mNumChildren; i++) c += count_nodes(n->mChildren[i]);
    return c;
}

static void list_nodes(model *m, const struct aiNode *n, int parent, size_t *at)
{
    int self = (int)(*at)++;
    m->nodes[self] = (node_info){n, parent, NULL, -1};
    for (unsigned i = 0; i < n->mNumChildren; i++) list_nodes(m, n->mChildren[i], self, at);
}

/* the first node of that name in pre-order (assimp's own lookup rule), -1 if none */
static int find_node(const model *m, const struct aiString *name)
{
    for (size_t i = 0; i < m->node_count; i++) {
        const struct aiString *s = &m->nodes[i].node->mName;
        if (s->length == name->length && !memcmp(s->data, name->data, name->length)) return (int)i;
    }
    return -1;
}

/* weights of one vertex: bone index in its mesh and weight, positive weights only */
typedef struct { unsigned bone; double w; } influence;
typedef struct {
    size_t *count;      /* [vertex]: influences with weight > 0 */
    influence **inf;    /* [vertex][count] */
} weights;

static weights mesh_weights(const struct aiMesh *mesh, unsigned mi)
{
    weights w = {xcalloc(mesh->mNumVertices, sizeof(size_t)),
                 xcalloc(mesh->mNumVertices, sizeof(influence *))};
    for (unsigned b = 0; b < mesh->mNumBones; b++) {
        const struct aiBone *bone = mesh->mBones[b];
        for (unsigned k = 0; k < bone->mNumWeights; k++) {
            unsigned v = bone->mWeights[k].mVertexId;
            double x = bone->mWeights[k].mWeight;
            if (v >= mesh->mNumVertices)
                fail(2, "mesh %u bone '%s': weight on vertex %u of %u", mi, bone->mName.data, v,
                     mesh->mNumVertices);
            if (!isfinite(x)) fail(2, "mesh %u bone '%s': weight %g", mi, bone->mName.data, x);
            if (x > 0) w.count[v]++;
        }
    }
    for (unsigned v = 0; v < mesh->mNumVertices; v++) {
        w.inf[v] = xcalloc(w.count[v], sizeof(influence));
        w.count[v] = 0;
    }
    for (unsigned b = 0; b < mesh->mNumBones; b++) {
        const struct aiBone *bone = mesh->mBones[b];
        for (unsigned k = 0; k < bone->mNumWeights; k++) {
            unsigned v = bone->mWeights[k].mVertexId;
            if (bone->mWeights[k].mWeight > 0)
                w.inf[v][w.count[v]++] = (influence){b, bone->mWeights[k].mWeight};
        }
    }
    return w;
}

static void free_weights(weights *w, unsigned n)
{
    for (unsigned v = 0; v < n; v++) free(w->inf[v]);
    free(w->inf);
    free(w->count);
}

static int mesh_has_unweighted(const struct aiMesh *mesh, unsigned mi)
{
    weights w = mesh_weights(mesh, mi);
    int any = 0;
    for (unsigned v = 0; v < mesh->mNumVertices && !any; v++) any = w.count[v] == 0;
    free_weights(&w, mesh->mNumVertices);
    return any;
}

static const struct aiAnimation *pick_clip(const struct aiScene *s, const char *clip)
{
    if (!clip) return s->mNumAnimations ? s->mAnimations[0] : NULL;
    char *end;
    errno = 0;
    unsigned long k = strtoul(clip, &end, 10);
    if (*clip && !*end && !errno) {
        if (k >= s->mNumAnimations) fail(2, "--clip %s: the file has %u animations", clip, s->mNumAnimations);
        return s->mAnimations[k];
    }
    for (unsigned i = 0; i < s->mNumAnimations; i++)
        if (!strcmp(s->mAnimations[i]->mName.data, clip)) return s->mAnimations[i];
    fail(2, "--clip %s: no animation of that name", clip);
    return NULL;
}

static void load(model *m, const char *path, const char *clip, int rest)
{
    memset(m, 0, sizeof *m);
    m->scene = aiImportFile(path, 0);
    if (!m->scene) fail(2, "%s", aiGetErrorString());
    const struct aiScene *s = m->scene;
    if (!s->mRootNode) fail(2, "the file has no node hierarchy");
    m->node_count = count_nodes(s->mRootNode);
    m->nodes = xcalloc(m->node_count, sizeof(node_info));
    size_t at = 0;
    list_nodes(m, s->mRootNode, -1, &at);

    /* joints: bones, animated nodes (every clip) and the nodes of meshes with an unweighted
     * vertex, then their ancestors; the root only when it is one of those itself */
    char *mark = xcalloc(m->node_count, 1);
    m->mesh_node = xcalloc(s->mNumMeshes, sizeof(int));
    for (unsigned i = 0; i < s->mNumMeshes; i++) m->mesh_node[i] = -1;
    for (size_t n = 0; n < m->node_count; n++) {
        const struct aiNode *nd = m->nodes[n].node;
        for (unsigned k = 0; k < nd->mNumMeshes; k++) {
            unsigned mi = nd->mMeshes[k];
            if (mi >= s->mNumMeshes) fail(2, "node '%s' names mesh %u of %u", nd->mName.data, mi, s->mNumMeshes);
            if (m->mesh_node[mi] < 0) m->mesh_node[mi] = (int)n;
        }
    }
    for (unsigned i = 0; i < s->mNumMeshes; i++) {
        const struct aiMesh *mesh = s->mMeshes[i];
        for (unsigned b = 0; b < mesh->mNumBones; b++) {
            int n = find_node(m, &mesh->mBones[b]->mName);
            if (n < 0) fail(2, "mesh %u bone '%s': no node of that name", i, mesh->mBones[b]->mName.data);
            mark[n] = 1;
        }
        if (m->mesh_node[i] >= 0 && mesh_has_unweighted(mesh, i)) mark[m->mesh_node[i]] = 1;
    }
    for (unsigned a = 0; a < s->mNumAnimations; a++)
        for (unsigned c = 0; c < s->mAnimations[a]->mNumChannels; c++) {
            int n = find_node(m, &s->mAnimations[a]->mChannels[c]->mNodeName);
            if (n < 0)
                fprintf(stderr, "%s: warning: animation %u channel '%s': no node of that name\n", path,
                        a, s->mAnimations[a]->mChannels[c]->mNodeName.data);
            else
                mark[n] = 1;
        }
    m->root_is_joint = mark[0];
    for (size_t n = m->node_count; n-- > 1;)
        if (mark[n])
            for (int p = m->nodes[n].parent; p > 0; p = m->nodes[p].parent) mark[p] = 1;
    m->joints = xcalloc(m->node_count, sizeof(int));
    for (size_t n = 0; n < m->node_count; n++)
        if (mark[n]) {
            m->nodes[n].joint = (int)m->joint_count;
            m->joints[m->joint_count++] = (int)n;
        }
    free(mark);

    m->anim = rest ? NULL : pick_clip(s, clip);
    if (m->anim) {
        m->tps = m->anim->mTicksPerSecond != 0 ? m->anim->mTicksPerSecond : 25.0;
        m->duration = m->anim->mDuration / m->tps;
        for (unsigned c = 0; c < m->anim->mNumChannels; c++) {
            const struct aiNodeAnim *ch = m->anim->mChannels[c];
            int n = find_node(m, &ch->mNodeName);
            if (n < 0) continue;
            if (m->nodes[n].channel) fail(2, "two channels animate node '%s'", ch->mNodeName.data);
            m->nodes[n].channel = ch;
        }
    }
}

static void unload(model *m)
{
    aiReleaseImport(m->scene);
    free(m->nodes);
    free(m->joints);
    free(m->mesh_node);
}

/* ---- evaluation -------------------------------------------------------------------------- */

/* the bracketing keys of `ticks` in times[0..n) (ascending): *i and *f with the value
 * (1 - f) v[i] + f v[i + 1]; clamped to the first and last key (f = 0 at i = n - 1) */
static void key_search(const char *base, size_t stride, unsigned n, double ticks, unsigned *i, double *f)
{
#define KEYTIME(k) (*(const double *)(base + (size_t)(k) * stride))
    if (ticks <= KEYTIME(0)) {
        *i = 0;
        *f = 0;
        return;
    }
    if (ticks >= KEYTIME(n - 1)) {
        *i = n - 1;
        *f = 0;
        return;
    }
    unsigned lo = 0, hi = n - 1; /* KEYTIME(lo) < ticks < KEYTIME(hi) */
    while (hi - lo > 1) {
        unsigned mid = lo + (hi - lo) / 2;
        if (KEYTIME(mid) <= ticks) lo = mid;
        else hi = mid;
    }
    *i = lo;
    *f = (ticks - KEYTIME(lo)) / (KEYTIME(hi) - KEYTIME(lo));
#undef KEYTIME
}

static void check_sorted(const char *base, size_t stride, unsigned n, const char *node, const char *what)
{
    for (unsigned k = 1; k < n; k++)
        if (!(*(const double *)(base + k * stride) >= *(const double *)(base + (k - 1) * stride)))
            fail(2, "channel '%s': %s keys out of time order at key %u", node, what, k);
}

static vec3 lerp_keys(const struct aiVectorKey *k, unsigned n, double ticks)
{
    unsigned i;
    double f;
    key_search((const char *)&k[0].mTime, sizeof *k, n, ticks, &i, &f);
    const struct aiVector3D *a = &k[i].mValue, *b = &k[i + (f > 0)].mValue;
    vec3 r = {a->x + f * (b->x - a->x), a->y + f * (b->y - a->y), a->z + f * (b->z - a->z)};
    return r;
}

static quat slerp_keys(const struct aiQuatKey *k, unsigned n, double ticks)
{
    unsigned i;
    double f;
    key_search((const char *)&k[0].mTime, sizeof *k, n, ticks, &i, &f);
    const struct aiQuaternion *a = &k[i].mValue, *b = &k[i + (f > 0)].mValue;
    return qslerp((quat){a->w, a->x, a->y, a->z}, (quat){b->w, b->x, b->y, b->z}, f);
}

/* local transform of node n at `seconds`: the channel's keys where it has them, the node's
 * own transform (decomposed) for a channel without keys */
static aff local_at(const model *m, size_t n, double seconds)
{
    const struct aiNode *nd = m->nodes[n].node;
    aff rest = aff_from_ai(&nd->mTransformation, nd->mName.data);
    const struct aiNodeAnim *ch = m->nodes[n].channel;
    vec3 t = {0, 0, 0}, s = {1, 1, 1};
    quat q = {1, 0, 0, 0};
    if (!ch) {
        if (!m->rest_trs) return rest;
        decompose(&rest, &t, &q, &s, nd->mName.data);
        return trs(t, q, s);
    }
    double ticks = seconds * m->tps;
    if (!ch->mNumPositionKeys || !ch->mNumRotationKeys || !ch->mNumScalingKeys)
        decompose(&rest, &t, &q, &s, nd->mName.data);
    if (ch->mNumPositionKeys) {
        check_sorted((const char *)&ch->mPositionKeys[0].mTime, sizeof *ch->mPositionKeys,
                     ch->mNumPositionKeys, nd->mName.data, "position");
        t = lerp_keys(ch->mPositionKeys, ch->mNumPositionKeys, ticks);
    }
    if (ch->mNumRotationKeys) {
        check_sorted((const char *)&ch->mRotationKeys[0].mTime, sizeof *ch->mRotationKeys,
                     ch->mNumRotationKeys, nd->mName.data, "rotation");
        q = slerp_keys(ch->mRotationKeys, ch->mNumRotationKeys, ticks);
    }
    if (ch->mNumScalingKeys) {
        check_sorted((const char *)&ch->mScalingKeys[0].mTime, sizeof *ch->mScalingKeys,
                     ch->mNumScalingKeys, nd->mName.data, "scale");
        s = lerp_keys(ch->mScalingKeys, ch->mNumScalingKeys, ticks);
    }
    return trs(t, q, s);
}

static double clamp_time(const model *m, double seconds)
{
    if (!m->anim) return 0;
    if (seconds < 0) return 0;
    if (seconds > m->duration) return m->duration;
    return seconds;
}

/* scene-root-space transform of every node: G = G_parent L, the root's G its own L when it
 * is a joint, the identity otherwise */
static void globals_at(const model *m, double seconds, aff *g)
{
    seconds = clamp_time(m, seconds);
    for (size_t n = 0; n < m->node_count; n++) {
        aff l = local_at(m, n, seconds);
        if (n == 0) g[0] = m->root_is_joint ? l : aff_identity();
        else g[n] = aff_mul(&g[m->nodes[n].parent], &l);
    }
}

/* ---- output -------------------------------------------------------------------------- */

static void print_name(const char *s)
{
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, stdout);
        return;
    }
    putchar('"');
    for (; *s; s++) {
        if (*s == '"') putchar('"');
        putchar(*s);
    }
    putchar('"');
}

static double parse_time(const char *s, const char *opt)
{
    char *end;
    errno = 0;
    double t = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(t)) fail(2, "%s: '%s' is not a time in seconds", opt, s);
    return t;
}

static void cmd_sample(model *m, const char *times)
{
    aff *g = xcalloc(m->node_count, sizeof(aff));
    printf("time,joint,name,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23\n");
    char *list = xcalloc(strlen(times) + 1, 1);
    memcpy(list, times, strlen(times));
    for (char *tok = strtok(list, ","); tok; tok = strtok(NULL, ",")) {
        double t = parse_time(tok, "--times");
        globals_at(m, t, g);
        for (size_t j = 0; j < m->joint_count; j++) {
            const aff *a = &g[m->joints[j]];
            printf("%.17g,%zu,", t, j);
            print_name(m->nodes[m->joints[j]].node->mName.data);
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 4; c++) printf(",%.17g", a->m[r][c] + 0.0);
            putchar('\n');
        }
    }
    free(list);
    free(g);
}

/* the influences kept: the 8 largest (a stable order otherwise), divided by their sum */
static size_t keep_influences(influence *inf, size_t n)
{
    for (size_t i = 1; i < n; i++) /* insertion sort, descending weight, stable */
        for (size_t k = i; k > 0 && inf[k].w > inf[k - 1].w; k--) {
            influence t = inf[k];
            inf[k] = inf[k - 1];
            inf[k - 1] = t;
        }
    if (n > MAX_INFLUENCES) n = MAX_INFLUENCES;
    double sum = 0;
    for (size_t i = 0; i < n; i++) sum += inf[i].w;
    for (size_t i = 0; i < n; i++) inf[i].w /= sum;
    return n;
}

typedef struct { quat r, d; } dualq;

/* the unit dual quaternion of a rigid [R | t]: real q(R), dual (1/2) (t, 0) q */
static dualq aff_to_dq(const aff *a, const char *what)
{
    double r[3][3], worst = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            r[i][j] = a->m[i][j];
            double d = -(i == j);
            for (int k = 0; k < 3; k++) d += a->m[k][i] * a->m[k][j];
            if (fabs(d) > worst) worst = fabs(d);
        }
    if (worst > 2e-3 || det3(a) < 0)
        fail(3, "%s: the skinning matrix is not a rotation (max |A^T A - I| %.3g, det %.6g); "
                "dual quaternions carry rotation and translation only", what, worst, det3(a));
    dualq q;
    q.r = rot_to_quat(r);
    q.d = qscale(qmul((quat){0, a->m[0][3], a->m[1][3], a->m[2][3]}, q.r), 0.5);
    return q;
}

static void cmd_skin(model *m, double t, int dqs)
{
    const struct aiScene *s = m->scene;
    aff *g = xcalloc(m->node_count, sizeof(aff));
    globals_at(m, t, g);
    printf("vertex,x,y,z,nx,ny,nz\n");
    size_t vbase = 0;
    for (unsigned mi = 0; mi < s->mNumMeshes; mi++) {
        const struct aiMesh *mesh = s->mMeshes[mi];
        char what[1100]; /* room for a whole aiString */
        /* skinning matrices S_b = G_bone Offset_b: mesh space to scene-root space */
        aff *sk = xcalloc(mesh->mNumBones, sizeof(aff));
        dualq *dq = xcalloc(mesh->mNumBones, sizeof(dualq));
        weights w = mesh_weights(mesh, mi);
        int node = m->mesh_node[mi];
        aff gmesh = node >= 0 ? g[node] : aff_identity();
        dualq dqmesh = {{1, 0, 0, 0}, {0, 0, 0, 0}};
        int used_mesh = 0;
        for (unsigned v = 0; v < mesh->mNumVertices; v++) used_mesh |= w.count[v] == 0;
        if (dqs && used_mesh) {
            snprintf(what, sizeof what, "mesh %u's node", mi);
            dqmesh = aff_to_dq(&gmesh, what);
        }
        for (unsigned b = 0; b < mesh->mNumBones; b++) {
            const struct aiBone *bone = mesh->mBones[b];
            aff off = aff_from_ai(&bone->mOffsetMatrix, bone->mName.data);
            sk[b] = aff_mul(&g[find_node(m, &bone->mName)], &off);
            if (dqs && bone->mNumWeights) {
                snprintf(what, sizeof what, "mesh %u bone '%s'", mi, bone->mName.data);
                dq[b] = aff_to_dq(&sk[b], what);
            }
        }
        for (unsigned v = 0; v < mesh->mNumVertices; v++) {
            vec3 p = {mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z}, pn, nn = {0, 0, 0};
            vec3 n = {0, 0, 0};
            if (mesh->mNormals) n = (vec3){mesh->mNormals[v].x, mesh->mNormals[v].y, mesh->mNormals[v].z};
            size_t k = keep_influences(w.inf[v], w.count[v]);
            if (!dqs) {
                /* LBS: M = sum_k w_k S_k (G_mesh for a vertex without weights); p' = M p,
                 * n' = M^-T n normalised */
                aff blend = gmesh;
                if (k) {
                    memset(&blend, 0, sizeof blend);
                    for (size_t i = 0; i < k; i++)
                        for (int r = 0; r < 3; r++)
                            for (int c = 0; c < 4; c++) blend.m[r][c] += w.inf[v][i].w * sk[w.inf[v][i].bone].m[r][c];
                }
                pn = aff_point(&blend, p);
                if (mesh->mNormals) nn = normal_transform(&blend, n);
            } else {
                /* DQS (Kavan et al.): sum_k w_k sign_k dq_k, sign_k making each real part's
                 * dot with the largest-weight influence's >= 0, divided by |real|; then
                 * p' = R p + t with t = 2 vec(d conj(r)); normals rotated by r */
                dualq b = dqmesh;
                if (k) {
                    memset(&b, 0, sizeof b);
                    quat pivot = dq[w.inf[v][0].bone].r;
                    for (size_t i = 0; i < k; i++) {
                        dualq q = dq[w.inf[v][i].bone];
                        double sw = (qdot(q.r, pivot) < 0 ? -1 : 1) * w.inf[v][i].w;
                        b.r.w += sw * q.r.w; b.r.x += sw * q.r.x; b.r.y += sw * q.r.y; b.r.z += sw * q.r.z;
                        b.d.w += sw * q.d.w; b.d.x += sw * q.d.x; b.d.y += sw * q.d.y; b.d.z += sw * q.d.z;
                    }
                }
                double len = sqrt(qdot(b.r, b.r));
                if (!(len > 0)) fail(2, "mesh %u vertex %u: the blended rotation is 0", mi, v);
                quat r = qscale(b.r, 1 / len), d = qscale(b.d, 1 / len);
                quat tq = qmul(d, (quat){r.w, -r.x, -r.y, -r.z});
                double rm[3][3];
                quat_to_rot(r, rm);
                aff a;
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++) a.m[i][j] = rm[i][j];
                a.m[0][3] = 2 * tq.x;
                a.m[1][3] = 2 * tq.y;
                a.m[2][3] = 2 * tq.z;
                pn = aff_point(&a, p);
                if (mesh->mNormals) {
                    nn = (vec3){rm[0][0] * n.x + rm[0][1] * n.y + rm[0][2] * n.z,
                                rm[1][0] * n.x + rm[1][1] * n.y + rm[1][2] * n.z,
                                rm[2][0] * n.x + rm[2][1] * n.y + rm[2][2] * n.z};
                    nn = normalise3(nn);
                }
            }
            printf("%zu,%.17g,%.17g,%.17g", vbase + v, pn.x + 0.0, pn.y + 0.0, pn.z + 0.0);
            if (mesh->mNormals) printf(",%.17g,%.17g,%.17g\n", nn.x + 0.0, nn.y + 0.0, nn.z + 0.0);
            else printf(",,,\n");
        }
        vbase += mesh->mNumVertices;
        free_weights(&w, mesh->mNumVertices);
        free(sk);
        free(dq);
    }
    free(g);
}

/* every key time of the clip (and 0 and the duration), in seconds */
static size_t clip_times(const model *m, double **out)
{
    size_t n = 2;
    const struct aiAnimation *a = m->anim;
    for (unsigned c = 0; a && c < a->mNumChannels; c++)
        n += a->mChannels[c]->mNumPositionKeys + a->mChannels[c]->mNumRotationKeys
           + a->mChannels[c]->mNumScalingKeys;
    double *t = xcalloc(n, sizeof(double));
    size_t k = 0;
    t[k++] = 0;
    t[k++] = m->duration;
    for (unsigned c = 0; a && c < a->mNumChannels; c++) {
        const struct aiNodeAnim *ch = a->mChannels[c];
        for (unsigned i = 0; i < ch->mNumPositionKeys; i++) t[k++] = ch->mPositionKeys[i].mTime / m->tps;
        for (unsigned i = 0; i < ch->mNumRotationKeys; i++) t[k++] = ch->mRotationKeys[i].mTime / m->tps;
        for (unsigned i = 0; i < ch->mNumScalingKeys; i++) t[k++] = ch->mScalingKeys[i].mTime / m->tps;
    }
    *out = t;
    return k;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* the largest |origin| of any joint over the clip, at every key time */
static void cmd_extent(model *m)
{
    double *t, ext = 0;
    size_t n = clip_times(m, &t);
    qsort(t, n, sizeof *t, cmp_double);
    aff *g = xcalloc(m->node_count, sizeof(aff));
    for (size_t i = 0; i < n; i++) {
        if (i && t[i] == t[i - 1]) continue;
        globals_at(m, t[i], g);
        for (size_t j = 0; j < m->joint_count; j++) {
            const aff *a = &g[m->joints[j]];
            double d = sqrt(a->m[0][3] * a->m[0][3] + a->m[1][3] * a->m[1][3] + a->m[2][3] * a->m[2][3]);
            if (d > ext) ext = d;
        }
    }
    printf("%.17g\n", ext);
    free(g);
    free(t);
}

/* the diagonal of the bounding box of every mesh's vertices placed by its node (rest pose) */
static void cmd_bbox(model *m)
{
    const struct aiScene *s = m->scene;
    aff *g = xcalloc(m->node_count, sizeof(aff));
    globals_at(m, 0, g);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (unsigned mi = 0; mi < s->mNumMeshes; mi++) {
        const struct aiMesh *mesh = s->mMeshes[mi];
        aff a = m->mesh_node[mi] >= 0 ? g[m->mesh_node[mi]] : aff_identity();
        for (unsigned v = 0; v < mesh->mNumVertices; v++) {
            vec3 p = aff_point(&a, (vec3){mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z});
            double c[3] = {p.x, p.y, p.z};
            for (int i = 0; i < 3; i++) {
                if (c[i] < lo[i]) lo[i] = c[i];
                if (c[i] > hi[i]) hi[i] = c[i];
            }
        }
    }
    double d = 0;
    for (int i = 0; i < 3 && lo[0] <= hi[0]; i++) d += (hi[i] - lo[i]) * (hi[i] - lo[i]);
    printf("%.17g\n", sqrt(d));
    free(g);
}

static void cmd_info(model *m)
{
    const struct aiScene *s = m->scene;
    size_t vertices = 0, unweighted = 0, maxinf = 0;
    for (unsigned mi = 0; mi < s->mNumMeshes; mi++) {
        const struct aiMesh *mesh = s->mMeshes[mi];
        weights w = mesh_weights(mesh, mi);
        for (unsigned v = 0; v < mesh->mNumVertices; v++) {
            size_t k = w.count[v] ? (w.count[v] > MAX_INFLUENCES ? MAX_INFLUENCES : w.count[v]) : 1;
            if (k > maxinf) maxinf = k;
            unweighted += w.count[v] == 0;
        }
        vertices += mesh->mNumVertices;
        free_weights(&w, mesh->mNumVertices);
    }
    printf("clips %u\n", s->mNumAnimations);
    printf("clip %s\n", m->anim ? m->anim->mName.data : "");
    printf("duration %.17g\n", m->duration);
    printf("ticks_per_second %.17g\n", m->tps);
    printf("joints %zu\n", m->joint_count);
    printf("root_is_joint %d\n", m->root_is_joint);
    printf("meshes %u\n", s->mNumMeshes);
    printf("vertices %zu\n", vertices);
    printf("unweighted %zu\n", unweighted);
    printf("max_influences %zu\n", maxinf);
}

static void usage(void)
{
    fputs("usage: asset-oracle sample FILE [--clip K|NAME | --rest | --rest-trs] --times T1,T2,...\n"
          "       asset-oracle skin FILE [--clip K|NAME | --rest] --time T [--method lbs|dqs]\n"
          "       asset-oracle extent FILE [--clip K|NAME | --rest]\n"
          "       asset-oracle bbox FILE\n"
          "       asset-oracle info FILE [--clip K|NAME]\n", stderr);
    exit(2);
}

int main(int argc, char **argv)
{
    if (argc < 3) usage();
    const char *cmd = argv[1], *clip = NULL, *times = NULL, *time = NULL, *method = "lbs";
    int rest = 0;
    g_path = argv[2];
    for (int i = 3; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--rest")) { rest = 1; continue; }
        if (!strcmp(a, "--rest-trs")) { rest = 2; continue; }
        if (i + 1 >= argc) usage();
        if (!strcmp(a, "--clip")) clip = argv[++i];
        else if (!strcmp(a, "--times")) times = argv[++i];
        else if (!strcmp(a, "--time")) time = argv[++i];
        else if (!strcmp(a, "--method")) method = argv[++i];
        else usage();
    }
    if (strcmp(method, "lbs") && strcmp(method, "dqs")) fail(2, "--method %s: expected lbs or dqs", method);
    model m;
    if (!strcmp(cmd, "sample")) {
        if (!times) usage();
        load(&m, argv[2], clip, rest);
        m.rest_trs = rest == 2;
        cmd_sample(&m, times);
    } else if (!strcmp(cmd, "skin")) {
        if (!time) usage();
        double t = parse_time(time, "--time");
        load(&m, argv[2], clip, rest);
        cmd_skin(&m, t, !strcmp(method, "dqs"));
    } else if (!strcmp(cmd, "extent")) {
        load(&m, argv[2], clip, rest);
        cmd_extent(&m);
    } else if (!strcmp(cmd, "bbox")) {
        load(&m, argv[2], NULL, 1);
        cmd_bbox(&m);
    } else if (!strcmp(cmd, "info")) {
        load(&m, argv[2], clip, 0);
        cmd_info(&m);
    } else {
        usage();
    }
    unload(&m);
    if (fflush(stdout) || ferror(stdout)) fail(2, "writing the output: %s", strerror(errno));
    return 0;
}
