/*
 * qbatch assets: skeletons, clips and skinned meshes read from real files (glTF 2.0, FBX,
 * Collada, X, BVH, MD5, SMD and whatever else the Open Asset Import Library reads), in
 * qbatch's own layouts, ready for the jobs of qbatch_anim.h.
 *
 * Built when the library was configured with assimp (meson feature `assets`); otherwise
 * qb_asset_load returns QB_ERR_UNSUPPORTED with a message saying so.
 *
 * Space: everything is in the space of the file's scene root: the product of the node
 * transforms from the root's children down, the root node's own transform left out unless
 * the root is itself a joint (as assimp makes a BVH file's first joint the scene root).
 */
#ifndef QBATCH_QBATCH_ASSET_H
#define QBATCH_QBATCH_ASSET_H

#include <stddef.h>
#include <stdint.h>

#include "qbatch/qbatch.h"
#include "qbatch/qbatch_anim.h"

#ifdef __cplusplus
extern "C" {
#endif

#define QB_ASSET_MAX_INFLUENCES 8

/*
 * One clip of the file: one track per skeleton joint (a joint the animation leaves alone
 * holds its rest transform), key times in seconds (ticks / ticks per second, 25 ticks a
 * second where the file says 0, as assimp documents). A joint's position, rotation and
 * scale keys may lie at different times in the file; its track has a key at each time any
 * of them has one, the other channels evaluated there exactly as the file's interpolation
 * (slerp of rotations, lerp of positions and scales), so QB_INTERP_SLERP sampling of the
 * track is the file's own curve.
 */
typedef struct {
    const char *name;
    float duration;              /* seconds */
    double ticks_per_second;     /* as used (25 where the file says 0) */
    const qb_clip *clip;         /* owned by the asset */
    /* keys[3 j + c]: the file's key count for joint j, channel c (0 position, 1 rotation,
     * 2 scale); all 0 for a joint without a channel in this animation */
    const size_t *keys;
} qb_asset_clip;

/*
 * Vertices of one influence count: vertices [first, first + count) of the mesh, each with
 * `influences` influences, the palette entries and weights of vertex first + i at
 * joints[i * influences ..] and weights[i * influences ..] (weights sorted, largest first,
 * summing to 1). One qb_skin_lbs / qb_skin_dqs call a part.
 */
typedef struct {
    size_t first, count;
    int influences;         /* 1..8 */
    const uint16_t *joints; /* [count * influences]: palette entries */
    const float *weights;   /* [count * influences] */
} qb_asset_part;

/*
 * One mesh as ready-to-run skinning streams. Vertices identical in every attribute are
 * welded (as assimp's JoinIdenticalVertices step does) and ordered by influence count into
 * parts (as ozz-animation's mesh tool does: no vertex pays for influences it lacks; the
 * measurement is in docs/assets.md); source_vertex maps each of the file's vertices, in
 * assimp's order, to its vertex here. Weights are divided by their sum, and more than 8 keep
 * the 8 largest. A vertex with no weight follows its mesh's node: one influence of weight 1
 * on a palette entry for that node (a joint then) with the identity as inverse bind.
 */
typedef struct {
    const char *name;
    size_t vertex_count;           /* welded */
    int influences;                /* 1..8: the most any vertex has */
    size_t part_count;             /* parts, by increasing influence count */
    const qb_asset_part *parts;
    qb_const_vec3_soa positions;   /* [vertex_count] each, the mesh's own space */
    qb_const_vec3_soa normals;     /* x == NULL when the file has none */
    size_t palette_count;          /* palette entries the mesh uses */
    const uint16_t *joint_remap;   /* [palette_count]: skeleton joint of each entry */
    const float *inverse_bind;     /* [12 palette_count]: 3x4 row-major, mesh to joint space */
    size_t source_vertex_count;    /* vertices as assimp gives them */
    const uint32_t *source_vertex; /* [source_vertex_count]: welded index */
    size_t renormalised;           /* vertices whose weights did not sum to 1 within 1e-5 */
    size_t truncated;              /* vertices that had more than 8 influences */
    size_t unweighted;             /* vertices with no weight, following the mesh's node */
    size_t triangle_count;         /* the file's triangles (polygons as fans; lines and
                                    * points are not kept) */
    const uint32_t *triangles;     /* [3 triangle_count]: source vertex indices */
    int node_joint;                /* the joint of the mesh's node, or -1 when it is none */
    float node_matrix[12];         /* the mesh's node in the rest pose, scene-root space (3x4
                                    * row-major; the identity when no node places the mesh):
                                    * where the bind pose puts the mesh's own space, so that
                                    * model-space rest matrix x inverse_bind[b] gives this for
                                    * every b of a file whose rest pose is its bind pose */
} qb_asset_mesh;

/* What a load must find; without it the load fails with QB_ERR_INVALID_INPUT. */
enum {
    QB_ASSET_NEED_SKELETON = 1u << 0, /* at least one joint */
    QB_ASSET_NEED_ANIMATION = 1u << 1,
    QB_ASSET_NEED_MESH = 1u << 2,      /* at least one mesh with vertices */
    QB_ASSET_NO_WELD = 1u << 3,        /* keep assimp's vertices as they are */
    QB_ASSET_NO_TRUNCATE = 1u << 4     /* refuse a vertex with more than 8 influences
                                        * instead of keeping its 8 largest */
};

typedef struct {
    /* the skeleton: joint_count joints in topological order (parents[j] < j, -1 for roots) */
    size_t joint_count;
    const char *const *joint_names; /* the nodes' names as assimp gives them */
    const int16_t *parents;
    qb_const_pose3_soa rest;        /* rest local transforms (the nodes' own transforms) */
    int rest_uniform;               /* non-zero when every rest and key scale is uniform */
    size_t clip_count;
    const qb_asset_clip *clips;
    size_t mesh_count;
    const qb_asset_mesh *meshes;
    /* what the file has that the asset leaves out, one line each ("mesh 3 'Cube': no
     * vertices", "animation 1 'x': mesh morph channels are not supported") */
    size_t refused_count;
    const char *const *refused;
    void *internal;
} qb_asset;

/*
 * Reads the file at path. flags: QB_ASSET_* above. Fails with QB_ERR_INVALID_INPUT and a
 * message naming the path and assimp's own reason for an unreadable, empty or malformed
 * file, a directory, what `flags` asks for and the file lacks, more than 32767 joints, a
 * joint transform that is not translation, rotation and scale (shear), or a weight on a
 * vertex that does not exist; nothing half-built is returned (*out = NULL then).
 * ctx gives the backend the clips are built with and receives the message.
 */
QB_API qb_status qb_asset_load(qb_context *ctx, const char *path, unsigned flags, qb_asset **out);

/* Releases an asset and everything it owns (its clips too). NULL is accepted. */
QB_API void qb_asset_destroy(qb_asset *asset);

#ifdef __cplusplus
}
#endif

#endif /* QBATCH_QBATCH_ASSET_H */
