/* files.h -- reading whole files, and writing outputs atomically. */
#ifndef UMBRA_BASE_FILES_H
#define UMBRA_BASE_FILES_H

#include <stdint.h>
#include <stdio.h>

/* Size of a regular file in bytes, or -1 with a message if it cannot be
 * read or is not a regular file (a folder, FIFO, device or socket). */
int64_t umbra_file_size(const char *path);
/* What a file of this st_mode that is not a regular file is, for messages
 * ("a FIFO (named pipe)", "a folder", ...). */
const char *umbra_file_kind(unsigned mode);
/* fopen(path, "rb") for regular files only: never blocks on a FIFO put in
 * its place; NULL with a message. */
FILE *umbra_open_regular(const char *path);
/* Read a whole file into a malloc'd buffer (plus a NUL byte). limit: refuse
 * files larger than this (0 = no limit beyond memory). */
int umbra_read_file(const char *path, uint64_t limit, char **data, size_t *len);

/* Open path.tmp-XXXXXX beside path for writing; commit renames it. */
typedef struct { FILE *f; char *tmp; char *path; } umbra_atomic_file;
int umbra_atomic_open(umbra_atomic_file *af, const char *path);
int umbra_atomic_commit(umbra_atomic_file *af);   /* closes, renames */
void umbra_atomic_abort(umbra_atomic_file *af);   /* closes, removes tmp */
/* Remove every temporary file still open (for signal handlers). */
void umbra_atomic_cleanup_all(void);

#endif
