/* fuzz_common.h -- what the fuzz targets share: a private scratch folder
 * (on tmpfs when there is one) where each input is written as a file, for
 * the readers that take paths, and a fixed set of small data files that
 * detached headers (.nhdr, .mhd, .vvd, .dat, .hdr) may point at.
 *
 * Fixed data files, made once in the scratch folder:
 *   d.raw            4096 bytes 0, 1, 2, ... 255, 0, 1, ...
 *   d.raw.gz         the same, gzip-compressed
 *   s0.raw .. s7.raw 512 bytes each (slices for LIST / pattern headers)
 *   in.img           4096 bytes (the image file of a NIfTI .hdr/.img pair)
 * Seeds (make_corpus.py) name these files; the fuzzer may rename them. */
#ifndef UMBRA_FUZZ_COMMON_H
#define UMBRA_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The scratch folder (created on first use, removed at exit). */
const char *fuzz_dir(void);
/* Write data to fuzz_dir()/name (replacing it); returns the full path in a
 * static buffer, or NULL (then the target returns without testing). */
const char *fuzz_write(const char *name, const uint8_t *data, size_t size);
/* Inputs that stand for several files (a TIFF stack, a DICOM series)
 * separate them with this line. */
#define FUZZ_NEXT_FILE "\n--umbra-fuzz-next-file--\n"
/* Write the parts of data (split at FUZZ_NEXT_FILE, at most 8) as
 * fuzz_dir()/sub/0.ext, 1.ext, ... in a folder emptied first; returns the
 * folder's path (static buffer) or NULL; *nfiles gets the count. */
const char *fuzz_write_folder(const char *sub, const char *ext, const uint8_t *data, size_t size, int *nfiles);
/* Remove fuzz_dir()/name if it exists. */
void fuzz_remove(const char *name);
/* 1 if the input contains the string s. */
int fuzz_contains(const uint8_t *data, size_t size, const char *s);
/* Load path with the default options (quietly) and free the volume; also
 * samples it a little when it loaded, so that a volume whose fields lie
 * (dims vs data) is caught here rather than in a renderer. Data refused
 * for its components is loaded again as their magnitude and as
 * component 1. */
void fuzz_load(const char *path);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#ifdef __cplusplus
}
#endif
#endif
