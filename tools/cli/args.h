/* args.h -- a command's argument list (args.c): its --scene files
 * expanded in place, --save-scene taken out, and that scene written. */
#ifndef UM_CLI_ARGS_H
#define UM_CLI_ARGS_H

#include "scene.h"

/* argv[0] is the program, argv[1] the command; the options from argv[2]
 * on. *argc and *argv become the expanded list, which ex holds (free it
 * with um_scene_args_free). 0, or 1 after printing the error. */
int um_cli_expand_args(int *argc, char ***argv, um_scene_args *ex);
/* Write the expanded options (without program and command) as the
 * --save-scene file, if one was given; 0, or 1 after printing the error. */
int um_cli_save_scene(void);

#endif
