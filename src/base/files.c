/* files.c -- reading files: only regular ones (a FIFO or a device put in
 * a file's place never blocks or fools a reader), whole or exactly. */
#define _GNU_SOURCE
#include "files.h"
#include "mem.h"
#include "umbra.h"

#include <stdio.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *um_file_kind(unsigned mode)
{
    mode_t m = (mode_t)mode;
    if (S_ISDIR(m)) return "a folder";
    if (S_ISFIFO(m)) return "a FIFO (named pipe)";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISSOCK(m)) return "a socket";
    return "not a regular file";
}

/* Only regular files are read: a FIFO or a terminal would block the open
 * or the read forever, and a device like /dev/zero has no size to check a
 * header against. stat() itself never blocks. */
int64_t um_file_size(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        umbra_error_set("cannot open '%s': %s", path, strerror(errno));
        return -1;
    }
    if (S_ISDIR(st.st_mode)) {
        umbra_error_set("'%s' is a folder, not a volume file", path);
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        umbra_error_set("'%s' is %s, not a regular file", path, um_file_kind(st.st_mode));
        return -1;
    }
    return (int64_t)st.st_size;
}

FILE *um_open_regular(const char *path)
{
    /* O_NONBLOCK: opening a FIFO must not wait for a writer (it is
     * refused just after); a regular file ignores the flag. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) { umbra_error_set("cannot open '%s': %s", path, strerror(errno)); return NULL; }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        if (um_file_size(path) >= 0) umbra_error_set("'%s' is not a regular file", path);
        return NULL;
    }
    int flags = fcntl(fd, F_GETFL);
    if (flags >= 0) fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    FILE *f = fdopen(fd, "rb");
    if (!f) { close(fd); umbra_error_set("cannot open '%s': %s", path, strerror(errno)); }
    return f;
}

int um_read_file(const char *path, uint64_t limit, char **data, size_t *len)
{
    int64_t size = um_file_size(path);
    if (size < 0) return -1;
    if (limit && (uint64_t)size > limit)
        return umbra_error_set("'%s' is %lld bytes, more than the %llu this kind of file may have",
                               path, (long long)size, (unsigned long long)limit);
    if (um_check_alloc((uint64_t)size + 1, path)) return -1;
    FILE *f = um_open_regular(path);
    if (!f) return -1;
    char *buf = malloc((size_t)size + 1);
    if (!buf) { fclose(f); return umbra_error_set("out of memory reading '%s'", path); }
    size_t got = fread(buf, 1, (size_t)size, f);
    int err = ferror(f);
    fclose(f);
    if (err || got != (size_t)size) {
        free(buf);
        if (err) return umbra_error_set("cannot read '%s': %s", path, strerror(errno));
        return umbra_error_set("'%s' is truncated: it shrank to %zu of its %lld bytes while it was being read",
                               path, got, (long long)size);
    }
    buf[size] = '\0';
    *data = buf;
    *len = (size_t)size;
    return 0;
}
