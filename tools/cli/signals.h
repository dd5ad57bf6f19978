/* signals.h -- an interrupted program removes its temporary output files
 * (signals.c). */
#ifndef UM_CLI_SIGNALS_H
#define UM_CLI_SIGNALS_H

/* Catch every signal whose default action ends the process (and that is
 * not ignored already): the temporary files are removed, then the signal
 * kills as it would have. */
void um_cli_catch_fatal_signals(void);

#endif
