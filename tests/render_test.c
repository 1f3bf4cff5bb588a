/*
 * tools/render.c (qb_render_png): cubes, boxes and quads drawn and read back with libpng: the
 * image's size and colour type, the background at the corners, a shaded pixel at the object's
 * projected centre, the common framing and its margin, the up axis, the z-buffer (either
 * drawing order), two-sided shading, bones over the meshes; bad paths and bad arguments
 * refused with a message and nothing left behind; NaN, infinite, huge and degenerate inputs
 * drawn without a crash (the ASan build checks every access).
 *
 *   render_test                  the cmocka cases
 *   render_test --demo OUT.png   writes a bending two-bone tube at four times, to look at
 */
#include <dirent.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>
#include <png.h>

#include "tools/render.h"

#define BG_R (QB_RENDER_BACKGROUND >> 16)
#define BG_G ((QB_RENDER_BACKGROUND >> 8) & 0xff)
#define BG_B (QB_RENDER_BACKGROUND & 0xff)

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    const char *t = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/qbrender.XXXXXX", t && *t ? t : "/tmp");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    DIR *d = opendir(tmpdir);
    struct dirent *e;
    char p[512];
    while (d && (e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            snprintf(p, sizeof p, "%s/%s", tmpdir, e->d_name), unlink(p);
    if (d) closedir(d);
    return rmdir(tmpdir);
}

static int entries(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    while (d && (e = readdir(d))) n += strcmp(e->d_name, ".") && strcmp(e->d_name, "..");
    if (d) closedir(d);
    return n;
}

/* an RGB PNG read back (NULL if it is not one), its size in w, h */
static uint8_t *read_png(const char *path, int *w, int *h)
{
    png_image im;
    memset(&im, 0, sizeof im);
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path)) return NULL;
    if (im.format != PNG_FORMAT_RGB) return png_image_free(&im), NULL;
    uint8_t *buf = malloc(PNG_IMAGE_SIZE(im));
    if (!buf || !png_image_finish_read(&im, NULL, buf, 0, NULL)) return free(buf), png_image_free(&im), NULL;
    *w = (int)im.width, *h = (int)im.height;
    return buf;
}

static const uint8_t *px(const uint8_t *img, int w, int x, int y) { return img + 3 * ((size_t)y * w + x); }

static int is_bg(const uint8_t *p) { return p[0] == BG_R && p[1] == BG_G && p[2] == BG_B; }

