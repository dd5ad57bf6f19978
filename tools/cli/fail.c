/* fail.c -- the one-sentence error messages of both programs (fail.h). */
#include "fail.h"

#include <stdarg.h>
#include <stdio.h>

static const char *prog_cmd = "umbra";
static char *capture;           /* um_cli_capture's buffer, or NULL: stderr */
static size_t capture_size;

void um_cli_set_command(const char *cmd)
{
    static char name[64];
    if (!cmd) { prog_cmd = "umbra"; return; }
    snprintf(name, sizeof name, "umbra %s", cmd);
    prog_cmd = name;
}

void um_cli_capture(char *buf, size_t size)
{
    capture = size ? buf : NULL;
    capture_size = size;
    if (capture) capture[0] = '\0';
}

int um_cli_fail(const char *fmt, ...)
{
    va_list ap;
    if (capture) {
        va_start(ap, fmt);
        vsnprintf(capture, capture_size, fmt, ap);
        va_end(ap);
        return 1;
    }
    fprintf(stderr, "%s: ", prog_cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return 1;
}
