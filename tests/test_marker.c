/* test_marker.c -- the orientation marker (render option orientation_marker,
 * src/render/marker.c): its letters and lines are where the camera's basis
 * projects the world's axes, only its corner of the image changes, an
 * image without the option is unchanged, and tiny images do not crash.
 * Option --write: PNGs of what it draws. */
#include "testutil.h"
#include "render/marker.h"

#include <stdio.h>

static int write_pngs;

static void save(const umbra_image *img, const char *name)
{
    const double bg[3] = {0.25, 0.25, 0.25};
    if (write_pngs && umbra_image_write(img, name, bg, 0)) fprintf(stderr, "%s\n", umbra_error());
}

static const um_marker_item *find(const um_marker_layout *ly, char c, int *index)
{
    for (int i = 0; i < ly->n; i++)
        if (ly->item[i].letter == c) {
            if (index) *index = i;
            return &ly->item[i];
        }
    return NULL;
}

/* The default view: from -y (anterior) looking +y, +z up, so right = +x:
 * L (+x) right of the centre, R left, S above, I below; P and A (along the
 * view) by the centre, A (towards the viewer) drawn last. */
static void test_layout(void)
{
    const double right[3] = {1, 0, 0}, up[3] = {0, 0, 1}, forward[3] = {0, 1, 0};
    um_marker_layout ly;
    um_orientation_marker_layout(400, 300, right, up, forward, 1, &ly);
    CHECK(ly.n == 6, "anatomical: %d ends, want 6", ly.n);
    const int side = ly.x1 - ly.x0;
    CHECK(side == 40 && ly.x0 == 0 && ly.y0 == 260 && ly.y1 == 300, "corner [%d,%d) x [%d,%d)", ly.x0, ly.x1, ly.y0,
          ly.y1);
    um_orientation_marker_layout(1000, 800, right, up, forward, 1, &ly);
    CHECK(ly.x1 == 96 && ly.y0 == 704, "12%% of 800: corner [%d,%d) x [%d,%d)", ly.x0, ly.x1, ly.y0, ly.y1);
    int ia = -1, ip = -1;
    const um_marker_item *L = find(&ly, 'L', NULL), *R = find(&ly, 'R', NULL), *S = find(&ly, 'S', NULL),
                         *I = find(&ly, 'I', NULL), *P = find(&ly, 'P', &ip), *A = find(&ly, 'A', &ia);
    CHECK(L && R && S && I && P && A, "letters L R S I P A");
    if (!(L && R && S && I && P && A)) return;
    const double tol = 1.5;
    CHECK(L->lx > ly.cx + 10 && fabs(L->ly - ly.cy) < tol, "L at %.1f,%.1f, centre %.1f,%.1f", L->lx, L->ly, ly.cx, ly.cy);
    CHECK(R->lx < ly.cx - 10 && fabs(R->ly - ly.cy) < tol, "R at %.1f,%.1f", R->lx, R->ly);
    CHECK(S->ly < ly.cy - 10 && fabs(S->lx - ly.cx) < tol, "S at %.1f,%.1f (above the centre)", S->lx, S->ly);
    CHECK(I->ly > ly.cy + 10 && fabs(I->lx - ly.cx) < tol, "I at %.1f,%.1f", I->lx, I->ly);
    CHECK(fabs(P->ex - ly.cx) < tol && fabs(P->ey - ly.cy) < tol, "P's line (along the view) is short");
    CHECK(ia > ip, "A (near) drawn after P (far): %d %d", ia, ip);
    for (int i = 0; i < ly.n; i++) {
        const double hw = 2.5 * ly.scale, hh = 3.5 * ly.scale;
        const um_marker_item *it = &ly.item[i];
        CHECK(it->lx - hw >= ly.x0 && it->lx + hw <= ly.x1 && it->ly - hh >= ly.y0 && it->ly + hh <= ly.y1,
              "letter %c at %.1f,%.1f leaves the corner", it->letter, it->lx, it->ly);
    }
    /* Not anatomical: x y z at the positive ends only. */
    um_orientation_marker_layout(1000, 800, right, up, forward, 0, &ly);
    CHECK(ly.n == 3 && find(&ly, 'x', NULL) && find(&ly, 'y', NULL) && find(&ly, 'z', NULL) && !find(&ly, 'R', NULL),
          "x y z only: %d ends", ly.n);
    const um_marker_item *x = find(&ly, 'x', NULL);
    CHECK(x && x->lx > ly.cx + 10, "x to the right");
    /* From +x looking -x (azimuth 90): right = +y, so P to the right. */
    const double right90[3] = {0, 1, 0}, fwd90[3] = {-1, 0, 0};
    um_orientation_marker_layout(1000, 800, right90, up, fwd90, 1, &ly);
    P = find(&ly, 'P', NULL);
    L = find(&ly, 'L', NULL);
    CHECK(P && P->lx > ly.cx + 10 && L && fabs(L->lx - ly.cx) < tol, "azimuth 90: P right, L by the centre");
}

