/* atomic.h -- writing outputs whole or not at all (atomic.c). */
#ifndef UMBRA_BASE_ATOMIC_H
#define UMBRA_BASE_ATOMIC_H

#include <stdio.h>

/* Write path whole or not at all: open writes target.tmp-PID-XXXXXX beside
 * the target (path, or where its symlinks lead), commit renames it over
 * the target. Only a regular file or a new name is written: a folder,
 * FIFO, socket or device is refused with a message. */
typedef struct { FILE *f; char *tmp; char *path; char *target; } um_atomic_file;
int um_atomic_open(um_atomic_file *af, const char *path);
int um_atomic_commit(um_atomic_file *af);   /* closes, renames */
void um_atomic_abort(um_atomic_file *af);   /* closes, removes tmp */
/* The checks um_atomic_open makes before it creates anything (symlinks
 * followed; a regular file or a new name; its folder exists and is
 * writable), so that a command can refuse an output before it does the
 * work: 0, or -1 with the error naming path. Nothing is created. */
int um_atomic_check(const char *path);
/* Remove every temporary file still open (for signal handlers). */
void um_atomic_cleanup_all(void);

#endif
