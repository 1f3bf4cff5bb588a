/*
 * asset-crosscheck: a second, independent computation of what asset-oracle prints, for the
 * oracle's own self-check (tests/asset/asset_test.sh). Single precision, with assimp's own
 * helpers wherever assimp has one (aiMultiplyMatrix4 for node products,
 * aiQuaternionInterpolate for slerp, aiMatrix4FromScalingQuaternionPosition for T R S,
 * aiDecomposeMatrix, aiMatrix3Inverse), a linear key scan and a recursive joint walk: a
 * different route to the same numbers, agreeing with the oracle to float precision.
 *
 *   asset-crosscheck sample FILE [--clip K | --rest] --times T1,T2,...   (qbatch-anim's CSV)
 *   asset-crosscheck skin FILE [--clip K | --rest] --time T [--method lbs|dqs]   (CSV)
 *   asset-crosscheck bind FILE    the rest pose skinned without blending: where every bone of
 *                                 a mesh skins by one matrix (a rest pose that is a bind pose),
 *                                 every weighted vertex placed by it, whatever its weights;
 *                                 exit 3 where the bones disagree. On stderr, whether that
 *                                 matrix is the mesh node's transform.
 */
#include <assimp/cimport.h>
#include <assimp/scene.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *path;

static void die(const char *msg, const char *arg)
{
    fprintf(stderr, "%s: %s%s\n", path, msg, arg ? arg : "");
    exit(2);
}

static const struct aiScene *sc;
static const struct aiAnimation *anim;

static int same(const struct aiString *a, const struct aiString *b)
{
    return a->length == b->length && !memcmp(a->data, b->data, a->length);
}

/* depth-first search for the first node of that name */
static const struct aiNode *by_name(const struct aiNode *n, const struct aiString *name)
{
    if (same(&n->mName, name)) return n;
    for (unsigned i = 0; i < n->mNumChildren; i++) {
        const struct aiNode *r = by_name(n->mChildren[i], name);
        if (r) return r;
    }
    return NULL;
}

static int holds_mesh(const struct aiNode *n, unsigned mesh)
{
    for (unsigned k = 0; k < n->mNumMeshes; k++)
        if (n->mMeshes[k] == mesh) return 1;
    return 0;
}

static const struct aiNode *mesh_node(const struct aiNode *n, unsigned mesh)
{
    if (holds_mesh(n, mesh)) return n;
    for (unsigned i = 0; i < n->mNumChildren; i++) {
        const struct aiNode *r = mesh_node(n->mChildren[i], mesh);
        if (r) return r;
    }
    return NULL;
}

/* a node is a joint by itself when it is a bone, animated, or a mesh node of a mesh with a
 * vertex that no bone weighs (weight > 0) */
static int joint_itself(const struct aiNode *n)
{
    for (unsigned m = 0; m < sc->mNumMeshes; m++) {
        const struct aiMesh *mesh = sc->mMeshes[m];
        for (unsigned b = 0; b < mesh->mNumBones; b++)
            if (same(&mesh->mBones[b]->mName, &n->mName) && by_name(sc->mRootNode, &n->mName) == n) return 1;
        if (mesh_node(sc->mRootNode, m) == n) {
            char *w = calloc(mesh->mNumVertices + 1, 1);
            for (unsigned b = 0; b < mesh->mNumBones; b++)
                for (unsigned k = 0; k < mesh->mBones[b]->mNumWeights; k++)
                    if (mesh->mBones[b]->mWeights[k].mWeight > 0) w[mesh->mBones[b]->mWeights[k].mVertexId] = 1;
            int any = 0;
            for (unsigned v = 0; v < mesh->mNumVertices; v++) any |= !w[v];
            free(w);
            if (any) return 1;
        }
    }
    for (unsigned a = 0; a < sc->mNumAnimations; a++)
        for (unsigned c = 0; c < sc->mAnimations[a]->mNumChannels; c++)
            if (same(&sc->mAnimations[a]->mChannels[c]->mNodeName, &n->mName)
                && by_name(sc->mRootNode, &n->mName) == n) return 1;
    return 0;
}

