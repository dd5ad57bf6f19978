/* files.h -- reading files (files.c). */
#ifndef UMBRA_BASE_FILES_H
#define UMBRA_BASE_FILES_H

#include <stdint.h>
#include <stdio.h>

/* Size of a regular file in bytes, or -1 with a message if it cannot be
 * read or is not a regular file (a folder, FIFO, device or socket). */
int64_t um_file_size(const char *path);
/* What a file of this st_mode that is not a regular file is, for messages
 * ("a FIFO (named pipe)", "a folder", ...). */
const char *um_file_kind(unsigned mode);
/* fopen(path, "rb") for regular files only: never blocks on a FIFO put in
 * its place; NULL with a message. */
FILE *um_open_regular(const char *path);
/* Read a whole file into a malloc'd buffer (plus a NUL byte). limit: refuse
 * files larger than this (0 = no limit beyond memory). */
int um_read_file(const char *path, uint64_t limit, char **data, size_t *len);

#endif
