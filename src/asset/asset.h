/*
 * The asset layer's inside: one build of an asset from an assimp scene. load.c reads the
 * file and the skeleton, clips.c the animations, meshes.c the skinning streams; every
 * allocation goes through the store, so a failure anywhere frees everything at once.
 */
#ifndef QBATCH_ASSET_ASSET_H
#define QBATCH_ASSET_ASSET_H

#include <assimp/scene.h>
#include <stddef.h>

#include "qbatch/qbatch_asset.h"

/* the asset and everything it owns: blocks of memory and clips */
typedef struct {
    qb_asset pub;
    void **blocks;
    size_t block_count, block_cap;
    qb_clip **clips;
    size_t clip_count;
    char **refused;
    size_t refused_count, refused_cap;
} qb_asset_store;

typedef struct {
    qb_context *ctx;
    const char *path;
    unsigned flags;
    int gltf; /* a .gltf or .glb file: weights must sum to 1 */
    const struct aiScene *scene;
    qb_asset_store *store;
    /* every node of the scene in depth-first pre-order, its parent's position there (-1 for
     * the root) and its joint index (-1: not a joint) */
    const struct aiNode **nodes;
    int *node_parent, *node_joint;
    size_t node_count;
    const struct aiNode **joint_node; /* [joint_count] */
    size_t joint_count;
    const struct aiNode **mesh_node;  /* [mNumMeshes]: first node placing each mesh, or NULL */
} qb_asset_build;

/* zeroed memory owned by the asset (NULL when out of memory) */
void *qb_asset_grab(qb_asset_store *s, size_t bytes);
/* a copy of an assimp name owned by the asset (NULL when out of memory) */
const char *qb_asset_copy_name(qb_asset_store *s, const struct aiString *name);
/* records one line of what the asset leaves out; returns 0, or -1 when out of memory */
int qb_asset_refuse(qb_asset_store *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* the first node named `name` in pre-order, its position in b->nodes, or -1 */
int qb_asset_node_named(const qb_asset_build *b, const struct aiString *name);

/*
 * A node's transform as translation, rotation and per-axis scale, A = R diag(s), s the
 * column norms of A. Returns 0, or -1 when A has shear (R not orthonormal within 1e-4),
 * a zero column or a negative determinant (a mirror): TRS cannot hold those.
 */
int qb_asset_decompose(const struct aiMatrix4x4 *m, double q[4], double t[3], double s[3]);

/* builds pub.clips, and pub.meshes; each returns QB_OK or the failure it reported */
qb_status qb_asset_build_clips(qb_asset_build *b);
qb_status qb_asset_build_meshes(qb_asset_build *b);

#endif /* QBATCH_ASSET_ASSET_H */
