/* files.c -- reading whole files, and writing outputs through a temporary
 * file and a rename, so that an existing output is never left half-written. */
#define _GNU_SOURCE
#include "files.h"
#include "mem.h"
#include "umbra.h"

#include <stdio.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *umbra_file_kind(unsigned mode)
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
int64_t umbra_file_size(const char *path)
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
        umbra_error_set("'%s' is %s, not a regular file", path, umbra_file_kind(st.st_mode));
        return -1;
    }
    return (int64_t)st.st_size;
}

FILE *umbra_open_regular(const char *path)
{
    /* O_NONBLOCK: opening a FIFO must not wait for a writer (it is
     * refused just after); a regular file ignores the flag. */
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) { umbra_error_set("cannot open '%s': %s", path, strerror(errno)); return NULL; }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        if (umbra_file_size(path) >= 0) umbra_error_set("'%s' is not a regular file", path);
        return NULL;
    }
    int flags = fcntl(fd, F_GETFL);
    if (flags >= 0) fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    FILE *f = fdopen(fd, "rb");
    if (!f) { close(fd); umbra_error_set("cannot open '%s': %s", path, strerror(errno)); }
    return f;
}

int umbra_read_file(const char *path, uint64_t limit, char **data, size_t *len)
{
    int64_t size = umbra_file_size(path);
    if (size < 0) return -1;
    if (limit && (uint64_t)size > limit)
        return umbra_error_set("'%s' is %lld bytes, more than the %llu this kind of file may have",
                               path, (long long)size, (unsigned long long)limit);
    if (umbra_check_alloc((uint64_t)size + 1, path)) return -1;
    FILE *f = umbra_open_regular(path);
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

/* ---- temporary files, removed on failure (and by signal handlers) ---- */

enum { MAX_OPEN_TMP = 16 };
static char *open_tmp[MAX_OPEN_TMP];
static pthread_mutex_t tmp_mu = PTHREAD_MUTEX_INITIALIZER;

static void tmp_register(char *name, int add)
{
    pthread_mutex_lock(&tmp_mu);
    for (int i = 0; i < MAX_OPEN_TMP; i++) {
        if (add && !open_tmp[i]) { open_tmp[i] = name; break; }
        if (!add && open_tmp[i] == name) { open_tmp[i] = NULL; break; }
    }
    pthread_mutex_unlock(&tmp_mu);
}

void umbra_atomic_cleanup_all(void)
{
    /* Async-signal-safe: unlink only, no locks. */
    for (int i = 0; i < MAX_OPEN_TMP; i++)
        if (open_tmp[i]) unlink(open_tmp[i]);
}

int umbra_atomic_open(umbra_atomic_file *af, const char *path)
{
    memset(af, 0, sizeof *af);
    size_t n = strlen(path) + 16;
    af->tmp = malloc(n);
    af->path = strdup(path);
    if (!af->tmp || !af->path) { free(af->tmp); free(af->path); return umbra_error_set("out of memory"); }
    snprintf(af->tmp, n, "%s.tmp-XXXXXX", path);
    int fd = mkstemp(af->tmp);
    if (fd < 0) {
        umbra_error_set("cannot write '%s': %s", path, strerror(errno));
        free(af->tmp); free(af->path);
        return -1;
    }
    tmp_register(af->tmp, 1);
    /* mkstemp makes the file private; give it the mode a new file would
     * have (or the mode of the file it replaces). */
    struct stat st;
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, stat(path, &st) == 0 ? (st.st_mode & 07777) : (0666 & ~mask));
    af->f = fdopen(fd, "wb");
    if (!af->f) {
        close(fd);
        umbra_atomic_abort(af);
        return umbra_error_set("cannot write '%s': %s", path, strerror(errno));
    }
    return 0;
}

void umbra_atomic_abort(umbra_atomic_file *af)
{
    if (af->f) fclose(af->f);
    if (af->tmp) { unlink(af->tmp); tmp_register(af->tmp, 0); }
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
}

int umbra_atomic_commit(umbra_atomic_file *af)
{
    int bad = ferror(af->f);
    if (fflush(af->f) != 0) bad = 1;
    if (fsync(fileno(af->f)) != 0 && errno != EINVAL) bad = 1;
    if (fclose(af->f) != 0) bad = 1;
    af->f = NULL;
    if (bad) {
        umbra_error_set("cannot write '%s': %s", af->path, strerror(errno ? errno : EIO));
        umbra_atomic_abort(af);
        return -1;
    }
    if (rename(af->tmp, af->path) != 0) {
        umbra_error_set("cannot replace '%s': %s", af->path, strerror(errno));
        umbra_atomic_abort(af);
        return -1;
    }
    tmp_register(af->tmp, 0);
    free(af->tmp);
    free(af->path);
    memset(af, 0, sizeof *af);
    return 0;
}

