/* atomic.c -- outputs written whole or not at all: through a temporary
 * file beside the target and a rename, so that an existing output is never
 * left half-written, and removed on failure or by the signal handlers. */
#define _GNU_SOURCE
#include "atomic.h"
#include "files.h"
#include "umbra.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>   /* kill: is a temporary file's writer alive */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- temporary files, removed on failure (and by signal handlers) ----
 *
 * An output is written to TARGET.tmp-PID-XXXXXX beside its target and
 * renamed over it, so that it is replaced whole or not at all. That is
 * only right for a regular file (or a name that does not exist yet): a
 * symlink is followed and its target written (the link stays), and a
 * folder, FIFO, socket or device is refused, never replaced by a file. */

enum { MAX_OPEN_TMP = 16, MAX_LINKS = 40 };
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

void um_atomic_cleanup_all(void)
{
    /* Async-signal-safe: unlink only, no locks. */
    for (int i = 0; i < MAX_OPEN_TMP; i++)
        if (open_tmp[i]) unlink(open_tmp[i]);
}

/* dir part of path ("." if none), malloc'd. */
static char *dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash) return strdup(".");
    if (slash == path) return strdup("/");
    return strndup(path, (size_t)(slash - path));
}

/* The contents of symlink path, malloc'd (NULL with errno set). */
static char *read_link(const char *path)
{
    for (size_t cap = 256; cap <= (1u << 20); cap *= 2) {
        char *buf = malloc(cap);
        if (!buf) return NULL;
        ssize_t n = readlink(path, buf, cap);
        if (n < 0) { free(buf); return NULL; }
        if ((size_t)n < cap) { buf[n] = '\0'; return buf; }
        free(buf);
    }
    errno = ENAMETOOLONG;
    return NULL;
}

/* The file that writing to path means: path, or the end of its chain of
 * symlinks (which need not exist yet). Malloc'd; NULL with the error set. */
static char *resolve_target(const char *path)
{
    char *cur = strdup(path);
    for (int hops = 0; cur; hops++) {
        struct stat st;
        if (lstat(cur, &st) != 0 || !S_ISLNK(st.st_mode)) return cur;
        if (hops == MAX_LINKS) { errno = ELOOP; break; }
        char *link = read_link(cur);
        if (!link) break;
        char *next = link;
        if (link[0] != '/') {
            char *dir = dir_of(cur);
            size_t n = dir ? strlen(dir) + strlen(link) + 2 : 0;
            next = dir ? malloc(n) : NULL;
            if (next) snprintf(next, n, "%s/%s", dir, link);
            free(dir);
            free(link);
            if (!next) break;
        }
        free(cur);
        cur = next;
    }
    umbra_error_set("cannot write '%s': %s", path, strerror(errno ? errno : ENOMEM));
    free(cur);
    return NULL;
}

/* 0 if target may be replaced: a regular file, or nothing (yet). */
static int check_replaceable(const char *path, const char *target)
{
    struct stat st;
    if (stat(target, &st) != 0 || S_ISREG(st.st_mode)) return 0;   /* creating it will say why not */
    if (strcmp(path, target))
        return umbra_error_set("cannot write '%s': its target '%s' is %s, and umbra only writes "
                               "regular files", path, target, um_file_kind(st.st_mode));
    return umbra_error_set("cannot write '%s': it is %s, and umbra only writes regular files",
                           path, um_file_kind(st.st_mode));
}

/* A name base.tmp-PID-XXXXXX (mkstemp's six letters and digits): the pid
 * of the writer that made it, or 0 if the name is not one of ours. */
static long tmp_owner(const char *name, const char *base)
{
    size_t nb = strlen(base);
    if (strncmp(name, base, nb) || strncmp(name + nb, ".tmp-", 5)) return 0;
    const char *p = name + nb + 5, *digits = p;
    long pid = 0;
    while (*p >= '0' && *p <= '9' && p - digits < 10) pid = pid * 10 + (*p++ - '0');
    if (p == digits || *p != '-') return 0;
    for (int i = 1; i <= 6; i++)
        if (!isalnum((unsigned char)p[i])) return 0;
    return p[7] == '\0' ? pid : 0;
}

/* Remove the temporary files that writers of target killed before they
 * could (SIGKILL, a crash) left behind: only names of our own pattern,
 * regular files of this user, whose writer's pid is no longer alive. */
