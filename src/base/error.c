/* error.c -- the calling thread's error message: one sentence, set where a
 * failure is found, read back with umbra_error(). */
#include "error.h"
#include "umbra.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static _Thread_local char error_message[1024];

const char *umbra_error(void) { return error_message; }

int umbra_error_set(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(error_message, sizeof error_message, fmt, ap);
    va_end(ap);
    return -1;
}

void um_error_prefix(const char *prefix)
{
    char old[sizeof error_message];
    size_t np = strlen(prefix), no = strlen(error_message);
    memcpy(old, error_message, no + 1);
    if (np > 512) np = 512;
    if (no > sizeof error_message - np - 3) no = sizeof error_message - np - 3;
    memcpy(error_message, prefix, np);
    memcpy(error_message + np, ": ", 2);
    memcpy(error_message + np + 2, old, no);
    error_message[np + 2 + no] = '\0';
}
