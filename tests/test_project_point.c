/* test_project_point.c -- umbra_project_index is where umbra_render draws
 * a point: a single bright voxel's MIP maximum lies in the pixel the
 * function names, for orthographic and perspective cameras, an oblique
 * view, a zoom and pan, and a rotated and flipped volume. */
#include "check.h"
#include "umbra.h"

#include <math.h>
#include <string.h>

enum { N = 24, W = 96, H = 80 };

static void one_case(const char *what, umbra_volume *v, const int at[3], void (*set)(umbra_render_options *))
{
    memset(v->data, 0, (size_t)N * N * N);
    umbra_volume_set(v, at[0], at[1], at[2], 250);
    umbra_volume_modified(v);
    umbra_volume_stats(v);
    umbra_tf_color_point c[2] = {{0, 1, 1, 1}, {255, 1, 1, 1}};
    umbra_tf_opacity_point o[2] = {{0, 0, 0.5, 0}, {255, 1, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 2, o, 2);
    umbra_render_options opt;
    umbra_render_options_default(&opt);
    opt.width = W;
    opt.height = H;
    opt.mode = UMBRA_MODE_MIP;
    opt.shadows = UMBRA_SHADOWS_NONE;
    set(&opt);
    umbra_image *img = umbra_image_new(W, H);
    umbra_renderer *r = umbra_renderer_new();
    CHECK(umbra_render(r, v, tf, &opt, img, NULL) == 0, "%s: render: %s", what, umbra_error());
    int bx = -1, by = -1;
    float best = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            if (img->rgba[4 * (y * W + x) + 3] > best) { best = img->rgba[4 * (y * W + x) + 3]; bx = x; by = y; }
    const double idx[3] = {at[0], at[1], at[2]};
    double xy[2] = {-1, -1};
    CHECK(umbra_project_index(v, &opt, idx, xy) == 0, "%s: project: %s", what, umbra_error());
    /* The brightest pixel is the one whose centre's ray passes nearest
     * the voxel: within a pixel of the projected point. */
    CHECK(best > 0 && fabs(xy[0] - (bx + 0.5)) <= 1.0 && fabs(xy[1] - (by + 0.5)) <= 1.0,
          "%s: projected to %.2f,%.2f, brightest pixel %d,%d", what, xy[0], xy[1], bx, by);
    umbra_renderer_free(r);
    umbra_image_free(img);
    umbra_tf_free(tf);
}

static void ortho(umbra_render_options *o) { (void)o; }
static void oblique(umbra_render_options *o) { o->azimuth = 37; o->elevation = -23; o->zoom = 1.7; o->pan[0] = 0.2; o->pan[1] = -0.1; }
static void persp(umbra_render_options *o) { o->perspective_fov = 40; o->azimuth = -20; o->elevation = 30; }

int main(void)
{
    const int64_t dims[3] = {N, N, N};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims);
    const int at[3] = {5, 17, 9}, at2[3] = {19, 3, 14};
    one_case("orthographic", v, at, ortho);
    one_case("oblique, zoomed, panned", v, at2, oblique);
    one_case("perspective", v, at, persp);
    v->spacing[2] = 1.5;
    const double D[3][3] = {{0, -1, 0}, {1, 0, 0}, {0, 0, -1}};   /* rotated and flipped */
    memcpy(v->directions, D, sizeof D);
    one_case("rotated, flipped, anisotropic", v, at2, oblique);
    umbra_render_options opt;
    umbra_render_options_default(&opt);
    opt.perspective_fov = 60;
    const double behind[3] = {-1e6, -1e6, -1e6};
    double xy[2];
    opt.azimuth = 45; opt.elevation = 35;
    CHECK(umbra_project_index(v, &opt, behind, xy) != 0 || isfinite(xy[0]), "a far point: finite or refused");
    opt.struct_size = 0;
    CHECK(umbra_project_index(v, &opt, behind, xy) != 0, "options not from the default are refused");
    umbra_volume_free(v);
    return check_finish("test_project_point");
}
