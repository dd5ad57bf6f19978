/* scene.h -- scene files for the command-line tool (see scene.c). */
#ifndef UMBRA_SCENE_H
#define UMBRA_SCENE_H

#include <stddef.h>

typedef struct { int argc, cap; char **argv; } scene_args;

/* Append the command-line tokens a scene file stands for to out. */
int scene_expand(const char *path, scene_args *out, char *err, size_t errlen);
/* Write the options argv[0..argc) (no command) as a scene file. */
int scene_save(const char *path, int argc, char **argv, char *err, size_t errlen);
/* Whether an option is a flag without a value. */
int scene_option_is_flag(const char *opt);
/* Append a copy of s; -1 when out of memory. */
int scene_args_push(scene_args *a, const char *s);
void scene_args_free(scene_args *a);

#endif
