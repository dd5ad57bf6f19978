/* script.c -- reading the event scripts umbra view replays (script.h). */
#include "script.h"
#include "umbra.h"

#define SDL_MAIN_HANDLED
#include <SDL.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int um_viewer_script_load(um_viewer_script *sc, const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "umbra view: cannot read the script '%s': %s\n", path, strerror(errno));
        return 1;
    }
    sc->file = path;
    char line[1024];
    int lineno = 0, cap = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (!strchr(line, '\n') && !feof(f)) {    /* never read the rest as a line of its own */
            fprintf(stderr, "umbra view: %s:%d: the line is longer than %d characters\n", path, lineno,
                    (int)sizeof line - 2);
            fclose(f);
            return 1;
        }
        char *tok[8], *save = NULL;
        int nt = 0;
        char *hash = strchr(line, '#');
        if (hash) *hash = '\0';
        for (char *t = strtok_r(line, " \t\r\n", &save); t && nt < 8; t = strtok_r(NULL, " \t\r\n", &save))
            tok[nt++] = t;
        if (nt == 0) continue;
        um_viewer_script_cmd c;
        memset(&c, 0, sizeof c);
        c.line = lineno;
        int want_min = 0, want_max = 0, numbers = 1;
        const char *w = tok[0];
        if (!strcmp(w, "wait")) { c.op = UM_SCRIPT_WAIT; want_min = want_max = 1; }
        else if (!strcmp(w, "drag")) { c.op = UM_SCRIPT_DRAG; want_min = 5; want_max = 6; }
        else if (!strcmp(w, "pan")) { c.op = UM_SCRIPT_PAN; want_min = 5; want_max = 6; }
        else if (!strcmp(w, "light")) { c.op = UM_SCRIPT_LIGHT; want_min = 5; want_max = 6; }
        else if (!strcmp(w, "handle")) { c.op = UM_SCRIPT_HANDLE; want_min = 4; want_max = 5; }
        else if (!strcmp(w, "wheel")) { c.op = UM_SCRIPT_WHEEL; want_min = want_max = 1; }
        else if (!strcmp(w, "key")) { c.op = UM_SCRIPT_KEY; want_min = want_max = 1; numbers = 0; }
        else if (!strcmp(w, "refine")) { c.op = UM_SCRIPT_REFINE; want_min = 0; want_max = 1; }
        else if (!strcmp(w, "screenshot")) { c.op = UM_SCRIPT_SHOT; want_min = want_max = 1; numbers = 0; }
        else if (!strcmp(w, "mark")) { c.op = UM_SCRIPT_MARK; want_min = want_max = 1; numbers = 0; }
        else if (!strcmp(w, "quit")) { c.op = UM_SCRIPT_QUIT; }
        else if (!strcmp(w, "click")) { c.op = UM_SCRIPT_CLICK; want_min = want_max = 2; }
        else if (!strcmp(w, "tf2d-add")) { c.op = UM_SCRIPT_TF2D_ADD; want_min = want_max = 3; }
        else if (!strcmp(w, "tf2d-delete")) { c.op = UM_SCRIPT_TF2D_DELETE; }
        else {
            fprintf(stderr, "umbra view: %s:%d: unknown command '%s' (wait, drag, pan, light, handle, click, wheel, "
                    "key, refine, screenshot, mark, tf2d-add, tf2d-delete, quit)\n", path, lineno, w);
            fclose(f);
            return 1;
        }
        if (nt - 1 < want_min || nt - 1 > want_max) {
            fprintf(stderr, "umbra view: %s:%d: '%s' takes %d%s argument%s\n", path, lineno, w, want_min,
                    want_max > want_min ? " or more" : "", want_max == 1 ? "" : "s");
            fclose(f);
            return 1;
        }
        c.a[5] = 16;                       /* drag: ms per step */
        if (c.op == UM_SCRIPT_HANDLE) c.a[4] = 16;
        if (c.op == UM_SCRIPT_REFINE) c.a[0] = 30000;
        int first = 1;
        if (c.op == UM_SCRIPT_TF2D_ADD) {      /* the widget's type, then its place */
            if (strcmp(tok[1], "rect") && strcmp(tok[1], "triangle")) {
                fprintf(stderr, "umbra view: %s:%d: tf2d-add takes rect or triangle, not '%s'\n", path, lineno, tok[1]);
                fclose(f);
                return 1;
            }
            c.a[0] = strcmp(tok[1], "rect") ? UMBRA_TF2D_TRIANGLE : UMBRA_TF2D_RECT;
            first = 2;
        }
        for (int i = first; i < nt; i++) {
            if (!numbers) { c.s = strdup(tok[i]); continue; }
            /* Pixels, steps and wheel clicks become ints, milliseconds a
             * deadline: each within a range those hold exactly. */
            int motion = c.op == UM_SCRIPT_DRAG || c.op == UM_SCRIPT_PAN || c.op == UM_SCRIPT_LIGHT;
            const int handle = c.op == UM_SCRIPT_HANDLE, whole = (motion && i == 5) || (handle && (i == 1 || i == 4));
            double lo = c.op == UM_SCRIPT_WHEEL || (handle && (i == 2 || i == 3)) ? -1e6 : whole && !(handle && i == 1) ? 1 : 0;
            double hi = c.op == UM_SCRIPT_WAIT || c.op == UM_SCRIPT_REFINE ? 1e9 : handle && i == 1 ? 5 : 1e6;
            char *end;
            errno = 0;
            double v = strtod(tok[i], &end);
            if (end == tok[i] || *end || errno == ERANGE || !isfinite(v) || v < lo || v > hi ||
                (whole && v != floor(v))) {
                fprintf(stderr, "umbra view: %s:%d: '%s' is not a valid number here (%s from %g to %g)\n",
                        path, lineno, tok[i], whole ? "a whole number" : "a number", lo, hi);
                fclose(f);
                return 1;
            }
            c.a[i - 1] = v;
        }
        if (c.op == UM_SCRIPT_KEY && SDL_GetKeyFromName(c.s) == SDLK_UNKNOWN) {
            fprintf(stderr, "umbra view: %s:%d: unknown key '%s'\n", path, lineno, c.s);
            free(c.s);
            fclose(f);
            return 1;
        }
        if (sc->n == cap) {
            cap = cap ? 2 * cap : 16;
            um_viewer_script_cmd *m = realloc(sc->cmd, (size_t)cap * sizeof *m);
            if (!m) { fclose(f); fputs("umbra view: out of memory\n", stderr); return 1; }
            sc->cmd = m;
        }
        sc->cmd[sc->n++] = c;
    }
    fclose(f);
    return 0;
}

void um_viewer_script_free(um_viewer_script *sc)
{
    for (int i = 0; i < sc->n; i++) free(sc->cmd[i].s);
    free(sc->cmd);
}