/* Pixels of a letter's 5 x 7 box in the letter's colour. */
static int letter_pixels(const umbra_image *img, const um_marker_item *it, int scale)
{
    float lc[3];
    um_orientation_marker_colour(it->axis, 1, lc);
    int n = 0;
    for (int y = (int)floor(it->ly - 3.5 * scale); y < (int)ceil(it->ly + 3.5 * scale); y++)
        for (int x = (int)floor(it->lx - 2.5 * scale); x < (int)ceil(it->lx + 2.5 * scale); x++) {
            if (x < 0 || y < 0 || x >= img->width || y >= img->height) continue;
            const float *p = pixel(img, x, y);
            n += p[3] > 0.999f && fabsf(p[0] - lc[0]) < 1e-3f && fabsf(p[1] - lc[1]) < 1e-3f && fabsf(p[2] - lc[2]) < 1e-3f;
        }
    return n;
}

static void test_draw(void)
{
    const double right[3] = {1, 0, 0}, up[3] = {0, 0, 1}, forward[3] = {0, 1, 0};
    umbra_image *img = umbra_image_new(500, 400);
    memset(img->rgba, 0, sizeof(float) * 4 * 500 * 400);
    um_draw_orientation_marker(img, right, up, forward, 1);
    save(img, "marker_blank.png");
    um_marker_layout ly;
    um_orientation_marker_layout(500, 400, right, up, forward, 1, &ly);
    int outside = 0, red_right = 0, blue_up = 0, red_left = 0;
    for (int y = 0; y < 400; y++)
        for (int x = 0; x < 500; x++) {
            const float *p = pixel(img, x, y);
            const int in = x >= ly.x0 && x < ly.x1 && y >= ly.y0 && y < ly.y1;
            if (!in) { outside += p[0] != 0 || p[1] != 0 || p[2] != 0 || p[3] != 0; continue; }
            const int red = p[0] > 0.5f && p[1] < 0.3f && p[2] < 0.3f, blue = p[2] > 0.5f && p[0] < 0.4f;
            /* the +x arm: right of the centre on its row; the +z arm above it */
            if (fabs(y + 0.5 - ly.cy) < 1.5 && x + 0.5 > ly.cx + 3 && x + 0.5 < ly.item[0].ex + 40) red_right += red;
            if (fabs(y + 0.5 - ly.cy) < 1.5 && x + 0.5 < ly.cx - 3) red_left += red && p[0] > 0.85f;
            if (fabs(x + 0.5 - ly.cx) < 1.5 && y + 0.5 < ly.cy - 3) blue_up += blue;
        }
    CHECK(outside == 0, "%d pixels changed outside the corner", outside);
    CHECK(red_right >= 8, "the +x arm (red) right of the centre: %d pixels", red_right);
    CHECK(red_left == 0, "the -x arm is fainter than the +x arm: %d full-red pixels", red_left);
    CHECK(blue_up >= 8, "the +z arm (blue) above the centre: %d pixels", blue_up);
    /* Each letter's box holds its glyph (S: 15 cells; L: 11; R, I, A more
     * or as many) in the letter's colour. */
    const char *letters = "LRSIA";
    for (const char *c = letters; *c; c++) {
        const um_marker_item *it = find(&ly, *c, NULL);
        int n = it ? letter_pixels(img, it, ly.scale) : 0;
        CHECK(n >= 10 * ly.scale * ly.scale, "letter %c: %d pixels of its colour in its box", *c, n);
    }
    umbra_image_free(img);
}

