/* testfiles.h -- the temporary files of the reader tests (test_readers.c,
 * test_formats.c): each test makes tmpdir with mkdtemp and writes its
 * files there by name. */
#ifndef UMBRA_TESTFILES_H
#define UMBRA_TESTFILES_H

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmpdir[64];

/* tmpdir/name, in one of a few rotating buffers. */
static inline const char *tmp_path(const char *name)
{
    static char bufs[8][512];
    static int next;
    char *p = bufs[next++ % 8];
    snprintf(p, sizeof bufs[0], "%s/%s", tmpdir, name);
    return p;
}

/* tmpdir/name holding text (unless NULL), then len bytes of data. */
static inline void write_parts(const char *name, const char *text, const void *data, size_t len)
{
    FILE *f = fopen(tmp_path(name), "wb");
    if (!f) { perror(name); exit(2); }
    if (text) fputs(text, f);
    if (len) fwrite(data, 1, len, f);
    fclose(f);
}

static inline void write_bytes(const char *name, const void *data, size_t len) { write_parts(name, NULL, data, len); }
static inline void write_text(const char *name, const char *text) { write_parts(name, text, NULL, 0); }

/* A whole file, NUL-terminated (malloc'd); NULL if it cannot be read. */
static inline char *read_whole(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = n >= 0 ? malloc((size_t)n + 1) : NULL;
    size_t got = buf ? fread(buf, 1, (size_t)n, f) : 0;
    fclose(f);
    if (!buf) return NULL;
    buf[got] = '\0';
    if (len) *len = got;
    return buf;
}

/* Remove a file, or a folder and everything in it. */
static inline void remove_tree(const char *path)
{
    DIR *d = opendir(path);
    if (!d) { unlink(path); return; }
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        char p[1024];
        if (snprintf(p, sizeof p, "%s/%s", path, e->d_name) >= (int)sizeof p) continue;   /* not ours */
        struct stat st;
        if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode)) remove_tree(p);
        else unlink(p);
    }
    closedir(d);
    rmdir(path);
}

static inline int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++) n += *s == '\n';
    return n;
}

#endif
