/* bad_load.c OUTDIR -- the malformed-file corpus of make_bad.py in-process:
 * every case of OUTDIR/cases.tsv is loaded through the library (volumes
 * with umbra_volume_load, transfer functions with umbra_tf_load, scenes
 * with um_scene_expand), which must fail with a message that names the file
 * and contains the expected text. The tool-level checks (exit status, one
 * line on stderr, no output left) are make_bad.py --check's; this is the
 * fast form for the sanitizer builds, where a process per case is slow. */
#include "umbra.h"
#include "cli/scene.h"
#include "base/sys.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int parse_raw(const char *s, umbra_load_options *o)
{
    char buf[256], *parts[5] = {0}, *save = NULL;
    int n = 0;
    snprintf(buf, sizeof buf, "%s", s);
    for (char *t = strtok_r(buf, ",", &save); t && n < 5; t = strtok_r(NULL, ",", &save)) parts[n++] = t;
    if (n < 4) return -1;
    for (int a = 0; a < 3; a++) o->raw_dims[a] = strtoll(parts[a], NULL, 10);
    if (umbra_type_parse(parts[3], &o->raw_type)) return -1;
    o->raw_big_endian = n == 5 && !strcmp(parts[4], "big");
    o->raw = 1;
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) { fprintf(stderr, "usage: bad_load OUTDIR (written by make_bad.py)\n"); return 2; }
    char path[4096];
    snprintf(path, sizeof path, "%s/cases.tsv", argv[1]);
    FILE *f = fopen(path, "r");
    if (!f) { perror(path); return 2; }
    char line[8192];
    int cases = 0, fails = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        line[strcspn(line, "\n")] = '\0';
        char *field[5] = {0}, *p = line;
        for (int k = 0; k < 5; k++) {
            field[k] = p;
            p = strchr(p, '\t');
            if (!p) { for (int j = k + 1; j < 5; j++) field[j] = ""; break; }
            *p++ = '\0';
        }
        const char *name = field[0], *cmd = field[1], *target = field[2], *args = field[3], *expect = field[4];
        /* The DICOM reader's memory budget is an address-space limit of its
         * child process, which is not set under the sanitizers (their
         * shadow memory needs terabytes of address space): there GDCM's
         * absurd allocation kills the child instead (also an error). */
        if (UM_UNDER_SANITIZER && strstr(name, "dicom/huge-element")) continue;
        char file[4096], named[4096], msg[2048] = "";
        snprintf(file, sizeof file, "%s/%s", argv[1], target);
        snprintf(named, sizeof named, "%s", file);
        int failed_to_load = 0;
        umbra_error_set("%s", "");
        if (!strcmp(cmd, "info")) {
            umbra_load_options o;
            umbra_load_options_default(&o);
            o.quiet = 1;
            if (!strncmp(args, "--raw ", 6) && parse_raw(args + 6, &o)) continue;    /* the tool's parser refuses it */
            if (!strncmp(args, "--array ", 8)) o.array = args + 8;
            if (!strncmp(args, "--component ", 12)) {
                o.have_component = 1;
                o.component = strcmp(args + 12, "magnitude") ? atoi(args + 12) : UMBRA_COMPONENT_MAGNITUDE;
            }
            umbra_volume *v = umbra_volume_load(file, &o);
            failed_to_load = v == NULL;
            snprintf(msg, sizeof msg, "%s", umbra_error());
            umbra_volume_free(v);
        } else if (!strcmp(cmd, "render")) {
            const char *at = strstr(args, "--tf @");
            if (!at) continue;
            snprintf(file, sizeof file, "%s/%s", argv[1], at + 6);
            snprintf(named, sizeof named, "%s", file);
            char *hash = strchr(named, '#');
            if (hash) *hash = '\0';
            umbra_tf *tf = umbra_tf_load(file);
            failed_to_load = tf == NULL;
            snprintf(msg, sizeof msg, "%s", umbra_error());
            umbra_tf_free(tf);
            /* A missing file is the tool's message (umbra_tf_from_arg). */
            if (strstr(expect, "cannot open the transfer-function file")) continue;
        } else if (!strcmp(cmd, "render-scene")) {
            um_scene_args a = {0};
            failed_to_load = um_scene_expand(file, &a, msg, sizeof msg) != 0;
            um_scene_args_free(&a);
        } else {
            continue;
        }
        cases++;
        const char *why = !failed_to_load ? "it loaded" : !strstr(msg, named) ? "the message does not name the file"
                        : (expect[0] && !strstr(msg, expect)) ? "the message lacks the expected text" : NULL;
        if (why) {
            fails++;
            printf("FAILED %s: %s (expected '%s'): %s\n", name, why, expect, msg);
        }
    }
    fclose(f);
    printf("bad_load: %d passed, %d failed\n", cases - fails, fails);
    return fails || !cases ? 1 : 0;
}
