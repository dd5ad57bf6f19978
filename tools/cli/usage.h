/* usage.h -- the text of umbra --help (usage.c), which both programs print. */
#ifndef UM_CLI_USAGE_H
#define UM_CLI_USAGE_H

extern const char um_cli_usage[];

/* What both programs do before their command: the usage on no arguments
 * (stderr, status 1), --help, -h or help anywhere (stdout, 0), --version
 * (0). Returns the exit status, or -1 when the command is to run. */
int um_cli_usage_or_version(int argc, char **argv);

#endif
