/* Software rendering of meshes and bones into a PNG (render.h). */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <png.h>

#include "outfile.h"
#include "render.h"

#define MAX_SIDE 8192             /* one panel's width or height */
#define MAX_WIDTH 1000000         /* the whole image's width (libpng's default limit) */
#define MAX_PIXELS (1u << 26)     /* the whole image: 192 MiB of RGB */
#define SEPARATOR 0xc8c8c8u       /* the line between two panels */
#define RING 0xffffffu            /* around a joint's dot */

static void fail(char *err, size_t len, const char *fmt, ...)
{
    if (!err || !len) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
}

/* ---- camera ------------------------------------------------------------------------------ */

/* An orthographic camera: a point p of the (+Y up) world goes to camera coordinates
 * (p.r, p.u, p.w), r to the right, u up, w towards the eye (larger w is nearer); the screen
 * maps (p.r, p.u) to pixels by one scale and offset, common to every panel. */
typedef struct {
    double r[3], u[3], w[3];
    int z_up;
    double scale, uc, vc;  /* screen x = px + (u - uc) scale, y = py - (v - vc) scale */
    double px, py;         /* the framing centre in a panel, pixels */
} camera;

static void camera_init(camera *c, double yaw_deg, double pitch_deg, int z_up)
{
    const double rad = 3.14159265358979323846 / 180;
    double sy = sin(yaw_deg * rad), cy = cos(yaw_deg * rad);
    double sp = sin(pitch_deg * rad), cp = cos(pitch_deg * rad);
    /* the eye direction w at azimuth yaw (from +Z towards +X) and elevation pitch; r is
     * horizontal, perpendicular to w; u = w x r completes a right-handed frame */
    double w[3] = {sy * cp, sp, cy * cp}, r[3] = {cy, 0, -sy}, u[3] = {-sp * sy, cp, -sp * cy};
    memcpy(c->r, r, sizeof r), memcpy(c->u, u, sizeof u), memcpy(c->w, w, sizeof w);
    c->z_up = z_up;
    c->scale = 1, c->uc = c->vc = c->px = c->py = 0;
}

/* camera coordinates of a point; 0 if it is not finite (then skipped by the caller) */
static int to_camera(const camera *c, float fx, float fy, float fz, double out[3])
{
    if (!isfinite(fx) || !isfinite(fy) || !isfinite(fz)) return 0;
    double x = fx, y = fy, z = fz;
    if (c->z_up) { /* +Z up to +Y up: a quarter turn about X, (x, y, z) -> (x, z, -y) */
        double t = y;
        y = z, z = -t;
    }
    out[0] = x * c->r[0] + y * c->r[1] + z * c->r[2];
    out[1] = x * c->u[0] + y * c->u[1] + z * c->u[2];
    out[2] = x * c->w[0] + y * c->w[1] + z * c->w[2];
    return 1;
}

static void screen(const camera *c, const double p[3], double *sx, double *sy)
{
    *sx = c->px + (p[0] - c->uc) * c->scale;
    *sy = c->py - (p[1] - c->vc) * c->scale; /* image rows grow downwards */
}

/* the screen-space bounding box of everything drawn or framed */
typedef struct {
    double lo[2], hi[2];
    int any;
} box2;

static void box_add(box2 *b, const camera *c, float x, float y, float z)
{
    double p[3];
    if (!to_camera(c, x, y, z, p)) return;
    for (int k = 0; k < 2; k++) {
        if (!b->any || p[k] < b->lo[k]) b->lo[k] = p[k];
        if (!b->any || p[k] > b->hi[k]) b->hi[k] = p[k];
    }
    b->any = 1;
}

/* ---- pixels ------------------------------------------------------------------------------ */

/* The image, and the panel being drawn: every write is clipped to the panel's rectangle. */
typedef struct {
    uint8_t *rgb;          /* total_w x h, 3 bytes a pixel */
    double *depth;         /* the panel's z-buffer, w x h */
    int total_w, w, h, x0; /* x0: the panel's first column */
} canvas;

static void put(const canvas *cv, int x, int y, uint32_t rgb)
{
    if (x < 0 || x >= cv->w || y < 0 || y >= cv->h) return;
    uint8_t *p = cv->rgb + 3 * ((size_t)y * (size_t)cv->total_w + (size_t)(cv->x0 + x));
    p[0] = (uint8_t)(rgb >> 16), p[1] = (uint8_t)(rgb >> 8), p[2] = (uint8_t)rgb;
}

