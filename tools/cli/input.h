/* input.h -- loading the INPUT of a command, checking its output (input.c). */
#ifndef UM_CLI_INPUT_H
#define UM_CLI_INPUT_H

#include "options.h"

/* The volume c->input with c's load options; NULL after printing the
 * error. */
umbra_volume *um_cli_load_input(const um_cli *c);

/* Before any work: path ends in one of exts (a NULL-terminated list such
 * as ".png", ".pfm"; any case) and the atomic writer could write it (see
 * um_atomic_check). 0, or 1 after printing one sentence naming path. */
int um_cli_check_output(const char *path, const char *const exts[]);

#endif
