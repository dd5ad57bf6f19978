/* atomic.h -- writing outputs whole or not at all (atomic.c). */
#ifndef UMBRA_BASE_ATOMIC_H
#define UMBRA_BASE_ATOMIC_H

#include <stdio.h>

/* Write path whole or not at all: open writes target.tmp-PID-XXXXXX beside
 * the target (path, or where its symlinks lead), commit renames it over
 * the target. Only a regular file or a new name is written: a folder,
 * FIFO, socket or device is refused with a message. */
typedef struct { FILE *f; char *tmp; char *path; char *target; } umbra_atomic_file;
int umbra_atomic_open(umbra_atomic_file *af, const char *path);
int umbra_atomic_commit(umbra_atomic_file *af);   /* closes, renames */
void umbra_atomic_abort(umbra_atomic_file *af);   /* closes, removes tmp */
/* Remove every temporary file still open (for signal handlers). */
void umbra_atomic_cleanup_all(void);

#endif
