/* test_viewer_units.c -- the viewer's arithmetic without a window: the
 * shortest round-trip numbers of its printed command (command.c) and the
 * TF strip's range and point insertion (strip.c), the crop box's handles
 * and dragging (cropbox.c), the 2D-TF panel's histogram, picking,
 * dragging, file and editing (adding, deleting, changing widgets;
 * tf2d_panel.c). */
#include "check.h"
#include "command.h"
#include "cropbox.h"
#include "strip.h"
#include "tf2d_panel.h"

#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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

/* A step along x: |grad| 0 in the flat parts, 0.5 per world unit
 * (spacing 1, central differences) on the two voxels beside the step. */
static void test_tf2d_panel(void)
{
    int64_t dims[3] = {16, 8, 8};
    umbra_volume *vol = umbra_volume_new(UMBRA_FLOAT32, dims);
    for (int k = 0; k < 8; k++)
        for (int j = 0; j < 8; j++)
            for (int i = 0; i < 16; i++) umbra_volume_set(vol, i, j, k, i >= 8 ? 1.0 : 0.0);
    umbra_volume_stats(vol);
    static um_tf2d_hist h;
    um_viewer_tf2d_hist(vol, &h);
    double total = 0, top_right = h.c[UM_TF2D_HIST_G - 1][UM_TF2D_HIST_V / 2 - 1];
    for (int r = 1; r < UM_TF2D_HIST_G - 1; r++)
        for (int b = 0; b < UM_TF2D_HIST_V; b++) total += h.c[r][b];
    CHECK(fabs(h.gmax - 0.5) < 1e-12 && h.vlo == 0 && h.vhi == 1, "histogram range: |grad| to %g, values %g..%g",
          h.gmax, h.vlo, h.vhi);
    CHECK(total == 0 && h.c[0][0] == 1.f && h.c[0][UM_TF2D_HIST_V - 1] > 0.f && top_right == 0.f,
          "the flat parts at |grad| 0, the step's voxels at the top: %g %g", total, top_right);
    CHECK(h.c[UM_TF2D_HIST_G - 1][0] > 0.f && h.c[UM_TF2D_HIST_G - 1][UM_TF2D_HIST_V - 1] > 0.f,
          "the voxels beside the step at |grad| 0.5");
    umbra_volume_free(vol);

    umbra_tf2d_widget w[2];
    memset(w, 0, sizeof w);
    w[0].type = UMBRA_TF2D_RECT;
    w[0].value[0] = 10; w[0].value[1] = 20; w[0].gradient[0] = 1; w[0].gradient[1] = INFINITY;
    w[0].opacity = 0.5; w[0].color[0] = 1;
    w[1].type = UMBRA_TF2D_TRIANGLE;
    w[1].value[0] = w[1].value[1] = 50; w[1].width = 10; w[1].gradient[1] = 4;
    w[1].opacity = 1; w[1].color[2] = 1;
    umbra_tf2d *t = umbra_tf2d_new(w, 2);
    um_tf2d_handle hd;
    CHECK(um_viewer_tf2d_pick(t, 5, 20.2, 5.1, 0.5, 0.2, &hd) == 0 && hd == UM_TF2D_C11, "the unbounded top corner at gmax");
    CHECK(um_viewer_tf2d_pick(t, 5, 15, 3, 0.5, 0.2, &hd) == 0 && hd == UM_TF2D_MOVE, "inside the rectangle");
    CHECK(um_viewer_tf2d_pick(t, 5, 50, 0, 0.5, 0.2, &hd) == 1 && hd == UM_TF2D_APEX, "the triangle's apex");
    CHECK(um_viewer_tf2d_pick(t, 5, 55, 4, 0.5, 0.2, &hd) == 1 && hd == UM_TF2D_TOP, "the triangle's top right");
    CHECK(um_viewer_tf2d_pick(t, 5, 30, 3, 0.5, 0.2, &hd) == -1, "nothing between them");
    umbra_tf2d_widget d = w[0];
    um_viewer_tf2d_drag(&d, UM_TF2D_C11, 2, -2, 5);
    CHECK(d.value[1] == 22 && d.gradient[1] == 3, "the top corner down: bounded at 3 (%g)", d.gradient[1]);
    um_viewer_tf2d_drag(&d, UM_TF2D_C11, 0, 3, 5);
    CHECK(d.gradient[1] == INFINITY, "dragged to the top: unbounded again (%g)", d.gradient[1]);
    d = w[0];
    um_viewer_tf2d_drag(&d, UM_TF2D_C00, 15, -3, 5);
    CHECK(d.value[0] == 20 && d.gradient[0] == 0, "ranges stay ordered, gradients non-negative: %g %g", d.value[0],
          d.gradient[0]);
    d = w[0];
    um_viewer_tf2d_drag(&d, UM_TF2D_MOVE, -5, 1, 5);
    CHECK(d.value[0] == 5 && d.value[1] == 15 && d.gradient[0] == 2 && d.gradient[1] == INFINITY, "moved");
    d = w[1];
    um_viewer_tf2d_drag(&d, UM_TF2D_TOP, 1, 1, 5);
    CHECK(d.width == 12 && d.gradient[1] == 5, "the triangle's top: width %g at %g", d.width, d.gradient[1]);
    /* The file reads back as the same widgets. */
    char path[] = "/tmp/umbra_tf2d_panel_XXXXXX";
    int fd = mkstemp(path);
    if (fd >= 0) close(fd);
    remove(path);
    CHECK(um_viewer_write_tf2d_json(t, path, 0) == 0, "write %s: %s", path, umbra_error());
    CHECK(um_viewer_write_tf2d_json(t, path, 0) != 0 && strstr(umbra_error(), "exists"), "never over an existing file");
    umbra_tf2d *back = umbra_tf2d_load(path);
    CHECK(back && back->n == 2 && !memcmp(back->w, t->w, sizeof w), "the file reads back exactly: %s",
          back ? "" : umbra_error());
    umbra_tf2d_free(back);
    /* replace: the file holds the newest 2D TF, and no temporary is left. */
    umbra_tf2d *one = um_viewer_tf2d_edit(t, 0, NULL);
    CHECK(one && um_viewer_write_tf2d_json(one, path, 1) == 0, "replace %s: %s", path, umbra_error());
    back = umbra_tf2d_load(path);
    CHECK(back && back->n == 1 && !memcmp(back->w, &w[1], sizeof w[1]), "the replaced file reads back exactly");
    umbra_tf2d_free(back);
    umbra_tf2d_free(one);
    char tmpglob[64];
    snprintf(tmpglob, sizeof tmpglob, "%s.tmp-", path);
    int left = 0;
    DIR *dir = opendir("/tmp");
    for (struct dirent *e; dir && (e = readdir(dir));) left += !strncmp(e->d_name, tmpglob + 5, strlen(tmpglob) - 5);
    if (dir) closedir(dir);
    CHECK(left == 0, "no temporary file left beside %s (%d)", path, left);
    remove(path);
    umbra_tf2d_free(t);
}

