/* fuzz_scene.c -- scene files (tools/cli/scene.c): the input is a scene's
 * JSON. It is expanded into command-line tokens, which go through the
 * programs' option parser (um_cli_parse, as in fuzz_cli.c) and are saved
 * as a scene again (um_scene_save), which is expanded once more. */
#define FUZZ_CLI_NO_ENTRY
#include "fuzz_cli.c"
#include "cli/scene.h"

#include <stdio.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *p = fuzz_write("in.json", data, size);
    if (!p) return 0;
    char path[1100], saved_path[1100], err[1024] = "";
    snprintf(path, sizeof path, "%s", p);
    snprintf(saved_path, sizeof saved_path, "%s/saved.json", fuzz_dir());
    um_scene_args args = {0};
    /* As main does: the program and the command first. */
    if (um_scene_args_push(&args, "umbra") || um_scene_args_push(&args, "render")) abort();
    if (um_scene_expand(path, &args, err, sizeof err) == 0) {
        int q = fuzz_quiet_begin();
        fuzz_cli_parse(args.argc, args.argv, 2);
        fuzz_quiet_end(q);
        err[0] = '\0';
        if (um_scene_save(saved_path, args.argc - 2, args.argv + 2, err, sizeof err) == 0) {
            um_scene_args again = {0};
            um_scene_expand(saved_path, &again, err, sizeof err);
            um_scene_args_free(&again);
        }
    } else if (!err[0]) {
        abort();        /* a failure must say why */
    }
    um_scene_args_free(&args);
    return 0;
}
