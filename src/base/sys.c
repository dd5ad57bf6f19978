/* sys.c -- the host: time, CPU count and features, byte order, where
 * umbra's helper programs are. */
#define _GNU_SOURCE
#include "sys.h"
#include "umbra.h"

#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double um_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

int umbra_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : (int)n;
}

int um_host_is_big_endian(void)
{
    const uint16_t one = 1;
    return *(const uint8_t *)&one == 0;
}

void um_swap_bytes(void *data, int64_t n, size_t size)
{
    uint8_t *p = data;
    if (size < 2) return;
    for (int64_t i = 0; i < n; i++, p += size)
        for (size_t a = 0, b = size - 1; a < b; a++, b--) {
            uint8_t t = p[a]; p[a] = p[b]; p[b] = t;
        }
}

int um_cpu_has(const char *isa)
{
#if defined(__x86_64__) || defined(__i386__)
    if (!strcmp(isa, "avx512")) return __builtin_cpu_supports("avx512f");
    if (!strcmp(isa, "avx2")) return __builtin_cpu_supports("avx2");
#endif
    (void)isa;
    return 0;
}

/* The folder of the file `path` names, in place; 0 if it has none. */
static int dir_of(char *path)
{
    char *slash = strrchr(path, '/');
    if (!slash) return 0;
    *slash = '\0';
    return 1;
}

void um_find_program(const char *env, const char *name, const char *built, char *out, size_t n)
{
    const char *e = getenv(env);
    if (e && *e) {
        snprintf(out, n, "%s", e);
        return;
    }
    char exe[4096];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    int have_exe = len > 0 && (exe[len] = '\0', dir_of(exe));
    if (have_exe) {
        snprintf(out, n, "%s/%s", exe, name);
        if (access(out, X_OK) == 0) return;
    }
#ifdef UMBRA_LIBDIR_TO_BINDIR
    /* The install layout: libumbra.so in lib/, the programs in bin/ of the
     * same prefix, wherever it was installed to. (Linked statically, the
     * object holding this function is the program: skipped.) */
    Dl_info info;
    char lib[4096];
    if (dladdr((void *)um_find_program, &info) && info.dli_fname && info.dli_fname[0] == '/') {
        snprintf(lib, sizeof lib, "%s", info.dli_fname);
        if (dir_of(lib) && !(have_exe && !strcmp(lib, exe))) {
            snprintf(out, n, "%s/%s/%s", lib, UMBRA_LIBDIR_TO_BINDIR, name);
            if (access(out, X_OK) == 0) return;
        }
    }
#endif
#ifdef UMBRA_INSTALL_BINDIR
    /* The build tree's program when it is there (in-tree runs), else the
     * configured install prefix's. */
    if (access(built, X_OK) != 0) {
        snprintf(out, n, "%s/%s", UMBRA_INSTALL_BINDIR, name);
        if (access(out, X_OK) == 0) return;
    }
#endif
    snprintf(out, n, "%s", built);
}

double um_peak_rss_mib(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "VmHWM:", 6)) kb = strtod(line + 6, NULL);
    if (f) fclose(f);
    return kb < 0 ? -1 : kb / 1024.0;
}
