/* cropbox.c -- the viewer's crop box geometry (cropbox.h). */
#include "cropbox.h"

#include <math.h>

void um_cropbox_full(const umbra_volume *vol, double box[6])
{
    for (int a = 0; a < 3; a++) {
        box[2 * a] = 0;
        box[2 * a + 1] = (double)(vol->dims[a] - 1);
    }
}

/* The centre of face f, and that centre moved one voxel along its axis. */
static void face_centre(const double box[6], int f, double d, double p[3])
{
    for (int a = 0; a < 3; a++) p[a] = 0.5 * (box[2 * a] + box[2 * a + 1]);
    p[f / 2] = box[f] + d;
}

int um_cropbox_project(const umbra_volume *vol, const umbra_render_options *opt, const double box[6],
                       double corner[8][2], double handle[6][2])
{
    for (int c = 0; c < 8 && corner; c++) {
        const double p[3] = {box[c & 1], box[2 + (c >> 1 & 1)], box[4 + (c >> 2 & 1)]};
        if (umbra_project_index(vol, opt, p, corner[c])) return -1;
    }
    for (int f = 0; f < 6 && handle; f++) {
        double p[3];
        face_centre(box, f, 0, p);
        if (umbra_project_index(vol, opt, p, handle[f])) return -1;
    }
    return 0;
}

int um_cropbox_pick(const umbra_volume *vol, const umbra_render_options *opt, const double box[6], double x,
                    double y, double radius)
{
    double h[6][2];
    if (um_cropbox_project(vol, opt, box, NULL, h)) return -1;
    int best = -1;
    double bd = radius * radius;
    for (int f = 0; f < 6; f++) {
        const double d = (h[f][0] - x) * (h[f][0] - x) + (h[f][1] - y) * (h[f][1] - y);
        if (d <= bd) { bd = d; best = f; }
    }
    return best;
}

void um_cropbox_drag(const umbra_volume *vol, const umbra_render_options *opt, double box[6], int f, double dx,
                     double dy)
{
    if (f < 0 || f > 5) return;
    double p0[3], p1[3], a[2], b[2];
    face_centre(box, f, 0, p0);
    face_centre(box, f, 1, p1);
    if (umbra_project_index(vol, opt, p0, a) || umbra_project_index(vol, opt, p1, b)) return;
    /* The axis's image direction per voxel: a motion along it moves the
     * face by (motion . dir) / |dir|^2 voxels. An axis seen nearly end-on
     * (a voxel under a tenth of a pixel) is not moved by the mouse. */
    const double ux = b[0] - a[0], uy = b[1] - a[1], len2 = ux * ux + uy * uy;
    if (len2 < 0.01) return;
    const int axis = f / 2;
    const double hi = (double)(vol->dims[axis] - 1);
    double x = box[f] + (dx * ux + dy * uy) / len2;
    if (f % 2 == 0) x = fmax(0.0, fmin(x, box[f + 1] - 1.0));
    else x = fmin(hi, fmax(x, box[f - 1] + 1.0));
    box[f] = x;
}