/* a joint: itself one, or (not the root) with a joint below it */
static int is_joint(const struct aiNode *n)
{
    if (joint_itself(n)) return 1;
    if (!n->mParent) return 0;
    for (unsigned i = 0; i < n->mNumChildren; i++)
        if (is_joint(n->mChildren[i])) return 1;
    return 0;
}

static const struct aiNodeAnim *channel(const struct aiNode *n)
{
    for (unsigned c = 0; anim && c < anim->mNumChannels; c++)
        if (same(&anim->mChannels[c]->mNodeName, &n->mName)) return anim->mChannels[c];
    return NULL;
}

/* linear scan: the last key at or before t, and the factor towards the next */
static unsigned scan(const double *first, size_t stride, unsigned n, double t, float *f)
{
    *f = 0;
    if (n == 1 || t <= first[0]) return 0;
    for (unsigned k = 0; k + 1 < n; k++) {
        double a = *(const double *)((const char *)first + k * stride);
        double b = *(const double *)((const char *)first + (k + 1) * stride);
        if (t < b) {
            *f = (float)((t - a) / (b - a));
            return k;
        }
    }
    return n - 1;
}

static struct aiMatrix4x4 local(const struct aiNode *n, double ticks)
{
    const struct aiNodeAnim *ch = channel(n);
    if (!ch) return n->mTransformation;
    struct aiVector3D s, p;
    struct aiQuaternion q;
    aiDecomposeMatrix(&n->mTransformation, &s, &q, &p);
    float f;
    unsigned k;
    if (ch->mNumPositionKeys) {
        k = scan(&ch->mPositionKeys[0].mTime, sizeof(struct aiVectorKey), ch->mNumPositionKeys, ticks, &f);
        struct aiVector3D a = ch->mPositionKeys[k].mValue, b = ch->mPositionKeys[f > 0 ? k + 1 : k].mValue;
        aiVector3Subtract(&b, &a);
        aiVector3Scale(&b, f);
        aiVector3Add(&a, &b);
        p = a;
    }
    if (ch->mNumRotationKeys) {
        k = scan(&ch->mRotationKeys[0].mTime, sizeof(struct aiQuatKey), ch->mNumRotationKeys, ticks, &f);
        struct aiQuaternion a = ch->mRotationKeys[k].mValue, b = ch->mRotationKeys[f > 0 ? k + 1 : k].mValue;
        aiQuaternionNormalize(&a);
        aiQuaternionNormalize(&b);
        aiQuaternionInterpolate(&q, &a, &b, f);
        aiQuaternionNormalize(&q);
    }
    if (ch->mNumScalingKeys) {
        k = scan(&ch->mScalingKeys[0].mTime, sizeof(struct aiVectorKey), ch->mNumScalingKeys, ticks, &f);
        struct aiVector3D a = ch->mScalingKeys[k].mValue, b = ch->mScalingKeys[f > 0 ? k + 1 : k].mValue;
        aiVector3Subtract(&b, &a);
        aiVector3Scale(&b, f);
        aiVector3Add(&a, &b);
        s = a;
    }
    struct aiMatrix4x4 m;
    aiMatrix4FromScalingQuaternionPosition(&m, &s, &q, &p);
    return m;
}

/* scene-root-space transform: the product from the root's child down (the root's own
 * transform only when the root is a joint); aiMultiplyMatrix4(a, b) makes a = a b */
static struct aiMatrix4x4 global(const struct aiNode *n, double ticks)
{
    struct aiMatrix4x4 l = local(n, ticks), g;
    if (!n->mParent) {
        if (is_joint(n)) return l;
        aiIdentityMatrix4(&g);
        return g;
    }
    g = global(n->mParent, ticks);
    aiMultiplyMatrix4(&g, &l);
    return g;
}

