/* fail.h -- the one-sentence error messages of both programs (fail.c):
 * "umbra CMD: ...", on stderr. */
#ifndef UM_CLI_FAIL_H
#define UM_CLI_FAIL_H

/* The command the messages name: "umbra CMD", or "umbra" for NULL. */
void um_cli_set_command(const char *cmd);

/* Print "PROGRAM: " and the message on stderr; returns 1 (the exit status). */
int um_cli_fail(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

#endif
