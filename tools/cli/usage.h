/* usage.h -- the text of umbra --help (usage.c), which both programs print. */
#ifndef UM_CLI_USAGE_H
#define UM_CLI_USAGE_H

extern const char um_cli_usage[];

#endif