/* a filled square of side n, its top left corner at (x, y) */
static void square(const canvas *cv, int x, int y, int n, uint32_t rgb)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) put(cv, x + i, y + j, rgb);
}

/* the pixel index nearest below v, for v anywhere (far coordinates land off the canvas) */
static int pix(double v)
{
    v = floor(v);
    return v < -1e6 ? -1000000 : v > 1e6 ? 1000000 : (int)v;
}

/* the pixel index nearest above v */
static int pixc(double v) { return -pix(-v); }

/* ---- triangles --------------------------------------------------------------------------- */

static const double light[3] = {-0.3, 0.5, 0.8}; /* towards the light: upper left, in front */

/* One triangle, z-buffered and flat-shaded; a, b, c in camera coordinates. */
static void triangle(const canvas *cv, const camera *cam, const double *a, const double *b,
                     const double *c)
{
    /* the face normal n = (b - a) x (c - a), zero for a degenerate triangle */
    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                   e1[0] * e2[1] - e1[1] * e2[0]};
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(nl > 0) || !isfinite(nl)) return;
    /* two-sided Lambert: the side facing the eye (n.w > 0) is the one lit */
    double ll = sqrt(light[0] * light[0] + light[1] * light[1] + light[2] * light[2]);
    double cosi = (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / (nl * ll);
    if (n[2] < 0) cosi = -cosi;
    double shade = 0.35 + 0.65 * (cosi > 0 ? cosi : 0); /* ambient + diffuse */
    uint32_t rgb = 0;
    for (int k = 16; k >= 0; k -= 8)
        rgb |= (uint32_t)lround(((QB_RENDER_MATERIAL >> k) & 0xff) * shade) << k;

    double x[3], y[3], z[3] = {a[2], b[2], c[2]};
    screen(cam, a, &x[0], &y[0]), screen(cam, b, &x[1], &y[1]), screen(cam, c, &x[2], &y[2]);
    /* edge function E_ij(p) = (pj - pi) x (p - pi), the 2-D cross product: twice the signed
     * area of (pi, pj, p), of one sign on each side of the edge; area = E_01(p2) */
    double area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    if (!(fabs(area) > 1e-12)) return; /* edge-on or degenerate on screen: covers nothing */
    /* the pixels whose centres (i + 0.5, j + 0.5) can lie inside, clipped to the panel */
    double xlo = fmin(fmin(x[0], x[1]), x[2]), xhi = fmax(fmax(x[0], x[1]), x[2]);
    double ylo = fmin(fmin(y[0], y[1]), y[2]), yhi = fmax(fmax(y[0], y[1]), y[2]);
    int i0 = pixc(xlo - 0.5), i1 = pix(xhi - 0.5), j0 = pixc(ylo - 0.5), j1 = pix(yhi - 0.5);
    if (i0 < 0) i0 = 0;
    if (j0 < 0) j0 = 0;
    if (i1 > cv->w - 1) i1 = cv->w - 1;
    if (j1 > cv->h - 1) j1 = cv->h - 1;
    double inv = 1 / area;
    for (int j = j0; j <= j1; j++) {
        double py = j + 0.5;
        for (int i = i0; i <= i1; i++) {
            double px = i + 0.5;
            /* barycentric coordinates: l0 = E_12(p) / area (the sub-triangle opposite p0),
             * l1 = E_20(p) / area, l2 = E_01(p) / area; p is inside when all are >= 0 */
            double l0 = ((x[2] - x[1]) * (py - y[1]) - (y[2] - y[1]) * (px - x[1])) * inv;
            double l1 = ((x[0] - x[2]) * (py - y[2]) - (y[0] - y[2]) * (px - x[2])) * inv;
            double l2 = 1 - l0 - l1;
            if (l0 < 0 || l1 < 0 || l2 < 0) continue;
            /* orthographic depth is affine in screen space: the barycentric mix is exact */
            double d = l0 * z[0] + l1 * z[1] + l2 * z[2];
            double *zb = cv->depth + (size_t)j * (size_t)cv->w + (size_t)i;
            if (d > *zb) {
                *zb = d;
                put(cv, i, j, rgb);
            }
        }
    }
}

/* ---- bones and text ---------------------------------------------------------------------- */

