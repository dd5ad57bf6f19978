/* scene.h -- scene files for the command-line tool (see scene.c). */
#ifndef UM_CLI_SCENE_H
#define UM_CLI_SCENE_H

#include <stddef.h>

typedef struct { int argc, cap; char **argv; } um_scene_args;

/* Append the command-line tokens a scene file stands for to out. */
int um_scene_expand(const char *path, um_scene_args *out, char *err, size_t errlen);
/* Write the options argv[0..argc) (no command) as a scene file. */
int um_scene_save(const char *path, int argc, char **argv, char *err, size_t errlen);
/* Whether an option is a flag without a value. */
int um_scene_option_is_flag(const char *opt);
/* Append a copy of s; -1 when out of memory. */
int um_scene_args_push(um_scene_args *a, const char *s);
void um_scene_args_free(um_scene_args *a);

#endif
