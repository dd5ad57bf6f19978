/* test_viewer_units.c -- the viewer's arithmetic without a window: the
 * shortest round-trip numbers of its printed command (command.c) and the
 * TF strip's range and point insertion (strip.c), the crop box's handles
 * and dragging (cropbox.c). */
#include "check.h"
#include "command.h"
#include "cropbox.h"
#include "strip.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double eval_a(const umbra_tf *tf, double s)
{
    double rgb[3], a;
    umbra_tf_eval(tf, s, rgb, &a);
    return a;
}

static void test_shortest(void)
{
    char b[UM_SHORTEST_LEN];
    CHECK(!strcmp(um_viewer_shortest(b, 0.2), "0.2"), "0.2 printed as %s", b);
    CHECK(!strcmp(um_viewer_shortest(b, 0.1 + 0.2), "0.30000000000000004"), "0.1+0.2 printed as %s", b);
    CHECK(!strcmp(um_viewer_shortest(b, 32), "32"), "32 printed as %s", b);
    CHECK(!strcmp(um_viewer_shortest(b, -1e-300), "-1e-300"), "-1e-300 printed as %s", b);
    /* Every value comes back exactly. */
    srand(7);
    for (int i = 0; i < 20000; i++) {
        double x = ((double)rand() / RAND_MAX - 0.5) * pow(10, rand() % 40 - 20);
        if (i % 3 == 0) x = (double)(rand() % 100000) / 1000.0;     /* values people type */
        um_viewer_shortest(b, x);
        if (strtod(b, NULL) != x) {
            CHECK(0, "%.17g printed as %s", x, b);
            break;
        }
    }
    /* The printed command: the options as typed. */
    um_viewer_args va;
    memset(&va, 0, sizeof va);
    va.input = "v.nrrd";
    umbra_load_options_default(&va.load);
    umbra_render_options_default(&va.ro);
    va.ro.azimuth = 30.1;
    va.ro.elevation = 0.2;
    char *cmd = um_viewer_render_command(&va, &va.ro, "gray", "out.png");
    CHECK(cmd && strstr(cmd, " --view 30.1,0.2 ") && strstr(cmd, " --ambient 0.2 ") && !strstr(cmd, "0000000"),
          "the command: %s", cmd ? cmd : "(null)");
    free(cmd);
}

