/* input.h -- loading the INPUT of a command, checking its output (input.c). */
#ifndef UM_CLI_INPUT_H
#define UM_CLI_INPUT_H

#include "options.h"

/* The volume c->input with c's load options; NULL after printing the
 * error. */
umbra_volume *um_cli_load_input(const um_cli *c);

/* The label map of --labels FILE (or, with --tf labels, the input
 * itself) and its table (--label-table, else the label file's own, else
 * NULL: the library's palette), loaded with the input's load options and
 * checked to lie on vol's grid; set into c->ro (labels, label_table,
 * labels_only) and kept in *lab and *table for um_cli_labels_free.
 * Nothing to do without either option. 0, or 1 after printing the error,
 * which names both files when the grids differ. */
int um_cli_load_labels(um_cli *c, const umbra_volume *vol, umbra_volume **lab, umbra_labels **table);
void um_cli_labels_free(umbra_volume *lab, umbra_labels *table);

/* Before any work: path ends in one of exts (a NULL-terminated list such
 * as ".png", ".pfm"; any case) and the atomic writer could write it (see
 * um_atomic_check). 0, or 1 after printing one sentence naming path. */
int um_cli_check_output(const char *path, const char *const exts[]);

#endif
