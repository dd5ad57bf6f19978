/* info.c -- umbra info, probe, convert and presets: what a volume holds,
 * a volume as NRRD, the transfer-function presets. */
#include "commands.h"
#include "cli/fail.h"
#include "cli/input.h"
#include "cli/numbers.h"
#include "cli/options.h"
#include "umbra.h"

#include <stdio.h>
#include <string.h>

int um_cmd_info(int argc, char **argv)
{
    um_cli c;
    um_cli_init(&c);
    if (um_cli_parse(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 1) return um_cli_fail("info needs one INPUT");
    c.input = c.positional[0];
    umbra_volume *vol = um_cli_load_input(&c);
    if (!vol) return 1;
    const double *s = vol->spacing, *o = vol->origin;
    if (c.json) {
        printf("{\"file\":\"");
        for (const char *p = c.input; *p; p++) {
            if (*p == '"' || *p == '\\') putchar('\\');
            if ((unsigned char)*p >= 0x20) putchar(*p);
        }
        printf("\",\"dims\":[%lld,%lld,%lld],\"type\":\"%s\",\"spacing\":[%.9g,%.9g,%.9g],"
               "\"origin\":[%.9g,%.9g,%.9g],\"range\":[%.9g,%.9g],\"mean\":%.9g,"
               "\"percentiles\":{\"p01\":%.9g,\"p99\":%.9g},\"bytes\":%zu,\"index_to_world\":[",
               (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2],
               umbra_type_name(vol->type), s[0], s[1], s[2], o[0], o[1], o[2],
               vol->min, vol->max, vol->mean, vol->p01, vol->p99, umbra_volume_bytes(vol));
        for (int r = 0; r < 4; r++)
            printf("%s[%.9g,%.9g,%.9g,%.9g]", r ? "," : "",
                   r < 3 ? vol->directions[r][0] * s[0] : 0, r < 3 ? vol->directions[r][1] * s[1] : 0,
                   r < 3 ? vol->directions[r][2] * s[2] : 0, r < 3 ? o[r] : 1);
        printf("],\"space\":\"%s\",\"file_space\":", umbra_space_name(vol->space));
        if (vol->file_space[0]) {
            putchar('"');
            for (const char *p = vol->file_space; *p; p++) {
                if (*p == '"' || *p == '\\') putchar('\\');
                if ((unsigned char)*p >= 0x20) putchar(*p);
            }
            putchar('"');
        } else {
            printf("null");
        }
        printf(",\"orthonormal\":%s}\n", umbra_volume_orthonormal(vol) ? "true" : "false");
    } else {
        printf("file:     %s\n", c.input);
        printf("dims:     %lld x %lld x %lld\n", (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2]);
        printf("type:     %s (%zu bytes)\n", umbra_type_name(vol->type), umbra_volume_bytes(vol));
        printf("spacing:  %.9g %.9g %.9g\n", s[0], s[1], s[2]);
        printf("origin:   %.9g %.9g %.9g\n", o[0], o[1], o[2]);
        printf("range:    %.9g .. %.9g\n", vol->min, vol->max);
        printf("mean:     %.9g\n", vol->mean);
        printf("p01..p99: %.9g .. %.9g\n", vol->p01, vol->p99);
        if (vol->space == UMBRA_SPACE_LPS)
            printf("space:    LPS (+x left, +y posterior, +z superior), from the file's %s\n", vol->file_space);
        else
            printf("space:    none (the file names no anatomical space: the matrix is its own world)\n");
        printf("index to world (%s%s):\n", vol->space == UMBRA_SPACE_LPS ? "LPS" : "the file's world",
               umbra_volume_orthonormal(vol) ? "" : "; sheared: rendered with its nearest rotation");
        for (int r = 0; r < 3; r++)
            printf("  %12.6g %12.6g %12.6g %12.6g\n", vol->directions[r][0] * s[0],
                   vol->directions[r][1] * s[1], vol->directions[r][2] * s[2], o[r]);
    }
    umbra_volume_free(vol);
    return 0;
}

int um_cmd_probe(int argc, char **argv)
{
    um_cli c;
    um_cli_init(&c);
    if (um_cli_parse(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 4) return um_cli_fail("probe needs INPUT X Y Z (index coordinates)");
    c.input = c.positional[0];
    double p[3];
    for (int a = 0; a < 3; a++)
        if (um_cli_parse_number("probe", c.positional[1 + a], &p[a])) return 1;
    umbra_volume *vol = um_cli_load_input(&c);
    if (!vol) return 1;
    double value;
    int inside = umbra_volume_sample(vol, p[0], p[1], p[2], &value);
    int rc = 0;
    if (inside) printf("%.9g\n", value);
    else rc = um_cli_fail("point (%g, %g, %g) is outside the volume (index range 0..%lld, 0..%lld, 0..%lld)",
                   p[0], p[1], p[2], (long long)vol->dims[0] - 1, (long long)vol->dims[1] - 1,
                   (long long)vol->dims[2] - 1);
    umbra_volume_free(vol);
    return rc;
}

int um_cmd_convert(int argc, char **argv)
{
    um_cli c;
    um_cli_init(&c);
    if (um_cli_parse(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 2) return um_cli_fail("convert needs INPUT and OUT.nrrd");
    c.input = c.positional[0];
    const char *out = c.positional[1];
    /* Only .nrrd: the writer makes one attached file (header and data),
     * which a .nhdr name would call a detached header. */
    static const char *const exts[] = {".nrrd", NULL};
    if (um_cli_check_output(out, exts)) return 1;
    umbra_volume *vol = um_cli_load_input(&c);
    if (!vol) return 1;
    int rc = umbra_volume_save_nrrd(vol, out) ? um_cli_fail("%s", umbra_error()) : 0;
    umbra_volume_free(vol);
    return rc;
}

int um_cmd_presets(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    for (int i = 0; umbra_tf_preset_name(i); i++)
        printf("%-28s %s\n", umbra_tf_preset_name(i), umbra_tf_preset_description(i));
    return 0;
}

