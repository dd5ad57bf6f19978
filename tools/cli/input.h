/* input.h -- loading the INPUT of a command (input.c). */
#ifndef UM_CLI_INPUT_H
#define UM_CLI_INPUT_H

#include "options.h"

/* The volume c->input with c's load options; NULL after printing the
 * error. */
umbra_volume *um_cli_load_input(const um_cli *c);

#endif