/* A 2-pixel line from (ax, ay) to (bx, by): the segment is first clipped to the panel
 * (Liang-Barsky: p = a + t (b - a) stays inside for t in [t0, t1]), then stamped with a 2x2
 * square at steps of at most a pixel. */
static void line2(const canvas *cv, double ax, double ay, double bx, double by, uint32_t rgb)
{
    double dx = bx - ax, dy = by - ay, t0 = 0, t1 = 1;
    double p[4] = {-dx, dx, -dy, dy};
    double q[4] = {ax + 2, cv->w + 2 - ax, ay + 2, cv->h + 2 - ay};
    for (int k = 0; k < 4; k++) {
        if (p[k] == 0) {
            if (q[k] < 0) return; /* parallel to this side and outside it */
            continue;
        }
        double t = q[k] / p[k];
        if (p[k] < 0) t0 = t > t0 ? t : t0;
        else t1 = t < t1 ? t : t1;
    }
    if (!(t0 <= t1)) return;
    double sx = ax + t0 * dx, sy = ay + t0 * dy, ex = ax + t1 * dx, ey = ay + t1 * dy;
    double len = fmax(fabs(ex - sx), fabs(ey - sy));
    int steps = (int)ceil(len) + 1; /* len < w + h + 8 after clipping */
    for (int s = 0; s <= steps; s++) {
        double t = (double)s / steps;
        square(cv, pix(sx + t * (ex - sx) - 0.5), pix(sy + t * (ey - sy) - 0.5), 2, rgb);
    }
}

static void dot(const canvas *cv, double cx, double cy, double radius, uint32_t rgb)
{
    int i0 = pix(cx - radius), i1 = pix(cx + radius), j0 = pix(cy - radius), j1 = pix(cy + radius);
    if (i0 < 0) i0 = 0;
    if (j0 < 0) j0 = 0;
    if (i1 > cv->w - 1) i1 = cv->w - 1;
    if (j1 > cv->h - 1) j1 = cv->h - 1;
    for (int j = j0; j <= j1; j++)
        for (int i = i0; i <= i1; i++) {
            double ddx = i + 0.5 - cx, ddy = j + 0.5 - cy;
            if (ddx * ddx + ddy * ddy <= radius * radius) put(cv, i, j, rgb);
        }
}

/* A 5x7 font of printable ASCII, from ' ' (32) to '~' (126): 7 rows a glyph, top first, bit 4
 * the leftmost column. */
