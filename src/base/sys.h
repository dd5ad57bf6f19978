/* sys.h -- the host: time, CPU features, byte order, umbra's helper programs. */
#ifndef UMBRA_BASE_SYS_H
#define UMBRA_BASE_SYS_H

#include <stddef.h>
#include <stdint.h>

double um_now_ms(void);   /* a monotonic clock */
/* This process's peak resident set (VmHWM) in MiB, -1 where unknown. Not
 * getrusage's ru_maxrss: after exec that also counts the parent's. */
double um_peak_rss_mib(void);

/* 1 if the CPU runs the instruction set "avx2" or "avx512" (AVX-512F). */
int um_cpu_has(const char *isa);

/* Byte-swap n values of the given size in place. */
void um_swap_bytes(void *data, int64_t n, size_t size);
int um_host_is_big_endian(void);

/* Where helper program `name` is (the DICOM reader, the viewer: see
 * src/io/dicom_wire.h, tools/viewer/view.h): $env if set, else `name` beside the
 * running program, else (in libumbra.so) in the bin/ of the prefix the
 * library is installed in, else `built` (the path the build gave it) when
 * it exists, else the configured install prefix's bin/, else `built`. */
void um_find_program(const char *env, const char *name, const char *built, char *out, size_t n);

/* 1 in a build with AddressSanitizer or ThreadSanitizer (gcc or clang),
 * whose runtimes reserve terabytes of address space: no address-space
 * limits then (see the DICOM reader). */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UM_UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define UM_UNDER_SANITIZER 1
#endif
#endif
#ifndef UM_UNDER_SANITIZER
#define UM_UNDER_SANITIZER 0
#endif

#endif