static void test_strip(void)
{
    umbra_tf_color_point c[2] = {{-1000, 0, 0, 0}, {3000, 1, 1, 1}};
    umbra_tf_opacity_point o[4] = {{-1000, 0, 0.5, 0}, {100, 0, 0.5, 0}, {200, 0.8, 0.5, 0}, {3000, 0.8, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 2, o, 4);
    double lo, hi;
    um_viewer_strip_range(0, 255, tf, &lo, &hi);
    CHECK(lo == -1000 && hi == 3000, "points outside the data: strip %g..%g, want -1000..3000", lo, hi);
    umbra_tf_free(tf);
    tf = umbra_tf_new(c, 2, o + 1, 2);
    um_viewer_strip_range(0, 255, tf, &lo, &hi);
    CHECK(lo == 0 && hi == 255, "points inside the data: strip %g..%g, want 0..255", lo, hi);
    um_viewer_strip_range(5, 5, NULL, &lo, &hi);
    CHECK(lo == 4.5 && hi == 5.5, "a single value: strip %g..%g", lo, hi);
    umbra_tf_free(tf);

    /* A ramp over the data's range [0, 11], as gray makes it: a click at
     * either end of the strip adds a point there; the opacity there must
     * be the clicked one from both sides (no twin point, no jump). */
    umbra_tf_opacity_point ramp[2] = {{0, 0, 0.5, 0}, {11, 1, 0.5, 0}}, out[3];
    double ends[2] = {11, 0};
    for (int e = 0; e < 2; e++) {
        int at = -1, n = um_viewer_strip_insert(ramp, 2, ends[e], 0.3, 1e-3, out, &at);
        umbra_tf *t = umbra_tf_new(c, 2, out, n);
        double s = ends[e], inward = e == 0 ? s - 1e-6 : s + 1e-6;
        CHECK(fabs(eval_a(t, s) - 0.3) < 1e-9 && fabs(eval_a(t, inward) - 0.3) < 1e-5,
              "a point added at %g: opacity %g there, %g just inside (want 0.3 both)", s, eval_a(t, s), eval_a(t, inward));
        CHECK(n == 2 && at == (e == 0 ? 1 : 0), "a point at %g changes the one there: %d points, at %d", s, n, at);
        umbra_tf_free(t);
    }
    /* In between: a new point, in order, keeping its segment's shape. */
    umbra_tf_opacity_point bent[2] = {{0, 0, 0.3, 0.5}, {11, 1, 0.5, 0}};
    int at = -1, n = um_viewer_strip_insert(bent, 2, 4, 0.7, 1e-3, out, &at);
    CHECK(n == 3 && at == 1 && out[0].x == 0 && out[1].x == 4 && out[2].x == 11 && out[1].a == 0.7,
          "a point in between: %d points, at %d", n, at);
    CHECK(out[1].midpoint == 0.3 && out[1].sharpness == 0.5, "the new point keeps its segment's midpoint %g, sharpness %g",
          out[1].midpoint, out[1].sharpness);
}

static void test_cropbox(void)
{
    const int64_t dims[3] = {20, 30, 40};
    umbra_volume *vol = umbra_volume_new(UMBRA_UINT8, dims);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 200;
    double box[6], c[8][2], h[6][2];
    um_cropbox_full(vol, box);
    CHECK(box[0] == 0 && box[1] == 19 && box[3] == 29 && box[5] == 39, "the full box");
    CHECK(um_cropbox_project(vol, &o, box, c, h) == 0, "project: %s", umbra_error());
    /* Seen from -y with z up: +x runs right, +z up; the x-high face's
     * handle is right of the x-low one's. */
    CHECK(c[1][0] > c[0][0] + 10 && c[4][1] < c[0][1] - 10 && h[1][0] > h[0][0], "corners: x right, z up");
    CHECK(um_cropbox_pick(vol, &o, box, h[1][0] + 2, h[1][1] - 2, 6) == 1, "the x-high handle is picked");
    CHECK(um_cropbox_pick(vol, &o, box, 5, 5, 6) == -1, "nothing picked far from the handles");
    /* Drag the x-high face left by 5 voxels' worth of pixels. */
    const double px = c[1][0] - c[0][0], per = px / 19.0;
    um_cropbox_drag(vol, &o, box, 1, -5 * per, 0);
    CHECK(fabs(box[1] - 14) < 1e-9, "x1 moved by the drag to %g, want 14", box[1]);
    um_cropbox_drag(vol, &o, box, 1, 0, 40);       /* across the axis: no motion */
    CHECK(fabs(box[1] - 14) < 1e-9, "a drag across the axis moved x1 to %g", box[1]);
    um_cropbox_drag(vol, &o, box, 1, -1000, 0);
    CHECK(box[1] == 1, "x1 stops a voxel above x0: %g", box[1]);
    um_cropbox_drag(vol, &o, box, 0, -1000, 0);
    CHECK(box[0] == 0, "x0 stops at the volume: %g", box[0]);
    um_cropbox_drag(vol, &o, box, 5, 0, -1e4);
    CHECK(box[5] == 39, "z1 stops at the volume: %g", box[5]);
    /* The printed command keeps the box. */
    um_viewer_args va;
    memset(&va, 0, sizeof va);
    va.input = "v.nrrd";
    umbra_load_options_default(&va.load);
    o.have_crop = o.crop_index = 1;
    memcpy(o.crop, box, sizeof box);
    char *cmd = um_viewer_render_command(&va, &o, "gray", "out.png");
    CHECK(cmd && strstr(cmd, " --crop-index 0,1,0,29,0,39 "), "the command keeps the crop: %s", cmd ? cmd : "(null)");
    free(cmd);
    umbra_volume_free(vol);
}

int main(void)
{
    test_shortest();
    test_strip();
    test_cropbox();
    return check_finish("test_viewer_units");
}