static const uint8_t font[95][7] = {
    {0x00,0x00,0x00,0x00,0x00,0x00,0x00}, {0x04,0x04,0x04,0x04,0x04,0x00,0x04}, /*  ! */
    {0x0a,0x0a,0x00,0x00,0x00,0x00,0x00}, {0x0a,0x0a,0x1f,0x0a,0x1f,0x0a,0x0a}, /* "# */
    {0x04,0x0f,0x14,0x0e,0x05,0x1e,0x04}, {0x18,0x19,0x02,0x04,0x08,0x13,0x03}, /* $% */
    {0x0c,0x12,0x14,0x08,0x15,0x12,0x0d}, {0x04,0x04,0x08,0x00,0x00,0x00,0x00}, /* &' */
    {0x02,0x04,0x08,0x08,0x08,0x04,0x02}, {0x08,0x04,0x02,0x02,0x02,0x04,0x08}, /* () */
    {0x00,0x04,0x15,0x0e,0x15,0x04,0x00}, {0x00,0x04,0x04,0x1f,0x04,0x04,0x00}, /* *+ */
    {0x00,0x00,0x00,0x00,0x0c,0x04,0x08}, {0x00,0x00,0x00,0x1f,0x00,0x00,0x00}, /* ,- */
    {0x00,0x00,0x00,0x00,0x00,0x0c,0x0c}, {0x00,0x01,0x02,0x04,0x08,0x10,0x00}, /* ./ */
    {0x0e,0x11,0x13,0x15,0x19,0x11,0x0e}, {0x04,0x0c,0x04,0x04,0x04,0x04,0x0e}, /* 01 */
    {0x0e,0x11,0x01,0x02,0x04,0x08,0x1f}, {0x1f,0x02,0x04,0x02,0x01,0x11,0x0e}, /* 23 */
    {0x02,0x06,0x0a,0x12,0x1f,0x02,0x02}, {0x1f,0x10,0x1e,0x01,0x01,0x11,0x0e}, /* 45 */
    {0x06,0x08,0x10,0x1e,0x11,0x11,0x0e}, {0x1f,0x01,0x02,0x04,0x08,0x08,0x08}, /* 67 */
    {0x0e,0x11,0x11,0x0e,0x11,0x11,0x0e}, {0x0e,0x11,0x11,0x0f,0x01,0x02,0x0c}, /* 89 */
    {0x00,0x0c,0x0c,0x00,0x0c,0x0c,0x00}, {0x00,0x0c,0x0c,0x00,0x0c,0x04,0x08}, /* :; */
    {0x02,0x04,0x08,0x10,0x08,0x04,0x02}, {0x00,0x00,0x1f,0x00,0x1f,0x00,0x00}, /* <= */
    {0x08,0x04,0x02,0x01,0x02,0x04,0x08}, {0x0e,0x11,0x01,0x02,0x04,0x00,0x04}, /* >? */
    {0x0e,0x11,0x01,0x0d,0x15,0x15,0x0e}, {0x0e,0x11,0x11,0x1f,0x11,0x11,0x11}, /* @A */
    {0x1e,0x11,0x11,0x1e,0x11,0x11,0x1e}, {0x0e,0x11,0x10,0x10,0x10,0x11,0x0e}, /* BC */
    {0x1c,0x12,0x11,0x11,0x11,0x12,0x1c}, {0x1f,0x10,0x10,0x1e,0x10,0x10,0x1f}, /* DE */
    {0x1f,0x10,0x10,0x1e,0x10,0x10,0x10}, {0x0e,0x11,0x10,0x17,0x11,0x11,0x0f}, /* FG */
    {0x11,0x11,0x11,0x1f,0x11,0x11,0x11}, {0x0e,0x04,0x04,0x04,0x04,0x04,0x0e}, /* HI */
    {0x07,0x02,0x02,0x02,0x02,0x12,0x0c}, {0x11,0x12,0x14,0x18,0x14,0x12,0x11}, /* JK */
    {0x10,0x10,0x10,0x10,0x10,0x10,0x1f}, {0x11,0x1b,0x15,0x15,0x11,0x11,0x11}, /* LM */
    {0x11,0x11,0x19,0x15,0x13,0x11,0x11}, {0x0e,0x11,0x11,0x11,0x11,0x11,0x0e}, /* NO */
    {0x1e,0x11,0x11,0x1e,0x10,0x10,0x10}, {0x0e,0x11,0x11,0x11,0x15,0x12,0x0d}, /* PQ */
    {0x1e,0x11,0x11,0x1e,0x14,0x12,0x11}, {0x0f,0x10,0x10,0x0e,0x01,0x01,0x1e}, /* RS */
    {0x1f,0x04,0x04,0x04,0x04,0x04,0x04}, {0x11,0x11,0x11,0x11,0x11,0x11,0x0e}, /* TU */
    {0x11,0x11,0x11,0x11,0x11,0x0a,0x04}, {0x11,0x11,0x11,0x15,0x15,0x15,0x0a}, /* VW */
    {0x11,0x11,0x0a,0x04,0x0a,0x11,0x11}, {0x11,0x11,0x0a,0x04,0x04,0x04,0x04}, /* XY */
    {0x1f,0x01,0x02,0x04,0x08,0x10,0x1f}, {0x0e,0x08,0x08,0x08,0x08,0x08,0x0e}, /* Z[ */
    {0x00,0x10,0x08,0x04,0x02,0x01,0x00}, {0x0e,0x02,0x02,0x02,0x02,0x02,0x0e}, /* \\] */
    {0x04,0x0a,0x11,0x00,0x00,0x00,0x00}, {0x00,0x00,0x00,0x00,0x00,0x00,0x1f}, /* ^_ */
    {0x08,0x04,0x02,0x00,0x00,0x00,0x00}, {0x00,0x00,0x0e,0x01,0x0f,0x11,0x0f}, /* `a */
    {0x10,0x10,0x16,0x19,0x11,0x11,0x1e}, {0x00,0x00,0x0e,0x10,0x10,0x11,0x0e}, /* bc */
    {0x01,0x01,0x0d,0x13,0x11,0x11,0x0f}, {0x00,0x00,0x0e,0x11,0x1f,0x10,0x0e}, /* de */
    {0x06,0x09,0x08,0x1c,0x08,0x08,0x08}, {0x00,0x0f,0x11,0x11,0x0f,0x01,0x0e}, /* fg */
    {0x10,0x10,0x16,0x19,0x11,0x11,0x11}, {0x04,0x00,0x0c,0x04,0x04,0x04,0x0e}, /* hi */
    {0x02,0x00,0x06,0x02,0x02,0x12,0x0c}, {0x10,0x10,0x12,0x14,0x18,0x14,0x12}, /* jk */
    {0x0c,0x04,0x04,0x04,0x04,0x04,0x0e}, {0x00,0x00,0x1a,0x15,0x15,0x11,0x11}, /* lm */
    {0x00,0x00,0x16,0x19,0x11,0x11,0x11}, {0x00,0x00,0x0e,0x11,0x11,0x11,0x0e}, /* no */
    {0x00,0x00,0x1e,0x11,0x1e,0x10,0x10}, {0x00,0x00,0x0d,0x13,0x0f,0x01,0x01}, /* pq */
    {0x00,0x00,0x16,0x19,0x10,0x10,0x10}, {0x00,0x00,0x0e,0x10,0x0e,0x01,0x1e}, /* rs */
    {0x08,0x08,0x1c,0x08,0x08,0x09,0x06}, {0x00,0x00,0x11,0x11,0x11,0x13,0x0d}, /* tu */
    {0x00,0x00,0x11,0x11,0x11,0x0a,0x04}, {0x00,0x00,0x11,0x11,0x15,0x15,0x0a}, /* vw */
    {0x00,0x00,0x11,0x0a,0x04,0x0a,0x11}, {0x00,0x00,0x11,0x11,0x0f,0x01,0x0e}, /* xy */
    {0x00,0x00,0x1f,0x02,0x04,0x08,0x1f}, {0x02,0x04,0x04,0x08,0x04,0x04,0x02}, /* z{ */
    {0x04,0x04,0x04,0x04,0x04,0x04,0x04}, {0x08,0x04,0x04,0x02,0x04,0x04,0x08}, /* |} */
    {0x00,0x00,0x08,0x15,0x02,0x00,0x00}, /* ~ */
};