static int same(const uint8_t *a, const uint8_t *b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

/* the box of the non-background pixels of columns [x0, x0 + pw); 0 if there are none */
static int silhouette(const uint8_t *img, int w, int h, int x0, int pw, int box[4])
{
    box[0] = box[1] = 1 << 30, box[2] = box[3] = -1;
    for (int y = 0; y < h; y++)
        for (int x = x0; x < x0 + pw; x++)
            if (!is_bg(px(img, w, x, y))) {
                if (x - x0 < box[0]) box[0] = x - x0;
                if (x - x0 > box[2]) box[2] = x - x0;
                if (y < box[1]) box[1] = y;
                if (y > box[3]) box[3] = y;
            }
    return box[2] >= 0;
}

/* a box of half-sizes (hx, hy, hz) about c: 8 vertices, 12 triangles */
typedef struct {
    float x[8], y[8], z[8];
    uint32_t tri[36];
} box_mesh;

static void make_box(box_mesh *b, float cx, float cy, float cz, float hx, float hy, float hz)
{
    static const uint32_t faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                         {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (int i = 0; i < 8; i++) { /* vertex i: bit 2 = +x, bit 1 = +y, bit 0 = +z */
        b->x[i] = cx + (i & 4 ? hx : -hx);
        b->y[i] = cy + (i & 2 ? hy : -hy);
        b->z[i] = cz + (i & 1 ? hz : -hz);
    }
    for (int f = 0; f < 6; f++) {
        const uint32_t *q = faces[f];
        uint32_t t[6] = {q[0], q[1], q[2], q[0], q[2], q[3]};
        memcpy(b->tri + 6 * f, t, sizeof t);
    }
}

static qb_render_mesh box_render_mesh(const box_mesh *b)
{
    return (qb_render_mesh){8, b->x, b->y, b->z, 12, b->tri};
}

static void path_in(char *p, size_t n, const char *name) { snprintf(p, n, "%s/%s", tmpdir, name); }

/* Two panels of a cube centred at (1, 2, 3), the second with a bone through it: size, colour
 * type, background corners, a shaded pixel at the centre, three faces of three shades, the
 * fit (the cube touches the margin on one axis and is centred), the bone over the cube. */
static void test_cube(void **state)
{
    (void)state;
    box_mesh b;
    make_box(&b, 1, 2, 3, 1, 1, 1);
    qb_render_mesh m = box_render_mesh(&b);
    const float bone[6] = {0, 1, 2, 2, 3, 4}; /* the cube's diagonal */
    qb_render_panel panels[2] = {{1, &m, 0, NULL, NULL}, {1, &m, 1, bone, NULL}};
    qb_render_view view = {480, 640, 30, 20, 1};
    char path[512], err[512] = "";
    path_in(path, sizeof path, "cube.png");
    assert_int_equal(qb_render_png(path, panels, 2, &view, NULL, 0, err, sizeof err), 0);
    int w, h;
    uint8_t *img = read_png(path, &w, &h);
    assert_non_null(img);
    assert_int_equal(w, 960);
    assert_int_equal(h, 640);
    assert_true(is_bg(px(img, w, 0, 0)) && is_bg(px(img, w, w - 1, h - 1)));
    assert_true(is_bg(px(img, w, 479, 0)) && is_bg(px(img, w, 0, h - 1)));
    /* the cube's centre projects to the panel's centre (no label band): shaded grey-blue */
    const uint8_t *c = px(img, w, 240, 320);
    assert_false(is_bg(c));
    assert_true(c[2] > c[0] && c[2] > c[1]);
    /* three faces seen, each its own shade */
    uint8_t shades[8][3];
    int ns = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < 480; x++) {
            const uint8_t *p = px(img, w, x, y);
            int k = 0;
            if (is_bg(p)) continue;
            while (k < ns && !same(shades[k], p)) k++;
            if (k == ns && ns < 8) memcpy(shades[ns++], p, 3);
        }
    assert_int_equal(ns, 3);
    /* the fit: inside the margin (6 % of 480), touching it across, centred */
    int bx[4];
    assert_true(silhouette(img, w, h, 0, 480, bx));
    assert_true(bx[0] >= 27 && bx[1] >= 27 && bx[2] <= 480 - 28 && bx[3] <= 640 - 28);
    assert_true(bx[0] <= 30 && bx[2] >= 480 - 31);
    assert_true(abs(bx[0] + bx[2] - 479) <= 2 && abs(bx[1] + bx[3] - 639) <= 2);
    /* the bone is drawn over the cube (no depth test): the centre of panel 1 is bone-coloured */
    const uint8_t *bc = px(img, w, 480 + 240, 320);
    assert_int_equal(bc[0], QB_RENDER_BONE >> 16);
    assert_int_equal(bc[1], (QB_RENDER_BONE >> 8) & 0xff);
    assert_int_equal(bc[2], QB_RENDER_BONE & 0xff);
    free(img);
    assert_int_equal(entries(tmpdir), 1); /* no temporary file left */
    unlink(path);
}

/* A 1 x 3 x 1 box seen from the front: tall with +Y up; with +Z up the same numbers are a box
 * lying along the view, seen end-on as a square. Framing uses frame_points too. */
static void test_up_axis(void **state)
{
    (void)state;
    box_mesh b;
    make_box(&b, 0, 0, 0, 0.5f, 1.5f, 0.5f);
    qb_render_mesh m = box_render_mesh(&b);
    qb_render_panel pa = {1, &m, 0, NULL, "t = 0.50 s"};
    char path[512], err[512] = "";
    path_in(path, sizeof path, "up.png");
    for (int up = 1; up <= 2; up++) {
        qb_render_view view = {300, 300, 0, 0, up};
        assert_int_equal(qb_render_png(path, &pa, 1, &view, NULL, 0, err, sizeof err), 0);
        int w, h, bx[4];
        uint8_t *img = read_png(path, &w, &h);
        assert_non_null(img);
        assert_true(w == 300 && h == 300);
        /* the label: dark pixels in the top left corner, above the framed area */
        int dark = 0;
        for (int y = 0; y < 20; y++)
            for (int x = 0; x < 80; x++) dark += px(img, w, x, y)[0] == (QB_RENDER_TEXT >> 16);
        assert_true(dark > 20);
        /* the box alone: below the label band */
        for (int y = 0; y < 20; y++)
            for (int x = 0; x < w; x++) memcpy((uint8_t *)px(img, w, x, y), (uint8_t[]){BG_R, BG_G, BG_B}, 3);
        assert_true(silhouette(img, w, h, 0, w, bx));
        double aspect = (double)(bx[3] - bx[1] + 1) / (bx[2] - bx[0] + 1);
        if (up == 1) assert_true(fabs(aspect - 3) < 0.1);
        else assert_true(fabs(aspect - 1) < 0.05);
        free(img);
    }
    /* frame points far to the right: the box moves left of centre and shrinks */
    const float fp[6] = {0, 0, 0, 4, 0, 0};
    qb_render_view view = {300, 300, 0, 0, 1};
    pa.label = NULL;
    assert_int_equal(qb_render_png(path, &pa, 1, &view, fp, 2, err, sizeof err), 0);
    int w, h, bx[4];
    uint8_t *img = read_png(path, &w, &h);
    assert_non_null(img);
    assert_true(silhouette(img, w, h, 0, w, bx));
    assert_true(bx[0] <= 20 && bx[2] < 100);
    free(img);
    unlink(path);
}

/* the colour at the centre of a one-panel render */
static void centre_colour(const qb_render_mesh *m, size_t nm, const float *fp, size_t nfp, uint8_t out[3])
{
    qb_render_panel pa = {nm, m, 0, NULL, NULL};
    qb_render_view view = {200, 200, 0, 0, 1};
    char path[512], err[512] = "";
    path_in(path, sizeof path, "depth.png");
    assert_int_equal(qb_render_png(path, &pa, 1, &view, fp, nfp, err, sizeof err), 0);
    int w, h;
    uint8_t *img = read_png(path, &w, &h);
    assert_non_null(img);
    memcpy(out, px(img, w, 100, 100), 3);
    free(img);
    unlink(path);
}

/* A quad facing the eye in front of a tilted one: the front one's shade at the centre in
 * either drawing order, and with its winding reversed (two-sided). */
static void test_depth(void **state)
{
    (void)state;
    const float fx[4] = {-1, 1, 1, -1}, fy[4] = {-1, -1, 1, 1}, fz[4] = {1, 1, 1, 1};
    const float kx[4] = {-1, 1, 1, -1}, ky[4] = {-1, -1, 1, 1}, kz[4] = {-0.5f, -1.5f, -1.5f, -0.5f};
    const uint32_t ccw[6] = {0, 1, 2, 0, 2, 3}, cw[6] = {0, 2, 1, 0, 3, 2};
    const float fp[6] = {-1.2f, -1.2f, 0, 1.2f, 1.2f, 0};
    qb_render_mesh front = {4, fx, fy, fz, 2, ccw}, back = {4, kx, ky, kz, 2, ccw};
    uint8_t cf[3], cb[3], c[3];
    centre_colour(&front, 1, fp, 2, cf);
    centre_colour(&back, 1, fp, 2, cb);
    assert_false(is_bg(cf) || is_bg(cb) || same(cf, cb));
    qb_render_mesh both[2] = {back, front};
    centre_colour(both, 2, fp, 2, c);
    assert_true(same(c, cf));
    both[0] = front, both[1] = back;
    centre_colour(both, 2, fp, 2, c);
    assert_true(same(c, cf));
    front.tri = cw;
    centre_colour(&front, 1, fp, 2, c);
    assert_true(same(c, cf));
}

/* A missing directory, a directory as the output, bad arguments: -1, a message, nothing left,
 * an existing file untouched. */
static void test_errors(void **state)
{
    (void)state;
    box_mesh b;
    make_box(&b, 0, 0, 0, 1, 1, 1);
    qb_render_mesh m = box_render_mesh(&b);
    qb_render_panel pa = {1, &m, 0, NULL, NULL};
    char path[512], err[512];
    path_in(path, sizeof path, "missing/out.png");
    strcpy(err, "");
    assert_int_equal(qb_render_png(path, &pa, 1, NULL, NULL, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "missing/out.png"));
    assert_non_null(strstr(err, "No such file"));
    assert_int_equal(entries(tmpdir), 0);
    strcpy(err, "");
    assert_int_equal(qb_render_png(tmpdir, &pa, 1, NULL, NULL, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "directory"));
    assert_int_equal(entries(tmpdir), 0);

    /* an existing file survives a failed call; no temporary file is left */
    path_in(path, sizeof path, "keep.png");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("old", f);
    fclose(f);
    uint32_t bad_tri[3] = {0, 1, 8};
    qb_render_mesh bad = {8, b.x, b.y, b.z, 1, bad_tri};
    qb_render_panel pb = {1, &bad, 0, NULL, NULL};
    strcpy(err, "");
    assert_int_equal(qb_render_png(path, &pb, 1, NULL, NULL, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "triangle 0: vertex 8 out of range"));
    qb_render_mesh nulls = {8, b.x, NULL, b.z, 12, b.tri};
    pb.meshes = &nulls;
    assert_int_equal(qb_render_png(path, &pb, 1, NULL, NULL, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "NULL"));
    pb = (qb_render_panel){0, NULL, 2, NULL, NULL};
    assert_int_equal(qb_render_png(path, &pb, 1, NULL, NULL, 0, err, sizeof err), -1);
    assert_int_equal(qb_render_png(path, &pa, 0, NULL, NULL, 0, err, sizeof err), -1);
    assert_int_equal(qb_render_png(path, NULL, 1, NULL, NULL, 0, err, sizeof err), -1);
    assert_int_equal(qb_render_png(path, &pa, 1, NULL, NULL, 3, err, sizeof err), -1);
    const qb_render_view views[] = {{-1, 10, 0, 0, 1}, {10, 9000, 0, 0, 1}, {0, 0, NAN, 0, 1},
                                    {0, 0, 0, 91, 1}, {0, 0, 0, NAN, 1}, {0, 0, 0, 0, 3}};
    for (size_t i = 0; i < sizeof views / sizeof views[0]; i++) {
        strcpy(err, "");
        assert_int_equal(qb_render_png(path, &pa, 1, &views[i], NULL, 0, err, sizeof err), -1);
        assert_true(strlen(err) > 0);
    }
    qb_render_view wide = {8192, 8192, 0, 0, 1};
    qb_render_panel two[2] = {pa, pa};
    assert_int_equal(qb_render_png(path, two, 2, &wide, NULL, 0, err, sizeof err), -1);
    assert_non_null(strstr(err, "too large"));
    assert_int_equal(qb_render_png(path, &pa, 1, (qb_render_view[]){{0, 0, 0, 0, 3}}, NULL, 0, NULL, 0), -1);
    assert_int_equal(entries(tmpdir), 1);
    char buf[8] = "";
    f = fopen(path, "r");
    assert_non_null(f);
    assert_non_null(fgets(buf, sizeof buf, f));
    fclose(f);
    assert_string_equal(buf, "old");
    /* and a good call replaces it */
    assert_int_equal(qb_render_png(path, &pa, 1, NULL, NULL, 0, err, sizeof err), 0);
    int w, h;
    uint8_t *img = read_png(path, &w, &h);
    assert_non_null(img);
    assert_true(w == 480 && h == 640);
    free(img);
    assert_int_equal(entries(tmpdir), 1);
    unlink(path);
}

/* NaN and infinite vertices, bones and frame points; huge, tiny and degenerate triangles;
 * odd labels; tiny images: drawn, no crash, nothing outside the buffers (ASan). */
static void test_nonfinite(void **state)
{
    (void)state;
    const float inf = INFINITY;
    float x[7] = {0, 1, 0, NAN, inf, 0.5f, -inf}, y[7] = {0, 0, 1, 0, 0, NAN, 1};
    float z[7] = {0, 0, 0, 0, 0, 0, NAN};
    const uint32_t tri[15] = {0, 1, 2, 0, 1, 3, 4, 1, 2, 0, 5, 2, 6, 6, 6};
    qb_render_mesh m = {7, x, y, z, 5, tri};
    const float bones[18] = {0, 0, 0, NAN, 1, 0, inf, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0};
    const float fp[9] = {NAN, 0, 0, -inf, inf, 0, 0, 0, 2};
    char label[400];
    memset(label, 'W', sizeof label - 1);
    label[sizeof label - 1] = 0;
    label[3] = (char)0xe9, label[4] = '\n';
    qb_render_panel pa[2] = {{1, &m, 3, bones, label}, {1, &m, 3, bones, "\x7f\x80 t = 1.00 s"}};
    char path[512], err[512] = "";
    path_in(path, sizeof path, "nan.png");
    const qb_render_view views[] = {{0, 0, 37, -60, 2}, {1, 1, 0, 90, 1}, {3, 2, 0, -90, 1}, {7, 500, 1e30f, 0, 1}};
    for (size_t i = 0; i < sizeof views / sizeof views[0]; i++) {
        assert_int_equal(qb_render_png(path, pa, 2, &views[i], fp, 3, err, sizeof err), 0);
        int w, h;
        uint8_t *img = read_png(path, &w, &h);
        assert_non_null(img);
        free(img);
    }
    /* huge and tiny coordinates, and only degenerate triangles (all background) */
    float hx[6] = {-3e38f, 3e38f, 0, 0, 1e-30f, 0}, hy[6] = {-3e38f, -3e38f, 3e38f, 0, 0, 1e-30f};
    float hz[6] = {3e38f, -3e38f, 0, 0, 0, 0};
    const uint32_t htri[6] = {0, 1, 2, 3, 4, 5};
    qb_render_mesh hm = {6, hx, hy, hz, 2, htri};
    qb_render_panel hp = {1, &hm, 0, NULL, NULL};
    assert_int_equal(qb_render_png(path, &hp, 1, NULL, NULL, 0, err, sizeof err), 0);
    float dx[4] = {0, 1, 2, 5}, dy[4] = {0, 1, 2, 5}, dz[4] = {0, 1, 2, 5};
    const uint32_t dtri[9] = {0, 1, 2, 0, 0, 3, 3, 3, 3};
    qb_render_mesh dm = {4, dx, dy, dz, 3, dtri};
    qb_render_panel dp[2] = {{1, &dm, 0, NULL, NULL}, {0, NULL, 0, NULL, NULL}};
    const float one[3] = {1, 1, 1};
    for (int k = 0; k < 2; k++) { /* a line of triangles; then nothing but one frame point */
        assert_int_equal(qb_render_png(path, &dp[k], 1, NULL, k ? one : NULL, (size_t)k, err, sizeof err), 0);
        int w, h;
        uint8_t *img = read_png(path, &w, &h);
        assert_non_null(img);
        for (int i = 0; i < w * h; i++) assert_true(is_bg(img + 3 * i));
        free(img);
    }
    unlink(path);
}

/* ---- the demo: a two-bone tube bending at the joint, blended linearly ------------------------ */

enum { RINGS = 24, SIDES = 20, DEMO_V = RINGS * SIDES, DEMO_T = 2 * (RINGS - 1) * SIDES };

/* the tube (height 2 along +Y, radius 0.25) with the upper bone turned by a about Z at
 * (0, 1, 0); weights blend over [0.8, 1.2] */
static void bend(double a, float *x, float *y, float *z, float bones[12])
{
    double c = cos(a), s = sin(a);
    for (int r = 0; r < RINGS; r++)
        for (int k = 0; k < SIDES; k++) {
            double h = 2.0 * r / (RINGS - 1), ph = 2 * 3.14159265358979 * k / SIDES;
            double px = 0.25 * cos(ph), py = h, pz = 0.25 * sin(ph);
            double t = (h - 0.8) / 0.4, wgt = t < 0 ? 0 : t > 1 ? 1 : t * t * (3 - 2 * t);
            double qx = c * px - s * (py - 1), qy = s * px + c * (py - 1) + 1;
            x[r * SIDES + k] = (float)((1 - wgt) * px + wgt * qx);
            y[r * SIDES + k] = (float)((1 - wgt) * py + wgt * qy);
            z[r * SIDES + k] = (float)pz;
        }
    const float b[12] = {0, 0, 0, 0, 1, 0, 0, 1, 0, (float)-s, (float)(1 + c), 0};
    memcpy(bones, b, sizeof b);
}

static int demo(const char *out)
{
    static float x[4][DEMO_V], y[4][DEMO_V], z[4][DEMO_V], frame[11 * DEMO_V * 3], bones[4][12];
    static uint32_t tri[3 * DEMO_T];
    size_t n = 0;
    for (int r = 0; r + 1 < RINGS; r++)
        for (int k = 0; k < SIDES; k++) {
            uint32_t a = (uint32_t)(r * SIDES + k), b = (uint32_t)(r * SIDES + (k + 1) % SIDES);
            uint32_t q[6] = {a, b, b + SIDES, a, b + SIDES, a + SIDES};
            memcpy(tri + n, q, sizeof q), n += 6;
        }
    for (int i = 0; i <= 10; i++) { /* the whole clip, for the framing */
        float fx[DEMO_V], fy[DEMO_V], fz[DEMO_V], fb[12];
        bend(1.5707963 * i / 10, fx, fy, fz, fb);
        for (int v = 0; v < DEMO_V; v++)
            frame[3 * (i * DEMO_V + v)] = fx[v], frame[3 * (i * DEMO_V + v) + 1] = fy[v],
            frame[3 * (i * DEMO_V + v) + 2] = fz[v];
    }
    qb_render_mesh m[4];
    qb_render_panel p[4];
    char labels[4][32];
    for (int i = 0; i < 4; i++) {
        bend(1.5707963 * i / 3, x[i], y[i], z[i], bones[i]);
        m[i] = (qb_render_mesh){DEMO_V, x[i], y[i], z[i], DEMO_T, tri};
        snprintf(labels[i], sizeof labels[i], "t = %.2f s", i / 3.0);
        p[i] = (qb_render_panel){1, &m[i], 2, bones[i], labels[i]};
    }
    qb_render_view view = {0, 0, 30, 15, 1};
    char err[512];
    if (qb_render_png(out, p, 4, &view, frame, 11 * DEMO_V, err, sizeof err)) {
        fprintf(stderr, "render_test: %s\n", err);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--demo")) return demo(argv[2]);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cube), cmocka_unit_test(test_up_axis), cmocka_unit_test(test_depth),
        cmocka_unit_test(test_errors), cmocka_unit_test(test_nonfinite),
    };
    return cmocka_run_group_tests_name("render", tests, setup, teardown);
}
