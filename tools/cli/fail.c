/* fail.c -- the one-sentence error messages of both programs (fail.h). */
#include "fail.h"

#include <stdarg.h>
#include <stdio.h>

static const char *prog_cmd = "umbra";

void um_cli_set_command(const char *cmd)
{
    static char name[64];
    if (!cmd) { prog_cmd = "umbra"; return; }
    snprintf(name, sizeof name, "umbra %s", cmd);
    prog_cmd = name;
}

int um_cli_fail(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: ", prog_cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return 1;
}