/* text from (x, y), its top left corner, each font pixel an s x s square; characters outside
 * printable ASCII drawn as '?' */
static void text(const canvas *cv, int x, int y, int s, const char *str, uint32_t rgb)
{
    for (; *str && x < cv->w; str++, x += 6 * s) {
        unsigned ch = (unsigned char)*str;
        const uint8_t *g = font[(ch >= 32 && ch <= 126 ? ch : '?') - 32];
        for (int row = 0; row < 7; row++)
            for (int col = 0; col < 5; col++)
                if (g[row] & (0x10 >> col)) square(cv, x + col * s, y + row * s, s, rgb);
    }
}

/* ---- the image --------------------------------------------------------------------------- */

/* the arguments' arrays and indices; 0, or -1 with a message */
static int check(const qb_render_panel *panels, size_t panel_count, const float *frame_points,
                 size_t frame_count, size_t *max_vertices, char *err, size_t errlen)
{
    if (!panels || !panel_count) return fail(err, errlen, "no panels to draw"), -1;
    if (frame_count && !frame_points) return fail(err, errlen, "frame_points is NULL"), -1;
    if (frame_count > SIZE_MAX / 3) return fail(err, errlen, "too many frame points"), -1;
    *max_vertices = 0;
    for (size_t p = 0; p < panel_count; p++) {
        const qb_render_panel *pa = &panels[p];
        if (pa->mesh_count && !pa->meshes) return fail(err, errlen, "panel %zu: meshes is NULL", p), -1;
        if (pa->bone_count && !pa->bones) return fail(err, errlen, "panel %zu: bones is NULL", p), -1;
        if (pa->bone_count > SIZE_MAX / 6) return fail(err, errlen, "panel %zu: too many bones", p), -1;
        for (size_t m = 0; m < pa->mesh_count; m++) {
            const qb_render_mesh *me = &pa->meshes[m];
            if (me->vertex_count && (!me->x || !me->y || !me->z))
                return fail(err, errlen, "panel %zu mesh %zu: a position array is NULL", p, m), -1;
            if (me->triangle_count && !me->tri)
                return fail(err, errlen, "panel %zu mesh %zu: tri is NULL", p, m), -1;
            if (me->triangle_count > SIZE_MAX / 3 || me->vertex_count > SIZE_MAX / (3 * sizeof(double)))
                return fail(err, errlen, "panel %zu mesh %zu: too large", p, m), -1;
            for (size_t t = 0; t < 3 * me->triangle_count; t++)
                if (me->tri[t] >= me->vertex_count)
                    return fail(err, errlen,
                                "panel %zu mesh %zu triangle %zu: vertex %lu out of range "
                                "(%zu vertices)",
                                p, m, t / 3, (unsigned long)me->tri[t], me->vertex_count), -1;
            if (me->vertex_count > *max_vertices) *max_vertices = me->vertex_count;
        }
    }
    return 0;
}

