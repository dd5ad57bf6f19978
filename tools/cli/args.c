/* args.c -- a command's argument list: --scene expanded, --save-scene
 * taken out and written (args.h). */
#include "args.h"
#include "fail.h"
#include "input.h"

#include <string.h>

/* --save-scene: the expanded options of this command. */
static const char *save_scene_path;
static int scene_argc;
static char **scene_argv;

int um_cli_expand_args(int *argc_io, char ***argv_io, um_scene_args *ex)
{
    int argc = *argc_io;
    char **argv = *argv_io;
    char err[1024] = "";
    int bad = 0;
    for (int i = 0; i < argc && !bad; i++) {
        if (i >= 2 && !strcmp(argv[i], "--scene")) {
            if (i + 1 >= argc) { bad = um_cli_fail("--scene needs a file"); break; }
            if (um_scene_expand(argv[++i], ex, err, sizeof err)) bad = um_cli_fail("%s", err);
        } else if (i >= 2 && !strcmp(argv[i], "--save-scene")) {
            if (i + 1 >= argc) { bad = um_cli_fail("--save-scene needs a file"); break; }
            save_scene_path = argv[++i];
        } else {
            if (um_scene_args_push(ex, argv[i])) bad = um_cli_fail("out of memory");
        }
    }
    if (bad) return 1;
    *argc_io = ex->argc;
    *argv_io = ex->argv;
    scene_argc = ex->argc - 2;
    scene_argv = ex->argv + 2;
    return 0;
}

int um_cli_save_scene(void)
{
    static const char *const exts[] = {".json", NULL};
    char err[1024] = "";
    if (save_scene_path && um_cli_check_output(save_scene_path, exts)) return 1;
    if (save_scene_path && um_scene_save(save_scene_path, scene_argc, scene_argv, err, sizeof err))
        return um_cli_fail("%s", err);
    return 0;
}
