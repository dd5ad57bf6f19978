/* fail.h -- the one-sentence error messages of both programs (fail.c):
 * "umbra CMD: ...", on stderr. */
#ifndef UM_CLI_FAIL_H
#define UM_CLI_FAIL_H

#include <stddef.h>

/* The command the messages name: "umbra CMD", or "umbra" for NULL. */
void um_cli_set_command(const char *cmd);

/* Until called again with size 0: um_cli_fail writes its message (without
 * the program's name) into buf instead of printing it, for callers that
 * pass it on (the Python module raises it). */
void um_cli_capture(char *buf, size_t size);

/* Print "PROGRAM: " and the message on stderr; returns 1 (the exit status). */
int um_cli_fail(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

#endif