static void panel(const canvas *cv, const camera *cam, const qb_render_panel *pa, double *proj,
                  int font_scale)
{
    for (size_t k = 0; k < (size_t)cv->w * (size_t)cv->h; k++) cv->depth[k] = -INFINITY;
    for (size_t m = 0; m < pa->mesh_count; m++) {
        const qb_render_mesh *me = &pa->meshes[m];
        for (size_t v = 0; v < me->vertex_count; v++) /* a non-finite vertex: NaN, skipped */
            if (!to_camera(cam, me->x[v], me->y[v], me->z[v], proj + 3 * v)) proj[3 * v] = NAN;
        for (size_t t = 0; t < me->triangle_count; t++) {
            const uint32_t *ix = me->tri + 3 * t;
            const double *a = proj + 3 * (size_t)ix[0], *b = proj + 3 * (size_t)ix[1],
                         *c = proj + 3 * (size_t)ix[2];
            if (isnan(a[0]) || isnan(b[0]) || isnan(c[0])) continue;
            triangle(cv, cam, a, b, c);
        }
    }
    /* bones over the meshes, then the joints over the bones */
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < pa->bone_count; i++) {
            const float *s = pa->bones + 6 * i;
            double a[3], b[3], ax, ay, bx, by;
            if (!to_camera(cam, s[0], s[1], s[2], a) || !to_camera(cam, s[3], s[4], s[5], b)) continue;
            screen(cam, a, &ax, &ay), screen(cam, b, &bx, &by);
            if (!pass) {
                line2(cv, ax, ay, bx, by, QB_RENDER_BONE);
            } else {
                /* a dark dot in a light ring, seen on light and dark faces alike */
                dot(cv, ax, ay, 4, RING), dot(cv, bx, by, 4, RING);
                dot(cv, ax, ay, 2.8, QB_RENDER_JOINT), dot(cv, bx, by, 2.8, QB_RENDER_JOINT);
            }
        }
    if (pa->label) text(cv, 3 * font_scale, 3 * font_scale, font_scale, pa->label, QB_RENDER_TEXT);
}

