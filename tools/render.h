/*
 * A small software renderer for qbatch-anim render: skinned triangle meshes and skeleton bones,
 * several panels (one a time of the clip) side by side in one RGB PNG, so a skinning result can
 * be checked by eye.
 *
 * Every panel is seen by the same orthographic camera, framed once for all panels: the camera
 * fits the screen-space bounding box of frame_points and of every panel's vertices and bone
 * ends, with a margin, so the character moves across the panels as it moves in the clip.
 * Triangles are z-buffered and flat-shaded (two-sided Lambert from the face normal, a fixed
 * light, a grey-blue material on a light background); bones are 2-pixel lines drawn over the
 * meshes without a depth test, their ends as dots; a panel's label is drawn at its top left in a
 * built-in 5x7 bitmap font (printable ASCII).
 *
 * Non-finite coordinates are skipped (a triangle with a non-finite corner, a bone with a
 * non-finite end, a frame point), as are degenerate triangles; nothing is ever written outside
 * the image whatever the inputs. The PNG is written by libpng through tools/outfile.h: a failure
 * leaves nothing at the path (and an existing file there untouched).
 */
#ifndef QBATCH_TOOLS_RENDER_H
#define QBATCH_TOOLS_RENDER_H

#include <stddef.h>
#include <stdint.h>

/* One triangle mesh: positions as three arrays (SoA), triangles as 3 vertex indices each. */
typedef struct {
    size_t vertex_count;
    const float *x, *y, *z;
    size_t triangle_count;
    const uint32_t *tri;       /* 3 * triangle_count indices, each < vertex_count */
} qb_render_mesh;

/* What one panel shows: its meshes, its bones, an optional label. */
typedef struct {
    size_t mesh_count;
    const qb_render_mesh *meshes;
    size_t bone_count;
    const float *bones;        /* 6 floats a bone: x0 y0 z0 x1 y1 z1 (parent end first) */
    const char *label;         /* e.g. "t = 0.50 s", or NULL */
} qb_render_panel;

/* The camera. A zero field takes its default (width 480, height 640, up_axis 1). The camera
 * sits at azimuth yaw_deg about the up axis (0: in front, on the +Z side for +Y up, on the -Y
 * side for +Z up; positive turns it towards +X) and at elevation pitch_deg above the horizon
 * (in [-90, 90]), looking at the model. */
typedef struct {
    int width, height;         /* one panel, in pixels (1 to 8192 each) */
    float yaw_deg, pitch_deg;
    int up_axis;               /* 1: +Y up (glTF, FBX, BVH); 2: +Z up */
} qb_render_view;

/* The colours drawn (0xRRGGBB): background, the material lit head-on, bones, joints, text. */
#define QB_RENDER_BACKGROUND 0xf2f2eeu
#define QB_RENDER_MATERIAL   0xa8b8d8u
#define QB_RENDER_BONE       0xe0501eu
#define QB_RENDER_JOINT      0x282828u
#define QB_RENDER_TEXT       0x202020u

/*
 * Draws panel_count (>= 1) panels from left to right into one RGB PNG of
 * (panel_count * width) x height pixels at path ("-": standard output). view may be NULL (the
 * defaults, a front view). frame_points (3 floats a point, xyz; NULL when frame_count is 0) are
 * points the common framing must hold besides the panels' own geometry: the caller passes the
 * geometry of the whole clip here so the framing does not depend on which times are drawn.
 * Returns 0, or -1 with a message in err (errlen bytes, may be 0) and nothing written: bad
 * arguments (a NULL array with a non-zero count, a triangle index out of range, a bad view),
 * an image too large, no memory, or the file's error ("PATH: reason").
 */
int qb_render_png(const char *path, const qb_render_panel *panels, size_t panel_count,
                  const qb_render_view *view, const float *frame_points, size_t frame_count,
                  char *err, size_t errlen);

#endif /* QBATCH_TOOLS_RENDER_H */
