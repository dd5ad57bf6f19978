/* main.c -- umbra_viewer, the program umbra view runs (see view.h): the
 * same start as umbra's (signals, --help, --version, --scene), then the
 * viewer. */
#include "view.h"
#include "cli/args.h"
#include "cli/fail.h"
#include "cli/signals.h"
#include "cli/usage.h"
#include "umbra.h"

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv)
{
    um_cli_catch_fatal_signals();
    int status = um_cli_usage_or_version(argc, argv);
    if (status >= 0) return status;
    const char *cmd = argv[1];
    um_cli_set_command(cmd);
    um_scene_args ex = {0};
    int rc;
    if (um_cli_expand_args(&argc, &argv, &ex)) {
        rc = 1;
    } else if (strcmp(cmd, "view")) {
        um_cli_set_command(NULL);
        rc = um_cli_fail("unknown command '%s' (umbra_viewer runs umbra view: umbra_viewer view INPUT "
                         "[options]; see umbra --help)", cmd);
    } else {
        rc = um_viewer_main(argc, argv);
    }
    um_scene_args_free(&ex);
    return rc;
}