int qb_render_png(const char *path, const qb_render_panel *panels, size_t panel_count,
                  const qb_render_view *view, const float *frame_points, size_t frame_count,
                  char *err, size_t errlen)
{
    qb_render_view vw = view ? *view : (qb_render_view){0, 0, 0, 0, 0};
    if (!path) return fail(err, errlen, "no output path"), -1;
    if (vw.width < 0 || vw.width > MAX_SIDE || vw.height < 0 || vw.height > MAX_SIDE)
        return fail(err, errlen, "%s: panel size %dx%d out of range (1 to %d)", path, vw.width,
                    vw.height, MAX_SIDE), -1;
    if (vw.up_axis < 0 || vw.up_axis > 2)
        return fail(err, errlen, "%s: up_axis %d (1: +Y up, 2: +Z up)", path, vw.up_axis), -1;
    if (!isfinite(vw.yaw_deg) || !(vw.pitch_deg >= -90 && vw.pitch_deg <= 90))
        return fail(err, errlen, "%s: view yaw %g, pitch %g (pitch in [-90, 90])", path,
                    (double)vw.yaw_deg, (double)vw.pitch_deg), -1;
    int w = vw.width ? vw.width : 480, h = vw.height ? vw.height : 640;
    size_t max_vertices;
    char msg[4608]; /* room for a path and its reason */
    if (check(panels, panel_count, frame_points, frame_count, &max_vertices, msg, sizeof msg))
        return fail(err, errlen, "%s: %s", path, msg), -1;
    if (panel_count > MAX_WIDTH / (size_t)w || panel_count * (size_t)w * (size_t)h > MAX_PIXELS)
        return fail(err, errlen, "%s: image too large (%zu panels of %dx%d)", path, panel_count,
                    w, h), -1;

    /* the common framing: the screen box of everything, fitted into the panel less a margin
     * and, when any panel has a label, the label's band */
    camera cam;
    camera_init(&cam, vw.yaw_deg, vw.pitch_deg, vw.up_axis == 2);
    box2 box = {{0, 0}, {0, 0}, 0};
    for (size_t i = 0; i < frame_count; i++)
        box_add(&box, &cam, frame_points[3 * i], frame_points[3 * i + 1], frame_points[3 * i + 2]);
    int labels = 0;
    for (size_t p = 0; p < panel_count; p++) {
        const qb_render_panel *pa = &panels[p];
        labels |= pa->label && pa->label[0];
        for (size_t m = 0; m < pa->mesh_count; m++)
            for (size_t v = 0; v < pa->meshes[m].vertex_count; v++)
                box_add(&box, &cam, pa->meshes[m].x[v], pa->meshes[m].y[v], pa->meshes[m].z[v]);
        for (size_t i = 0; i < 2 * pa->bone_count; i++)
            box_add(&box, &cam, pa->bones[3 * i], pa->bones[3 * i + 1], pa->bones[3 * i + 2]);
    }
    int font_scale = h >= 320 ? h / 320 : 1;
    double margin = 0.06 * (w < h ? w : h), top = labels ? 13.0 * font_scale : 0;
    double avail_w = fmax(w - 2 * margin, 1), avail_h = fmax(h - top - 2 * margin, 1);
    double du = box.hi[0] - box.lo[0], dv = box.hi[1] - box.lo[1], s = INFINITY;
    if (du > 0) s = avail_w / du;
    if (dv > 0) s = fmin(s, avail_h / dv);
    cam.scale = isfinite(s) && s > 0 ? s : 1; /* one point, or none: centred at any scale */
    cam.uc = 0.5 * (box.lo[0] + box.hi[0]), cam.vc = 0.5 * (box.lo[1] + box.hi[1]);
    cam.px = 0.5 * w, cam.py = top + margin + 0.5 * avail_h;

    size_t total_w = panel_count * (size_t)w, npix = total_w * (size_t)h;
    canvas cv = {malloc(3 * npix), malloc((size_t)w * (size_t)h * sizeof(double)), (int)total_w,
                 w, h, 0};
    double *proj = malloc((max_vertices ? max_vertices : 1) * 3 * sizeof(double));
    int rc = -1;
    if (!cv.rgb || !cv.depth || !proj) {
        fail(err, errlen, "%s: out of memory (%zu panels of %dx%d)", path, panel_count, w, h);
        goto out;
    }
    for (size_t k = 0; k < npix; k++) {
        cv.rgb[3 * k] = (uint8_t)(QB_RENDER_BACKGROUND >> 16);
        cv.rgb[3 * k + 1] = (uint8_t)(QB_RENDER_BACKGROUND >> 8);
        cv.rgb[3 * k + 2] = (uint8_t)QB_RENDER_BACKGROUND;
    }
    for (size_t p = 0; p < panel_count; p++) {
        cv.x0 = (int)p * w;
        panel(&cv, &cam, &panels[p], proj, font_scale);
        if (p)
            for (int j = 0; j < h; j++) put(&cv, 0, j, SEPARATOR);
    }

    /* libpng's simplified writer on the outfile's stream (a temporary sibling of path) */
    qb_outfile o;
    if (qb_outfile_open(&o, path, msg, sizeof msg) != 0) {
        fail(err, errlen, "%s", msg);
        goto out;
    }
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    im.width = (png_uint_32)total_w, im.height = (png_uint_32)h;
    im.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_stdio(&im, o.f, 0, cv.rgb, (png_int_32)(3 * total_w), NULL)) {
        fail(err, errlen, "%s: %s", path, im.message[0] ? im.message : "PNG write failed");
        if (o.f != stdout) fclose(o.f);
        qb_outfile_abort(&o);
        goto out;
    }
    rc = qb_outfile_commit(&o, msg, sizeof msg);
    if (rc) fail(err, errlen, "%s", msg);
out:
    free(cv.rgb), free(cv.depth), free(proj);
    return rc;
}
