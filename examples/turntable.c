/* turntable.c -- build a volume in memory (a few Gaussian blobs) and
 * render frames around the up axis (+z) to numbered PNGs, using only
 * umbra.h.
 *
 *   turntable OUTPUT_PREFIX [FRAMES [SIZE]]
 *
 * writes OUTPUT_PREFIX000.png, OUTPUT_PREFIX001.png, ... (default 36 frames
 * of 256x256). One renderer renders every frame, so what it caches for the
 * volume (the empty-space cells) is built once. */
#include <umbra.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* A float32 volume of n^3 voxels: the sum of a few Gaussian blobs. */
static umbra_volume *make_blobs(int n)
{
    static const double blobs[][5] = {   /* centre x, y, z (0..1), radius, weight */
        {0.50, 0.50, 0.50, 0.18, 1.0},
        {0.25, 0.30, 0.60, 0.10, 0.8},
        {0.72, 0.35, 0.35, 0.08, 0.9},
        {0.40, 0.75, 0.30, 0.12, 0.6},
    };
    const int64_t dims[3] = {n, n, n};
    umbra_volume *vol = umbra_volume_new(UMBRA_FLOAT32, dims);
    if (!vol) return NULL;
    float *v = vol->data;                /* x fastest, then y, then z */
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double x = (i + 0.5) / n, y = (j + 0.5) / n, z = (k + 0.5) / n, s = 0;
                for (size_t b = 0; b < sizeof blobs / sizeof blobs[0]; b++) {
                    double dx = x - blobs[b][0], dy = y - blobs[b][1], dz = z - blobs[b][2];
                    double r = blobs[b][3];
                    s += blobs[b][4] * exp(-(dx * dx + dy * dy + dz * dz) / (2 * r * r));
                }
                v[((int64_t)k * n + j) * n + i] = (float)s;
            }
    if (umbra_volume_stats(vol) != 0) {
        umbra_volume_free(vol);
        return NULL;
    }
    return vol;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s OUTPUT_PREFIX [FRAMES [SIZE]]\n", argv[0]);
        return 2;
    }
    int frames = argc > 2 ? atoi(argv[2]) : 36;
    int size = argc > 3 ? atoi(argv[3]) : 256;
    if (frames < 1 || frames > 1000) {
        fprintf(stderr, "turntable: FRAMES must be 1..1000\n");
        return 2;
    }

    /* Colour from dark red to pale yellow; nothing below 0.1, denser
     * towards the blobs' centres. Opacities are per unit length (one
     * voxel by default). */
    const umbra_tf_color_point color[] = {
        {0.0, 0.4, 0.05, 0.02}, {0.5, 0.9, 0.4, 0.1}, {1.0, 1.0, 0.95, 0.7},
    };
    const umbra_tf_opacity_point opacity[] = {
        {0.0, 0.0, 0.5, 0}, {0.1, 0.0, 0.5, 0}, {0.6, 0.08, 0.5, 0}, {1.0, 0.3, 0.5, 0},
    };

    umbra_volume *vol = make_blobs(96);
    umbra_tf *tf = vol ? umbra_tf_new(color, 3, opacity, 4) : NULL;
    umbra_renderer *renderer = tf ? umbra_renderer_new() : NULL;
    umbra_image *img = renderer ? umbra_image_new(size, size) : NULL;
    int status = img ? 0 : 1;

    umbra_render_options opt;
    umbra_render_options_default(&opt);
    opt.width = opt.height = size;
    opt.shadows = UMBRA_SHADOWS_HALFANGLE;
    opt.elevation = 15;
    for (int f = 0; f < frames && status == 0; f++) {
        opt.azimuth = 360.0 * f / frames;    /* about opt.up, +z by default */
        char path[4096];
        snprintf(path, sizeof path, "%s%03d.png", argv[1], f);
        const double background[3] = {0.02, 0.02, 0.03};
        if (umbra_render(renderer, vol, tf, &opt, img, NULL) != 0 ||
            umbra_image_write(img, path, background, 0) != 0)
            status = 1;
    }
    if (status) fprintf(stderr, "turntable: %s\n", umbra_error());
    else printf("turntable: %d frames %s000.png ... (umbra %s)\n", frames, argv[1], umbra_version());
    umbra_image_free(img);
    umbra_renderer_free(renderer);
    umbra_tf_free(tf);
    umbra_volume_free(vol);
    return status;
}