static double ticks_at(double seconds)
{
    if (!anim) return 0;
    double tps = anim->mTicksPerSecond ? anim->mTicksPerSecond : 25;
    double d = anim->mDuration / tps;
    return (seconds < 0 ? 0 : seconds > d ? d : seconds) * tps;
}

static unsigned joint_index;
static void print_joints(const struct aiNode *n, double seconds, double ticks)
{
    if (is_joint(n)) {
        struct aiMatrix4x4 g = global(n, ticks);
        printf("%.9g,%u,%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", seconds,
               joint_index++, n->mName.data, g.a1, g.a2, g.a3, g.a4, g.b1, g.b2, g.b3, g.b4, g.c1,
               g.c2, g.c3, g.c4);
    }
    for (unsigned i = 0; i < n->mNumChildren; i++) print_joints(n->mChildren[i], seconds, ticks);
}

static void print_vertex(unsigned id, const struct aiMesh *mesh, unsigned v, const struct aiMatrix4x4 *m)
{
    struct aiVector3D p = mesh->mVertices[v];
    aiTransformVecByMatrix4(&p, m);
    printf("%u,%.9g,%.9g,%.9g", id, p.x, p.y, p.z);
    if (!mesh->mNormals) {
        printf(",,,\n");
        return;
    }
    /* normals: the inverse-transpose of the 3x3 part, then unit length */
    struct aiMatrix3x3 a;
    aiMatrix3FromMatrix4(&a, m);
    aiMatrix3Inverse(&a);
    aiTransposeMatrix3(&a);
    struct aiVector3D n = mesh->mNormals[v];
    aiTransformVecByMatrix3(&n, &a);
    aiVector3Normalize(&n);
    printf(",%.9g,%.9g,%.9g\n", n.x, n.y, n.z);
}

/* a rigid [R | t] as a unit dual quaternion (real q(R), dual (1/2) (t, 0) q), with
 * assimp's matrix-to-quaternion and quaternion product; exit 3 unless A is a rotation */
static void to_dq(const struct aiMatrix4x4 *m, struct aiQuaternion dq[2], unsigned mesh)
{
    struct aiMatrix3x3 a, ata, at;
    aiMatrix3FromMatrix4(&a, m);
    at = a;
    aiTransposeMatrix3(&at);
    ata = at;
    aiMultiplyMatrix3(&ata, &a);
    const ai_real *e = &ata.a1;
    float worst = 0;
    for (int i = 0; i < 9; i++) worst = fmaxf(worst, fabsf(e[i] - (i % 4 == 0)));
    if (worst > 2e-3f || aiMatrix3Determinant(&a) < 0) {
        fprintf(stderr, "%s: mesh %u: a skinning matrix is not a rotation (max |A^T A - I| %g)\n",
                path, mesh, worst);
        exit(3);
    }
    aiCreateQuaternionFromMatrix(&dq[0], &a);
    aiQuaternionNormalize(&dq[0]);
    struct aiQuaternion t = {0, m->a4 / 2, m->b4 / 2, m->c4 / 2};
    aiQuaternionMultiply(&t, &dq[0]);
    dq[1] = t;
}

enum { LBS, DQS, BIND };

/* LBS in float: M = sum w_k G_k Offset_k (weights > 0, the 8 largest, divided by their sum),
 * G_mesh for a vertex without weights. DQS: the dual quaternions blended (each on the
 * largest-weight one's hemisphere), divided by the real part's norm, turned back into
 * [R(r) | 2 vec(d conj(r))]. BIND: the rest pose, where a consistent file has one skinning
 * matrix per mesh whatever the bone (exit 3 if not); every weighted vertex placed by it. */
