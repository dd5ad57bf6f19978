/* render_file.c -- load a volume file and render it to a PNG with
 * half-angle shadows, using only umbra.h.
 *
 *   render_file INPUT OUTPUT.png [PRESET [SIZE]]
 *
 * INPUT is any format umbra reads (NRRD, NIfTI, VTI, DICOM folder, ...);
 * PRESET a transfer-function preset (umbra presets lists them; default
 * "gray") or a ParaView / 3D Slicer file; SIZE the image side (default 512). */
#include <umbra.h>

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s INPUT OUTPUT.png [PRESET [SIZE]]\n", argv[0]);
        return 2;
    }
    const char *preset = argc > 3 ? argv[3] : "gray";
    int size = argc > 4 ? atoi(argv[4]) : 512;

    umbra_volume *vol = NULL;
    umbra_tf *tf = NULL;
    umbra_renderer *renderer = NULL;
    umbra_image *img = NULL;
    int status = 1;

    /* NULL options: the reader chosen by the file name, statistics computed. */
    vol = umbra_volume_load(argv[1], NULL);
    if (!vol) goto fail;
    tf = umbra_tf_from_arg(preset, vol);    /* data-relative presets use vol's statistics */
    if (!tf) goto fail;

    umbra_render_options opt;
    umbra_render_options_default(&opt);
    opt.width = opt.height = size;
    opt.shadows = UMBRA_SHADOWS_HALFANGLE;
    opt.azimuth = 30;
    opt.elevation = 20;

    img = umbra_image_new(opt.width, opt.height);
    renderer = umbra_renderer_new();
    if (!img || !renderer) goto fail;
    umbra_stats stats;
    if (umbra_render(renderer, vol, tf, &opt, img, &stats) != 0) goto fail;

    const double black[3] = {0, 0, 0};
    if (umbra_image_write(img, argv[2], black, 0) != 0) goto fail;
    printf("%s: %lldx%lldx%lld %s, %dx%d in %.1f ms (umbra %s)\n", argv[2],
           (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2],
           umbra_type_name(vol->type), opt.width, opt.height, stats.ms_total, umbra_version());
    status = 0;
fail:
    if (status) fprintf(stderr, "render_file: %s\n", umbra_error());
    umbra_renderer_free(renderer);
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_volume_free(vol);
    return status;
}
