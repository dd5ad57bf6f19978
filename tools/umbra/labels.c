/* labels.c -- umbra labels FILE [--json]: a segmentation's label table
 * (umbra_labels_load), one label per line or as JSON. */
#include "commands.h"
#include "cli/fail.h"
#include "umbra.h"

#include <stdio.h>
#include <string.h>

/* The name as a JSON string's contents. */
static void json_name(const char *s)
{
    for (; *s; s++) {
        if (*s == '"' || *s == '\\') printf("\\%c", *s);
        else if ((unsigned char)*s < 32) printf("\\u%04x", (unsigned char)*s);
        else putchar(*s);
    }
}

int um_cmd_labels(int argc, char **argv)
{
    const char *path = NULL;
    int json = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--json")) json = 1;
        else if (argv[i][0] == '-') return um_cli_fail("unknown option '%s' (labels FILE [--json])", argv[i]);
        else if (path) return um_cli_fail("labels takes one FILE");
        else path = argv[i];
    }
    if (!path) return um_cli_fail("labels needs a FILE: a .ctbl, ITK-SNAP, JSON, NIfTI or .seg.nrrd label table");
    umbra_labels *t = umbra_labels_load(path);
    if (!t) return um_cli_fail("%s", umbra_error());
    if (json) putchar('{');
    for (int i = 0; i < t->count; i++) {
        const umbra_label *l = &t->label[i];
        if (json) {
            printf("%s\"%d\": [%.9g, %.9g, %.9g, %.9g, \"", i ? ", " : "", l->value, l->rgba[0], l->rgba[1], l->rgba[2],
                   l->rgba[3]);
            json_name(l->name);
            printf("\"]");
        } else {
            printf("%5d  %.3f %.3f %.3f  %.3f  %s\n", l->value, l->rgba[0], l->rgba[1], l->rgba[2], l->rgba[3], l->name);
        }
    }
    if (json) printf("}\n");
    umbra_labels_free(t);
    return 0;
}