static void skin(double ticks, int mode)
{
    printf("vertex,x,y,z,nx,ny,nz\n");
    unsigned id = 0;
    for (unsigned mi = 0; mi < sc->mNumMeshes; mi++) {
        const struct aiMesh *mesh = sc->mMeshes[mi];
        const struct aiNode *mn = mesh_node(sc->mRootNode, mi);
        struct aiMatrix4x4 gm;
        if (mn) gm = global(mn, ticks);
        else aiIdentityMatrix4(&gm);
        struct aiMatrix4x4 *s = calloc(mesh->mNumBones + 1, sizeof *s);
        struct aiQuaternion (*dq)[2] = calloc(mesh->mNumBones + 1, sizeof *dq);
        int first = -1;
        for (unsigned b = 0; b < mesh->mNumBones; b++) {
            s[b] = global(by_name(sc->mRootNode, &mesh->mBones[b]->mName), ticks);
            aiMultiplyMatrix4(&s[b], &mesh->mBones[b]->mOffsetMatrix);
            if (mode == DQS && mesh->mBones[b]->mNumWeights) to_dq(&s[b], dq[b], mi);
            if (first < 0 && mesh->mBones[b]->mNumWeights) first = (int)b;
        }
        if (mode == BIND && first >= 0) {
            const ai_real *f = &s[first].a1, *g = &gm.a1;
            float big = 1, worst = 0, off_mesh = 0;
            for (int e = 0; e < 12; e++) big = fmaxf(big, fabsf(f[e]));
            for (unsigned b = 0; b < mesh->mNumBones; b++) {
                const ai_real *x = &s[b].a1;
                float d = 0;
                for (int e = 0; e < 12 && mesh->mBones[b]->mNumWeights; e++) d = fmaxf(d, fabsf(x[e] - f[e]));
                if (d > 1e-4f * big) {
                    fprintf(stderr, "%s: mesh %u: at rest, bone '%s' skins by a matrix %g away from bone "
                            "'%s''s: the rest pose is not a bind pose\n", path, mi,
                            mesh->mBones[b]->mName.data, d, mesh->mBones[first]->mName.data);
                    exit(3);
                }
                worst = fmaxf(worst, d);
            }
            for (int e = 0; e < 12; e++) off_mesh = fmaxf(off_mesh, fabsf(f[e] - g[e]));
            fprintf(stderr, "%s: mesh %u: at rest every bone skins by one matrix (within %g), %s the "
                    "mesh node's transform (max difference %g)\n", path, mi, worst,
                    off_mesh <= 1e-4f * big ? "which is" : "which is NOT", off_mesh);
        }
        struct aiQuaternion dqm[2];
        if (mode == DQS) to_dq(&gm, dqm, mi);
        for (unsigned v = 0; v < mesh->mNumVertices; v++, id++) {
            float w[8] = {0};
            unsigned bone[8] = {0}, k = 0;
            for (unsigned b = 0; b < mesh->mNumBones; b++)
                for (unsigned i = 0; i < mesh->mBones[b]->mNumWeights; i++) {
                    const struct aiVertexWeight *vw = &mesh->mBones[b]->mWeights[i];
                    if (vw->mVertexId != v || !(vw->mWeight > 0)) continue;
                    /* keep the 8 largest: replace the smallest kept when full */
                    unsigned at = k < 8 ? k++ : 8;
                    if (at == 8) {
                        unsigned lo = 0;
                        for (unsigned j = 1; j < 8; j++) if (w[j] < w[lo]) lo = j;
                        if (w[lo] >= vw->mWeight) continue;
                        at = lo;
                    }
                    w[at] = vw->mWeight;
                    bone[at] = b;
                }
            struct aiMatrix4x4 m = gm;
            float sum = 0;
            for (unsigned j = 0; j < k; j++) sum += w[j];
            if (mode == BIND && k) {
                m = s[first];
            } else if (mode == LBS && k) {
                memset(&m, 0, sizeof m);
                for (unsigned j = 0; j < k; j++) {
                    struct aiMatrix4x4 t = s[bone[j]];
                    ai_real *tf = &t.a1;
                    for (int e = 0; e < 16; e++) tf[e] *= w[j] / sum;
                    aiMatrix4Add(&m, &t);
                }
            } else if (mode == DQS) {
                struct aiQuaternion r = dqm[0], d = dqm[1];
                if (k) {
                    unsigned top = 0;
                    for (unsigned j = 1; j < k; j++) if (w[j] > w[top]) top = j;
                    memset(&r, 0, sizeof r);
                    memset(&d, 0, sizeof d);
                    const struct aiQuaternion *p = &dq[bone[top]][0];
                    for (unsigned j = 0; j < k; j++) {
                        const struct aiQuaternion *q = dq[bone[j]];
                        float c = w[j] / sum;
                        if (p->w * q[0].w + p->x * q[0].x + p->y * q[0].y + p->z * q[0].z < 0) c = -c;
                        r.w += c * q[0].w; r.x += c * q[0].x; r.y += c * q[0].y; r.z += c * q[0].z;
                        d.w += c * q[1].w; d.x += c * q[1].x; d.y += c * q[1].y; d.z += c * q[1].z;
                    }
                }
                float len = sqrtf(r.w * r.w + r.x * r.x + r.y * r.y + r.z * r.z);
                r.w /= len; r.x /= len; r.y /= len; r.z /= len;
                d.w /= len; d.x /= len; d.y /= len; d.z /= len;
                struct aiQuaternion rc = r;
                aiQuaternionConjugate(&rc);
                aiQuaternionMultiply(&d, &rc); /* d conj(r): (0, t / 2) for a unit pair */
                struct aiMatrix3x3 rm;
                aiMatrix3FromQuaternion(&rm, &r);
                aiMatrix4FromMatrix3(&m, &rm);
                m.a4 = 2 * d.x;
                m.b4 = 2 * d.y;
                m.c4 = 2 * d.z;
            }
            print_vertex(id, mesh, v, &m);
        }
        free(s);
        free(dq);
    }
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fputs("usage: asset-crosscheck sample|skin|bind FILE [--clip K | --rest] [--times T,..] [--time T] [--method lbs|dqs]\n", stderr);
        return 2;
    }
    path = argv[2];
    const char *clip = "0", *times = NULL, *time = "0", *method = "lbs";
    int rest = 0;
    for (int i = 3; i < argc; i++) {
        if (!strcmp(argv[i], "--rest")) rest = 1;
        else if (!strcmp(argv[i], "--clip") && i + 1 < argc) clip = argv[++i];
        else if (!strcmp(argv[i], "--times") && i + 1 < argc) times = argv[++i];
        else if (!strcmp(argv[i], "--time") && i + 1 < argc) time = argv[++i];
        else if (!strcmp(argv[i], "--method") && i + 1 < argc) method = argv[++i];
        else die("unknown argument ", argv[i]);
    }
    sc = aiImportFile(path, 0);
    if (!sc) die(aiGetErrorString(), NULL);
    if (!rest && sc->mNumAnimations) {
        unsigned k = (unsigned)atoi(clip);
        for (unsigned a = 0; a < sc->mNumAnimations; a++)
            if (!strcmp(sc->mAnimations[a]->mName.data, clip)) k = a;
        if (k >= sc->mNumAnimations) die("no such clip: ", clip);
        anim = sc->mAnimations[k];
    }
    if (!strcmp(argv[1], "sample") && times) {
        printf("time,joint,name,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23\n");
        char *list = calloc(strlen(times) + 1, 1);
        memcpy(list, times, strlen(times));
        for (char *t = strtok(list, ","); t; t = strtok(NULL, ",")) {
            joint_index = 0;
            print_joints(sc->mRootNode, atof(t), ticks_at(atof(t)));
        }
        free(list);
    } else if (!strcmp(argv[1], "skin")) {
        skin(ticks_at(atof(time)), strcmp(method, "dqs") ? LBS : DQS);
    } else if (!strcmp(argv[1], "bind")) {
        anim = NULL;
        skin(0, BIND);
    } else {
        die("unknown command ", argv[1]);
    }
    aiReleaseImport(sc);
    return 0;
}
