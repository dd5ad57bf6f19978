/* main.c -- the umbra program (DESIGN 7): the command table and its
 * dispatch. Every failure prints one sentence to stderr and exits 1; an
 * output file is only ever replaced whole. The commands are in render.c
 * and info.c; umbra view runs the viewer, umbra_viewer (tools/viewer/), in
 * this program's place, so that umbra itself does not link SDL2 (it and
 * the ~40 libraries it loads cost every process ~15 ms at start). */
#include "commands.h"
#include "cli/args.h"
#include "cli/fail.h"
#include "cli/signals.h"
#include "cli/usage.h"
#include "base/sys.h"
#include "umbra.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#ifdef UMBRA_VIEWER_PATH
/* umbra view: the viewer program in this one's place, with the same
 * arguments (before any --scene is expanded: the viewer does that). */
static int run_viewer(char **argv)
{
    char path[4096 + 32];
    um_find_program("UMBRA_VIEWER", "umbra_viewer", UMBRA_VIEWER_PATH, path, sizeof path);
    argv[0] = path;
    execv(path, argv);
    return um_cli_fail("cannot run the viewer %s: %s (build it, or set UMBRA_VIEWER to its path)", path, strerror(errno));
}
#endif

/* umbra view in a build without SDL2 (with it, main runs the viewer
 * before this table is reached). */
static int cmd_view(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fputs("umbra view: built without SDL2; install libsdl2-dev and rebuild\n", stderr);
    return 1;
}

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
} commands[] = {
    {"render", um_cmd_render},
    {"view", cmd_view},
    {"info", um_cmd_info},
    {"probe", um_cmd_probe},
    {"demo", um_cmd_demo},
    {"convert", um_cmd_convert},
    {"presets", um_cmd_presets},
    {"labels", um_cmd_labels},
};

static int run_command(const char *cmd, int argc, char **argv)
{
    char names[256] = "";
    size_t n = 0;
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++) {
        if (!strcmp(cmd, commands[i].name)) return commands[i].run(argc, argv);
        if (n < sizeof names)
            n += (size_t)snprintf(names + n, sizeof names - n, "%s%s", n ? ", " : "", commands[i].name);
    }
    um_cli_set_command(NULL);
    return um_cli_fail("unknown command '%s' (%s; see umbra --help)", cmd, names);
}

int main(int argc, char **argv)
{
    um_cli_catch_fatal_signals();
    int status = um_cli_usage_or_version(argc, argv);
    if (status >= 0) return status;
    const char *cmd = argv[1];
    um_cli_set_command(cmd);
#ifdef UMBRA_VIEWER_PATH
    if (!strcmp(cmd, "view")) return run_viewer(argv);
#endif
    um_scene_args ex = {0};
    int rc = um_cli_expand_args(&argc, &argv, &ex) ? 1 : run_command(cmd, argc, argv);
    um_scene_args_free(&ex);
    return rc;
}