static void remove_stale_tmps(const char *target)
{
    char *dir = dir_of(target);
    const char *slash = strrchr(target, '/'), *base = slash ? slash + 1 : target;
    DIR *d = dir ? opendir(dir) : NULL;
    struct dirent *e;
    while (d && (e = readdir(d))) {
        long pid = tmp_owner(e->d_name, base);
        if (pid <= 0 || pid == (long)getpid() || pid > INT_MAX) continue;
        if (kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue;     /* alive (or not ours to ask) */
        struct stat st;
        if (fstatat(dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode) &&
            st.st_uid == geteuid())
            unlinkat(dirfd(d), e->d_name, 0);
    }
    if (d) closedir(d);
    free(dir);
}

/* Create target.tmp-PID-XXXXXX, registered for the signal handlers
 * before it exists: a signal may arrive on any thread at any moment, and
 * unlinking a name with this pid in it that does not exist (yet, or any
 * more) is harmless, as no other process makes such names. */
static int create_tmp(um_atomic_file *af)
{
    size_t n = strlen(af->target) + 40;
    if (!(af->tmp = malloc(n))) return umbra_error_set("out of memory");
    snprintf(af->tmp, n, "%s.tmp-%ld-XXXXXX", af->target, (long)getpid());
    tmp_register(af->tmp, 1);
    int fd = mkstemp(af->tmp);
    int err = errno;
    if (fd < 0) {
        tmp_register(af->tmp, 0);
        free(af->tmp);
        af->tmp = NULL;
        return umbra_error_set("cannot write '%s': %s", af->path, strerror(err));
    }
    return fd;
}

/* 0 if the folder that will hold target exists, is a folder and can take
 * a new file (the temporary one); else the error, naming path. */
static int check_folder(const char *path, const char *target)
{
    char *dir = dir_of(target);
    if (!dir) return umbra_error_set("out of memory");
    struct stat st;
    int rc = 0;
    if (stat(dir, &st) != 0)
        rc = errno == ENOENT ? umbra_error_set("cannot write '%s': the folder '%s' does not exist", path, dir)
                             : umbra_error_set("cannot write '%s': folder '%s': %s", path, dir, strerror(errno));
    else if (!S_ISDIR(st.st_mode))
        rc = umbra_error_set("cannot write '%s': '%s' is not a folder", path, dir);
    else if (access(dir, W_OK | X_OK) != 0)
        rc = umbra_error_set("cannot write '%s': the folder '%s' is not writable (%s)", path, dir, strerror(errno));
    free(dir);
    return rc;
}

/* The checks of um_atomic_open, on the resolved target: replaceable, and
 * in a folder that can take the temporary file. */
static int check_target(const char *path, const char *target)
{
    return check_replaceable(path, target) || check_folder(path, target) ? -1 : 0;
}

int um_atomic_check(const char *path)
{
    char *target = resolve_target(path);
    if (!target) return -1;
    int rc = check_target(path, target);
    free(target);
    return rc;
}

int um_atomic_open(um_atomic_file *af, const char *path)
{
    memset(af, 0, sizeof *af);
    if (!(af->path = strdup(path))) return umbra_error_set("out of memory");
    if (!(af->target = resolve_target(path)) || check_target(path, af->target)) {
        um_atomic_abort(af);
        return -1;
    }
    remove_stale_tmps(af->target);
    int fd = create_tmp(af);
    if (fd < 0) { um_atomic_abort(af); return -1; }
    /* mkstemp makes the file private; give it the mode a new file would
     * have (or the mode of the file it replaces). */
    struct stat st;
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, stat(af->target, &st) == 0 ? (st.st_mode & 07777) : (0666 & ~mask));
    af->f = fdopen(fd, "wb");
    if (!af->f) {
        int err = errno;
        close(fd);
        um_atomic_abort(af);
        return umbra_error_set("cannot write '%s': %s", path, strerror(err));
    }
    return 0;
}

static void atomic_free(um_atomic_file *af)
{
    free(af->tmp);
    free(af->target);
    free(af->path);
    memset(af, 0, sizeof *af);
}

void um_atomic_abort(um_atomic_file *af)
{
    if (af->f) fclose(af->f);
    if (af->tmp) { unlink(af->tmp); tmp_register(af->tmp, 0); }
    atomic_free(af);
}

int um_atomic_commit(um_atomic_file *af)
{
    int bad = ferror(af->f);
    errno = 0;
    if (fflush(af->f) != 0) bad = 1;
    if (fsync(fileno(af->f)) != 0 && errno != EINVAL) bad = 1;
    if (fclose(af->f) != 0) bad = 1;
    af->f = NULL;
    if (bad) {
        umbra_error_set("cannot write '%s': %s", af->path, strerror(errno ? errno : EIO));
        um_atomic_abort(af);
        return -1;
    }
    /* What was a regular file when the write began may not be one now. */
    if (check_replaceable(af->path, af->target)) { um_atomic_abort(af); return -1; }
    int moved = rename(af->tmp, af->target) == 0, err = errno;
    if (moved) tmp_register(af->tmp, 0);
    if (!moved) {
        umbra_error_set("cannot replace '%s': %s", af->path, strerror(err));
        um_atomic_abort(af);
        return -1;
    }
    atomic_free(af);
    return 0;
}