static void test_render_hook(void)
{
    umbra_volume *v = make_volume(64, 64, 64, blobs);
    umbra_tf *tf = ramp_tf(20, 80, 0.4, 0.9, 0.8, 0.7);
    const umbra_shadows methods[2] = {UMBRA_SHADOWS_HALFANGLE, UMBRA_SHADOWS_RAYMARCH};
    for (int m = 0; m < 2; m++) {
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = 360;
        o.height = 300;
        o.shadows = methods[m];
        umbra_image *plain = render(v, tf, &o, NULL), *again = render(v, tf, &o, NULL);
        o.orientation_marker = 1;
        umbra_image *marked = render(v, tf, &o, NULL);
        save(marked, m == 0 ? "marker_halfangle.png" : "marker_raymarch.png");
        CHECK(images_identical(plain, again), "without the option the image is unchanged");
        um_marker_layout ly;
        const double right[3] = {1, 0, 0}, up[3] = {0, 0, 1}, forward[3] = {0, 1, 0};
        um_orientation_marker_layout(o.width, o.height, right, up, forward, 0, &ly);
        int outside = 0, inside = 0;
        for (int y = 0; y < o.height; y++)
            for (int x = 0; x < o.width; x++) {
                const int in = x >= ly.x0 && x < ly.x1 && y >= ly.y0 && y < ly.y1;
                const int diff = memcmp(pixel(plain, x, y), pixel(marked, x, y), 4 * sizeof(float)) != 0;
                *(in ? &inside : &outside) += diff;
            }
        CHECK(outside == 0 && inside > 100, "%s: %d pixels changed outside the corner, %d inside",
              umbra_shadows_name(o.shadows), outside, inside);
        /* The default view has right = +x and up = +z: x's letter right of
         * the centre, z's above it. */
        const um_marker_item *x = find(&ly, 'x', NULL), *z = find(&ly, 'z', NULL);
        CHECK(x && letter_pixels(marked, x, ly.scale) >= 6 * ly.scale * ly.scale, "x drawn right of the centre");
        CHECK(z && z->ly < ly.cy - 10 && letter_pixels(marked, z, ly.scale) >= 6 * ly.scale * ly.scale,
              "z drawn above the centre");
        umbra_image_free(plain);
        umbra_image_free(again);
        umbra_image_free(marked);
    }
    /* Tiny images: the marker is clipped, nothing crashes. */
    const int sizes[][2] = {{1, 1}, {2, 3}, {7, 5}, {39, 39}, {40, 40}, {41, 12}, {12, 41}, {300, 20}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = sizes[i][0];
        o.height = sizes[i][1];
        o.orientation_marker = 1;
        umbra_image *img = render(v, tf, &o, NULL);
        int bad = 0;
        for (size_t k = 0; k < (size_t)o.width * o.height * 4; k++) bad += !(img->rgba[k] >= 0 && img->rgba[k] <= 1);
        CHECK(bad == 0, "%dx%d: %d values outside [0, 1]", o.width, o.height, bad);
        umbra_image_free(img);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

int main(int argc, char **argv)
{
    write_pngs = argc > 1 && strcmp(argv[1], "--write") == 0;
    test_layout();
    test_draw();
    test_render_hook();
    return check_finish("test_marker");
}
