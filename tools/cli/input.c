/* input.c -- loading the INPUT of a command, checking its output (input.h). */
#include "input.h"
#include "fail.h"
#include "base/atomic.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

umbra_volume *um_cli_load_input(const um_cli *c)
{
    umbra_volume *vol = umbra_volume_load(c->input, &c->load);
    if (!vol) um_cli_fail("%s", umbra_error());
    return vol;
}

/* The same grid within the library's tolerance (render.c), told here
 * with both files' names. */
static int same_grid(const um_cli *c, const umbra_volume *vol, const umbra_volume *lab)
{
    const char *why = NULL;
    char what[160];
    const double smin = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    if (lab->dims[0] != vol->dims[0] || lab->dims[1] != vol->dims[1] || lab->dims[2] != vol->dims[2]) {
        snprintf(what, sizeof what, "%lld x %lld x %lld voxels against %lld x %lld x %lld", (long long)lab->dims[0],
                 (long long)lab->dims[1], (long long)lab->dims[2], (long long)vol->dims[0], (long long)vol->dims[1],
                 (long long)vol->dims[2]);
        why = what;
    }
    for (int a = 0; a < 3 && !why; a++) {
        if (!(fabs(lab->spacing[a] - vol->spacing[a]) <= 1e-4 * vol->spacing[a])) {
            snprintf(what, sizeof what, "spacing %g against %g along axis %d", lab->spacing[a], vol->spacing[a], a);
            why = what;
        } else if (!(fabs(lab->origin[a] - vol->origin[a]) <= 1e-2 * smin)) {
            snprintf(what, sizeof what, "origin (%g, %g, %g) against (%g, %g, %g)", lab->origin[0], lab->origin[1],
                     lab->origin[2], vol->origin[0], vol->origin[1], vol->origin[2]);
            why = what;
        }
        for (int b = 0; b < 3 && !why; b++)
            if (!(fabs(lab->directions[a][b] - vol->directions[a][b]) <= 1e-4)) why = "other axis directions";
    }
    if (!why) return 0;
    return um_cli_fail("the label map '%s' is not on the grid of '%s' (%s): a segmentation must share its "
                       "volume's dims and placement", c->labels, c->input, why);
}

/* A label map's own table: the formats that carry one (a NIfTI's XML
 * extension, a .seg.nrrd's segment fields); NULL otherwise or without. */
static umbra_labels *own_table(const char *path)
{
    static const char *const exts[] = {".nii", ".nii.gz", ".hdr", ".nrrd", ".nhdr"};
    const size_t n = strlen(path);
    for (size_t i = 0; i < sizeof exts / sizeof exts[0]; i++) {
        const size_t m = strlen(exts[i]);
        if (n >= m && !strcasecmp(path + n - m, exts[i])) return umbra_labels_load(path);
    }
    return NULL;
}

int um_cli_load_labels(um_cli *c, const umbra_volume *vol, umbra_volume **lab, umbra_labels **table)
{
    *lab = NULL;
    *table = NULL;
    const int self = c->tf && !strcmp(c->tf, "labels");
    if (!self && !c->labels) {
        if (c->label_table) return um_cli_fail("--label-table colours a label map: give --labels FILE or --tf labels");
        return 0;
    }
    if (self && c->labels)
        return um_cli_fail("--tf labels draws the input as the label map and --labels overlays another: give one");
    if (c->label_table && !(*table = umbra_labels_load(c->label_table))) return um_cli_fail("%s", umbra_error());
    if (self) {
        c->tf = NULL;                 /* the TF is not drawn */
        c->ro.labels = vol;
        c->ro.labels_only = 1;
        if (!*table) *table = own_table(c->input);   /* its own table, if it has one */
    } else {
        if (!(*lab = umbra_volume_load(c->labels, &c->load))) {
            umbra_labels_free(*table);
            *table = NULL;
            return um_cli_fail("%s", umbra_error());
        }
        if (same_grid(c, vol, *lab)) {
            um_cli_labels_free(*lab, *table);
            *lab = NULL;
            *table = NULL;
            return 1;
        }
        if (!*table) *table = own_table(c->labels);
        c->ro.labels = *lab;
    }
    umbra_error_set("%s", "");        /* a file without a table is no error: the palette */
    c->ro.label_table = *table;
    return 0;
}

void um_cli_labels_free(umbra_volume *lab, umbra_labels *table)
{
    umbra_volume_free(lab);
    umbra_labels_free(table);
}

int um_cli_check_output(const char *path, const char *const exts[])
{
    /* What the path is first (a device, a folder, a missing folder says
     * more than its name), then its extension. */
    if (um_atomic_check(path)) return um_cli_fail("%s", umbra_error());
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    int known = 0;
    if (dot && (!slash || dot > slash))
        for (int i = 0; exts[i]; i++) known |= !strcasecmp(dot, exts[i]);
    if (!known) {
        char list[128] = "";
        size_t n = 0;
        for (int i = 0; exts[i] && n < sizeof list; i++)
            n += (size_t)snprintf(list + n, sizeof list - n, "%s%s", i == 0 ? "" : exts[i + 1] ? ", " : " or ", exts[i]);
        return um_cli_fail("'%s': the output must end in %s", path, list);
    }
    return 0;
}
