/* project_point.c -- where umbra_render draws a point of the volume
 * (umbra_project_index): the frame's camera run backwards, for overlays
 * such as the viewer's crop box. */
#include "base/error.h"
#include "render/core/camera.h"
#include "umbra.h"

#include <math.h>

int umbra_project_index(const umbra_volume *vol, const umbra_render_options *opt, const double index[3],
                        double xy[2])
{
    if (!vol || !opt || !index || !xy) return umbra_error_set("umbra_project_index: a NULL argument");
    if (opt->struct_size != sizeof *opt)
        return umbra_error_set("umbra_project_index: options not made by umbra_render_options_default");
    if (opt->width < 1 || opt->height < 1) return umbra_error_set("umbra_project_index: the image size must be positive");
    um_camera cam;
    if (um_camera_setup(&cam, opt, vol)) return -1;
    double rel[3];
    for (int a = 0; a < 3; a++) rel[a] = vol->origin[a] + index[a] * vol->spacing[a] - cam.eye[a];
    double u = v3_dot(rel, cam.right), v = v3_dot(rel, cam.up);
    if (cam.perspective) {
        const double z = v3_dot(rel, cam.forward);
        if (!(z > 0)) return umbra_error_set("umbra_project_index: the point is behind the eye");
        u /= z;
        v /= z;
    }
    xy[0] = (u / cam.half_w + 1.0) * 0.5 * cam.width;
    xy[1] = (1.0 - v / cam.half_h) * 0.5 * cam.height;
    return 0;
}