/* Adding, deleting and changing widgets (tf2d_panel.c): each edit a new
 * 2D TF that umbra_tf2d_new accepts, found again by picking. */
static void test_tf2d_edit(void)
{
    const double vlo = 0, vhi = 80, gmax = 8, tv = 0.5, tg = 0.1;
    umbra_tf2d_widget r = um_viewer_tf2d_default(UMBRA_TF2D_RECT, 40, 4, vlo, vhi, gmax, 0);
    CHECK(r.value[0] == 35 && r.value[1] == 45 && r.gradient[0] == 3 && r.gradient[1] == 5 && r.opacity == 0.5,
          "the default rectangle: [%g, %g] x [%g, %g], opacity %g", r.value[0], r.value[1], r.gradient[0],
          r.gradient[1], r.opacity);
    umbra_tf2d_widget low = um_viewer_tf2d_default(UMBRA_TF2D_RECT, 10, 0.2, vlo, vhi, gmax, 1);
    CHECK(low.gradient[0] == 0 && low.gradient[1] == 2, "near |grad| 0 it starts at 0: [%g, %g]", low.gradient[0],
          low.gradient[1]);
    umbra_tf2d_widget tri = um_viewer_tf2d_default(UMBRA_TF2D_TRIANGLE, 60, 1, vlo, vhi, gmax, 2);
    CHECK(tri.value[0] == 60 && tri.width == 10 && tri.gradient[0] == 0 && tri.gradient[1] == 2,
          "the default triangle: apex %g, width %g, top %g", tri.value[0], tri.width, tri.gradient[1]);
    double c0[3], c1[3];
    um_viewer_tf2d_palette(0, c0);
    um_viewer_tf2d_palette(1, c1);
    CHECK(!memcmp(r.color, c0, sizeof c0) && !memcmp(low.color, c1, sizeof c1) && memcmp(c0, c1, sizeof c0),
          "added widgets take the palette's colours in turn");
    CHECK(um_viewer_tf2d_palette_next(c0) == 1 && um_viewer_tf2d_palette_next((double[3]){0.123, 0, 0}) == 0,
          "f: the palette's next colour, the first after another colour");
    um_viewer_tf2d_palette(UM_TF2D_PALETTE - 1, c1);
    CHECK(um_viewer_tf2d_palette_next(c1) == 0, "the palette cycles");

    /* Add: from nothing, then appended; each found where it was put. */
    umbra_tf2d *t1 = um_viewer_tf2d_edit(NULL, 0, &r);
    umbra_tf2d *t2 = t1 ? um_viewer_tf2d_edit(t1, t1->n, &tri) : NULL;
    umbra_tf2d *t3 = t2 ? um_viewer_tf2d_edit(t2, t2->n, &low) : NULL;
    CHECK(t1 && t2 && t3 && t1->n == 1 && t2->n == 2 && t3->n == 3, "added: %s", umbra_error());
    if (!t3) { umbra_tf2d_free(t1); umbra_tf2d_free(t2); return; }
    um_tf2d_handle hd;
    CHECK(!memcmp(&t3->w[0], &r, sizeof r) && !memcmp(&t3->w[1], &tri, sizeof tri) && !memcmp(&t3->w[2], &low, sizeof low),
          "appending keeps the widgets before, in order");
    CHECK(um_viewer_tf2d_pick(t3, gmax, 40, 4, tv, tg, &hd) == 0 && hd == UM_TF2D_MOVE, "the rectangle at its centre");
    CHECK(um_viewer_tf2d_pick(t3, gmax, 60, 1.5, tv, tg, &hd) == 1 && hd == UM_TF2D_MOVE, "the triangle inside");
    CHECK(um_viewer_tf2d_pick(t3, gmax, 60, 0, tv, tg, &hd) == 1 && hd == UM_TF2D_APEX, "the triangle's apex");
    CHECK(um_viewer_tf2d_pick(t3, gmax, 10, 1, tv, tg, &hd) == 2 && hd == UM_TF2D_MOVE, "the third at its centre");
    CHECK(um_viewer_tf2d_pick(t3, gmax, 60, 1.9, tv, tg, &hd) == 1, "inside the triangle's top");
    CHECK(um_viewer_tf2d_pick(t3, gmax, 52, 1.9, tv, tg, &hd) == -1, "beside the triangle's slope: nothing");
    CHECK(um_viewer_tf2d_pick(t3, gmax, 40, 6, tv, tg, &hd) == -1, "above the rectangle: nothing");
    /* Overlapping: the one added last (drawn on top) is picked. */
    umbra_tf2d_widget over = um_viewer_tf2d_default(UMBRA_TF2D_RECT, 42, 4, vlo, vhi, gmax, 3);
    umbra_tf2d *t4 = um_viewer_tf2d_edit(t3, t3->n, &over);
    CHECK(t4 && um_viewer_tf2d_pick(t4, gmax, 41, 4, tv, tg, &hd) == 3, "overlapping: the last added");
    umbra_tf2d_free(t4);

    /* Delete: the others stay, in order; picking finds them at their new indices. */
    umbra_tf2d *d = um_viewer_tf2d_edit(t3, 1, NULL);
    CHECK(d && d->n == 2 && !memcmp(&d->w[0], &r, sizeof r) && !memcmp(&d->w[1], &low, sizeof low),
          "deleting the second keeps the first and the third");
    CHECK(d && um_viewer_tf2d_pick(d, gmax, 60, 1.5, tv, tg, &hd) == -1, "the deleted triangle is not found");
    CHECK(d && um_viewer_tf2d_pick(d, gmax, 10, 1, tv, tg, &hd) == 1, "the third is now the second");
    CHECK(t3->n == 3 && !memcmp(&t3->w[1], &tri, sizeof tri), "the 2D TF edited stays as it was");
    umbra_tf2d *last = um_viewer_tf2d_edit(t1, 0, NULL);
    CHECK(!last && strstr(umbra_error(), "one widget at least"), "the last widget is not deleted: %s", umbra_error());
    umbra_tf2d_free(last);
    CHECK(!um_viewer_tf2d_edit(t3, 3, NULL) && !um_viewer_tf2d_edit(t3, -1, &r) && !um_viewer_tf2d_edit(t3, 4, &r),
          "no widget out of range");

    /* Change: the opacity on a 0.05 grid within [0,1], the colour. */
    CHECK(um_viewer_tf2d_opacity_step(0.5, 1) == 0.55 && um_viewer_tf2d_opacity_step(0.5, -1) == 0.45,
          "opacity steps: %g %g", um_viewer_tf2d_opacity_step(0.5, 1), um_viewer_tf2d_opacity_step(0.5, -1));
    CHECK(um_viewer_tf2d_opacity_step(1, 1) == 1 && um_viewer_tf2d_opacity_step(0.02, -1) == 0 &&
          um_viewer_tf2d_opacity_step(0, -1) == 0 && um_viewer_tf2d_opacity_step(0.97, 1) == 1,
          "opacity stays in [0,1]");
    umbra_tf2d_widget w = t3->w[2];
    w.opacity = um_viewer_tf2d_opacity_step(w.opacity, 1);
    um_viewer_tf2d_palette(um_viewer_tf2d_palette_next(w.color), w.color);
    umbra_tf2d *ch = um_viewer_tf2d_edit(t3, 2, &w);
    CHECK(ch && ch->n == 3 && ch->w[2].opacity == 0.55 && !memcmp(&ch->w[0], &r, sizeof r), "widget 3 changed alone");
    w.opacity = 1.5;
    CHECK(!um_viewer_tf2d_edit(t3, 2, &w), "a bad widget is refused (umbra_tf2d_new's check)");
    umbra_tf2d_free(ch);
    umbra_tf2d_free(d);
    umbra_tf2d_free(t1);
    umbra_tf2d_free(t2);
    umbra_tf2d_free(t3);
}

int main(void)
{
    test_shortest();
    test_strip();
    test_cropbox();
    test_tf2d_panel();
    test_tf2d_edit();
    return check_finish("test_viewer_units");
}
