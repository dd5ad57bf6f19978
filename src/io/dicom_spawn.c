/* dicom_spawn.c -- um_read_dicom: runs the DICOM reader program on the
 * series (dicom.cpp, see dicom_wire.h for why it is a program of its own)
 * and reads its answer. */
#include "base/error.h"
#include "base/sys.h"
#include "io/io.h"
#include "dicom_wire.h"
#include "umbra.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

/* Where the build put the reader (CMake defines it). */
#ifndef UMBRA_DICOM_READER_PATH
#define UMBRA_DICOM_READER_PATH "umbra_dicom_reader"
#endif

enum { READER_PATH_MAX = PATH_MAX + 32 };

/* 1 all read, 0 end of file before any byte, -1 error or short. */
static int read_all(int fd, void *data, size_t n)
{
    char *p = data;
    size_t done = 0;
    while (done < n) {
        ssize_t r = read(fd, p + done, n - done > (1u << 30) ? (1u << 30) : n - done);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) return -1;
        if (r == 0) return done ? -1 : 0;
        done += (size_t)r;
    }
    return 1;
}

/* The reader's frames: warnings printed (unless quiet), the volume, or its
 * error message set. *answered: a volume or an error came. */
static umbra_volume *receive(int fd, const char *path, const umbra_load_options *opt, int *answered)
{
    umbra_volume *vol = NULL;
    char *text = NULL;
    for (;;) {
        char kind;
        uint64_t len;
        if (read_all(fd, &kind, 1) != 1 || read_all(fd, &len, sizeof len) != 1) break;
        if (kind == 'W' || kind == 'E') {
            if (len > DICOM_WIRE_TEXT_MAX) break;
            if (!text && !(text = malloc(DICOM_WIRE_TEXT_MAX + 1))) break;
            if (len && read_all(fd, text, (size_t)len) != 1) break;
            text[len] = '\0';
            if (kind == 'W') {
                if (!opt->quiet) fprintf(stderr, "umbra: warning: %s\n", text);
                continue;
            }
            umbra_error_set("%s", text);
            *answered = 1;
        } else if (kind == 'V' && !vol) {
            dicom_wire_header h;
            if (len < sizeof h || read_all(fd, &h, sizeof h) != 1) break;
            if (h.type < 0 || h.type >= UMBRA_TYPE_COUNT) break;
            int64_t bytes = um_io_volume_bytes(path, h.dims, (umbra_type)h.type);
            if (bytes < 0 || len - sizeof h != (uint64_t)bytes) break;
            if (!(vol = umbra_volume_new((umbra_type)h.type, h.dims))) {
                um_error_prefix(path);
                *answered = 1;
                break;
            }
            if (read_all(fd, vol->data, (size_t)bytes) != 1) {
                umbra_volume_free(vol);
                vol = NULL;
                break;
            }
            for (int a = 0; a < 3; a++) {
                vol->spacing[a] = h.spacing[a];
                vol->origin[a] = h.origin[a];
                for (int c = 0; c < 3; c++) vol->directions[a][c] = h.directions[3 * a + c];
            }
            um_io_set_space(vol, "LPS", "LPS (DICOM patient)");
            *answered = 1;
        } else {
            break;
        }
    }
    free(text);
    return vol;
}

/* The last line the reader wrote to its standard error (a temporary
 * file, read once it has exited), into out: a sanitizer's SUMMARY line if
 * there is one (its last line only says it is aborting), else the last
 * line that is not empty. */
static void last_stderr_line(FILE *err, char *out, size_t cap)
{
    out[0] = '\0';
    if (!err || fseeko(err, 0, SEEK_END) != 0) return;
    off_t size = ftello(err);
    char buf[4096];
    off_t from = size > (off_t)sizeof buf - 1 ? size - (off_t)sizeof buf + 1 : 0;
    if (size <= 0 || fseeko(err, from, SEEK_SET) != 0) return;
    size_t n = fread(buf, 1, sizeof buf - 1, err);
    buf[n] = '\0';
    const char *best = NULL;
    size_t best_len = 0;
    int best_is_summary = 0;
    for (char *line = buf; line < buf + n;) {
        char *end = memchr(line, '\n', (size_t)(buf + n - line));
        if (!end) end = buf + n;
        size_t len = (size_t)(end - line);
        while (len && (line[len - 1] == '\r' || line[len - 1] == ' ')) len--;
        int summary = !strncmp(line, "SUMMARY:", 8);
        if (len && memchr(line, '\0', len) == NULL && (summary || !best_is_summary)) {
            best = line;
            best_len = len;
            best_is_summary = summary;
        }
        line = end + 1;
    }
    if (best) snprintf(out, cap, "%.*s", (int)(best_len > 300 ? 300 : best_len), best);
}

/* A signal's name, for the message. */
static const char *signal_name(int sig)
{
    switch (sig) {
    case SIGABRT: return "SIGABRT, an assertion or abort";
    case SIGSEGV: return "SIGSEGV, a bad memory access";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGKILL: return "SIGKILL";
    case SIGTERM: return "SIGTERM";
    default: return "a signal";
    }
}

/* The message for a reader that stopped without an answer: what it did
 * (its exit status or the signal that ended it) and its last word. */
static void set_no_answer(const char *path, const char *reader, int status, FILE *err)
{
    char last[512], said[560] = "";
    last_stderr_line(err, last, sizeof last);
    if (last[0]) snprintf(said, sizeof said, "; its last message: %s", last);
    if (WIFSIGNALED(status))
        umbra_error_set("'%s': the DICOM reader (GDCM) was killed by signal %d (%s) reading the series: "
                        "one of its files is malformed%s", path, WTERMSIG(status), signal_name(WTERMSIG(status)), said);
    else if (WIFEXITED(status))
        umbra_error_set("'%s': the DICOM reader %s exited with status %d without an answer%s", path, reader,
                        WEXITSTATUS(status), said);
    else
        umbra_error_set("'%s': the DICOM reader %s stopped without an answer%s", path, reader, said);
}

umbra_volume *um_read_dicom(const char *path, const umbra_load_options *opt)
{
    char reader[READER_PATH_MAX];
    um_find_program("UMBRA_DICOM_READER", "umbra_dicom_reader", UMBRA_DICOM_READER_PATH, reader, sizeof reader);
    char quiet[2] = {opt->quiet ? '1' : '0', '\0'}, have_spacing[2] = {opt->have_spacing ? '1' : '0', '\0'};
    char *argv[] = {reader, (char *)path, quiet, have_spacing, NULL};

    int fds[2];
    if (pipe(fds) != 0) {
        umbra_error_set("'%s': cannot start the DICOM reader: %s", path, strerror(errno));
        return NULL;
    }
    /* The reader's standard error goes to a temporary file, not a pipe
     * (a full pipe that nobody reads while the frames are read would
     * stall it), so that a crash's last words can be quoted. */
    FILE *err = tmpfile();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    if (err) posix_spawn_file_actions_adddup2(&fa, fileno(err), STDERR_FILENO);
    else posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    fflush(stdout);
    fflush(stderr);
    pid_t pid;
    int rc = posix_spawn(&pid, reader, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    if (rc != 0) {
        close(fds[0]);
        if (err) fclose(err);
        umbra_error_set("'%s': cannot run the DICOM reader %s: %s (build it, or set UMBRA_DICOM_READER to its path)",
                        path, reader, strerror(rc));
        return NULL;
    }
    int answered = 0;
    umbra_volume *vol = receive(fds[0], path, opt, &answered);
    close(fds[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (!answered) set_no_answer(path, reader, status, err);
    if (err) fclose(err);
    return vol;
}
