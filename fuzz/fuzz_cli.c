/* fuzz_cli.c -- the command-line option parser of both programs
 * (tools/cli/options.c, linked as umbra_cli). The input is the argument
 * list: tokens separated by NUL bytes or newlines (at most 64), after
 * "umbra render". */
#include "fuzz_common.h"
#include "cli/options.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Parse argv[first..] as the commands do. */
int fuzz_cli_parse(int argc, char **argv, int first);

int fuzz_cli_parse(int argc, char **argv, int first)
{
    um_cli c;
    um_cli_init(&c);
    return um_cli_parse(&c, argc, argv, first);
}

/* The parser reports errors on stderr: hidden unless UMBRA_FUZZ_VERBOSE is
 * set (a crash report is then lost too: rerun the input with it set). */
int fuzz_quiet_begin(void);
void fuzz_quiet_end(int saved);

int fuzz_quiet_begin(void)
{
    if (getenv("UMBRA_FUZZ_VERBOSE")) return -1;
    fflush(stderr);
    int saved = dup(2), null = open("/dev/null", O_WRONLY);
    if (saved < 0 || null < 0) { if (saved >= 0) close(saved); if (null >= 0) close(null); return -1; }
    dup2(null, 2);
    close(null);
    return saved;
}

void fuzz_quiet_end(int saved)
{
    if (saved < 0) return;
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
}

#ifndef FUZZ_CLI_NO_ENTRY
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 4096) return 0;
    /* One copy of the input, NUL-terminated tokens pointing into it. */
    char *buf = malloc(size + 1);
    if (!buf) return 0;
    memcpy(buf, data, size);
    buf[size] = '\0';
    char *argv[68];
    int argc = 0;
    argv[argc++] = (char *)"umbra";
    argv[argc++] = (char *)"render";
    char *p = buf, *end = buf + size;
    while (p <= end && argc < 66) {
        char *q = p;
        while (q < end && *q != '\0' && *q != '\n') q++;
        *q = '\0';
        argv[argc++] = p;
        p = q + 1;
    }
    argv[argc] = NULL;
    int saved = fuzz_quiet_begin();
    fuzz_cli_parse(argc, argv, 2);
    fuzz_quiet_end(saved);
    free(buf);
    return 0;
}
#endif
