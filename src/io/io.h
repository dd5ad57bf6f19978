/* io.h -- the volume readers (one file per format) and what they share. */
#ifndef UMBRA_IO_H
#define UMBRA_IO_H

#include "umbra.h"
#include "base/files.h"
#include <stdio.h>

/* Each reader returns a volume with dims, type, spacing, origin and data
 * set (no statistics), or NULL with a message that names the file. */
umbra_volume *um_read_raw(const char *path, const umbra_load_options *opt);
umbra_volume *um_read_nrrd(const char *path, const umbra_load_options *opt);
umbra_volume *um_read_mhd(const char *path, const umbra_load_options *opt);
/* NIfTI-1/-2 (.nii, .nii.gz, .hdr/.img) through niftilib (nifti.c). */
umbra_volume *um_read_nifti(const char *path, const umbra_load_options *opt);
/* VTK XML ImageData .vti (vti.c) and legacy STRUCTURED_POINTS .vtk (vtk.c). */
umbra_volume *um_read_vti(const char *path, const umbra_load_options *opt);
umbra_volume *um_read_vtk(const char *path, const umbra_load_options *opt);
/* A DICOM series through GDCM: path is a folder or any one file of the
 * series. um_read_dicom (dicom_spawn.c) runs the reader program, whose
 * um_dicom_serve (dicom.cpp) reads the series and answers on fd (see
 * dicom_wire.h); it does not return. */
umbra_volume *um_read_dicom(const char *path, const umbra_load_options *opt);
void um_dicom_serve(int fd, const char *path, const umbra_load_options *opt);
/* A multi-page TIFF, or a folder of TIFFs in natural name order (tiff.c). */
umbra_volume *um_read_tiff(const char *path, const umbra_load_options *opt);
/* Number of .tif/.tiff files directly in folder path (0 if none or unreadable). */
int um_tiff_folder_count(const char *path);
/* Voreen .vvd (XML) and Voreen/Inviwo-style .dat text headers (vvd.c, dat.c). */
umbra_volume *um_read_vvd(const char *path, const umbra_load_options *opt);
umbra_volume *um_read_dat(const char *path, const umbra_load_options *opt);

/* 1 if the file has the DICOM "DICM" magic at byte 128, else 0. */
int um_is_dicom_file(const char *path);
int um_is_dicom_magic(const unsigned char *head, size_t n);

/* A format umbra reads (readers.c): the table umbra_volume_load walks,
 * ended by a row whose name is NULL. A file goes to the first reader one
 * of whose endings its name has, else to the first whose magic accepts
 * its first UM_MAGIC_BYTES bytes (magic NULL: by name only). */
enum { UM_MAGIC_BYTES = 352 };
typedef struct {
    const char *name;
    const char *const *endings;
    int (*magic)(const unsigned char *head, size_t n);
    umbra_volume *(*read)(const char *path, const umbra_load_options *opt);
} um_reader;
extern const um_reader um_readers[];

/* Teem keeps its error messages (biff) and settings in globals: every use
 * of Teem holds this lock (nrrd.c, nrrd_write.c). */
#include <pthread.h>
extern pthread_mutex_t um_teem_lock;

/* um_file_size for the data file `path` of a header: the message names both. */
int64_t um_io_data_file_size(const char *header, const char *path);
/* Put "'header': " before the pending message (about a file the header
 * names); returns -1. */
int um_io_blame(const char *header);

/* Check dims (each >= 1, product * type size without overflow) and return
 * the byte count; -1 with a message naming 'path' otherwise. */
int64_t um_io_volume_bytes(const char *path, const int64_t dims[3], umbra_type type);

/* Read exactly n bytes at offset from an open file into buf; message names
 * path (truncated file, read error). */
int um_io_read_exact(FILE *f, const char *path, int64_t offset, void *buf, size_t n);

/* Inflate a zlib or gzip stream (detected) of in_len bytes into out, which
 * must receive exactly out_len bytes. Extra input after the stream's end is
 * ignored; a short or corrupt stream is an error naming path. */
int um_io_inflate(const char *path, const void *in, size_t in_len, void *out, size_t out_len);

/* ---- box.c: one box of a volume (umbra_volume_load_box) ----
 * The thread's pending request while umbra_volume_load_box runs (else
 * NULL). A reader of raw-encoded data reads through um_io_read_volume,
 * which, with a request not yet done, asks its callback for the box once
 * the dims are known, reads only the box's rows into a volume of the box's
 * dims and marks the request done; other readers return the whole volume
 * and umbra_volume_load_box cuts the box out. */
typedef struct {
    void (*fn)(void *user, const int64_t dims[3], int64_t lo[3], int64_t hi[3]);
    void *user;
    int done;
    int64_t whole[3], lo[3], hi[3];
} um_io_box;
um_io_box *um_io_box_pending(void);        /* the thread's request, NULL when none */
void um_io_box_set(um_io_box *request);
/* dims x type at byte offset of the open file f (path: in messages),
 * big-endian data swapped on a little-endian host and the reverse: the
 * whole volume, or the request's box (see above). NULL with a message. */
umbra_volume *um_io_read_volume(FILE *f, const char *path, int64_t offset, const int64_t dims[3], umbra_type type,
                                int big_endian);
/* Ask the request's callback for the box of dims and check it is inside
 * (message naming path otherwise); sets b->whole, lo, hi. */
int um_io_box_choose(um_io_box *b, const char *path, const int64_t dims[3]);

/* ---- inflate_box.c: the request's box from a compressed stream ----
 * The pending request's box (um_io_box_pending, not done) of dims x type,
 * streamed out of the zlib or gzip stream (detected) that starts at byte
 * offset of the open file f and runs len bytes (-1: to the file's end):
 * `skip` inflated bytes come before the first voxel (a .nii.gz's header),
 * then the voxels, x fastest. Inflation goes through a fixed-size buffer,
 * the box's rows are copied out, and it stops after the box's last row,
 * so memory is the box plus ~1.3 MiB whatever the volume's size. With
 * members, a gzip member that ends early is followed by the next (as
 * gzread does); otherwise the stream's end is the data's end. Data before
 * the box's end that is short or corrupt is an error naming path; what
 * follows the box is not inflated, so it is not checked either. Byte
 * order as um_io_read_volume; marks the request done. */
umbra_volume *um_io_inflate_box(FILE *f, const char *path, int64_t offset, int64_t len, int64_t skip,
                                const int64_t dims[3], umbra_type type, int big_endian, int members);

/* ---- helpers.c ---- */
/* name resolved against the folder of header (unless name is absolute);
 * malloc'd, NULL with a message on failure. */
char *um_io_sibling_path(const char *header, const char *name);
/* A headerless data file that a header describes: dims and type checked,
 * the file must hold offset + the volume's bytes (more is a warning unless
 * quiet), big-endian data swapped. Messages name 'header' and data_path. */
umbra_volume *um_io_read_raw_file(const char *header, const char *data_path, int64_t offset,
                                     const int64_t dims[3], umbra_type type, int big_endian,
                                     int quiet);
/* The whole of a non-empty regular file in memory (read, NUL-terminated,
 * freed by um_io_unmap). */
int um_io_map_file(const char *path, const char **map, size_t *size);
void um_io_unmap(const char *map, size_t size);
/* Exactly n finite numbers in s, separated by white space (and, with
 * commas, by commas too): 0, or -1 for anything else. */
int um_io_parse_numbers(const char *s, double *out, int n, int commas);
/* Store value x as one value of type t at dst; -1 if t cannot hold it
 * exactly (integer types: not an integer, or out of range). */
int um_io_store_value(umbra_type t, double x, void *dst);
/* Convert a volume to float32 with v*slope + inter; frees the input. */
umbra_volume *um_io_rescale_float(umbra_volume *vol, double slope, double inter, const char *path);
/* Make direction columns unit length; a zero or non-finite column makes the
 * whole matrix identity (returns -1 then, 0 otherwise). */
int um_io_normalize_directions(double dir[3][3]);
/* The file's matrix is in the anatomical space whose axes point towards
 * code's letters ("RAS": +x right, +y anterior, +z superior; "LPS", "LAS",
 * ...): negate the origin's and the directions' rows that point the other
 * way from LPS, set vol->space to LPS and vol->file_space to file_space
 * (the file's own name for it). Call it once the origin and directions are
 * set, before any override of the origin. */
void um_io_set_space(umbra_volume *vol, const char *code, const char *file_space);

/* ---- components.c ----
 * A multi-component array (ncomp values per voxel, interleaved) is read
 * only when the load options choose what to keep: check gives the one
 * message for ncomp > 1 without --component, or a component it lacks
 * (what names the array: "array 'velocity'"); volume makes the scalar
 * volume (one component in type t, or the magnitude as float32) from
 * src's tuples, each value byte-swapped first with swap. */
int um_io_component_check(const char *path, const char *what, int64_t ncomp, const umbra_load_options *opt);
umbra_volume *um_io_component_volume(const char *path, const void *src, umbra_type t, int64_t ncomp,
                                        const int64_t dims[3], int swap, const umbra_load_options *opt);
/* The same from planar data: component k is the k-th block of the
 * volume's voxels (NRRD's last axis, NIfTI's 5th dimension). */
umbra_volume *um_io_component_planes(const char *path, const void *src, umbra_type t, int64_t ncomp,
                                     const int64_t dims[3], int swap, const umbra_load_options *opt);
/* The bytes of ncomp values of type t per voxel of dims, checked as
 * um_io_volume_bytes checks one (-1 with a message naming path). */
int64_t um_io_tuple_bytes(const char *path, const int64_t dims[3], umbra_type t, int64_t ncomp);
/* The type the load options make of components of type t (float32 for
 * the magnitude). */
umbra_type um_io_component_type(umbra_type t, const umbra_load_options *opt);
/* n voxels reduced into dst (of um_io_component_type): component
 * `component` (-1: the magnitude) of voxel i, whose component k is value
 * i * voxel_stride + k * comp_stride of src (for readers that reduce
 * piece by piece, as TIFF's pages). */
void um_io_component_reduce(const void *src, umbra_type t, int64_t ncomp, int64_t n, int64_t voxel_stride,
                            int64_t comp_stride, int swap, int component, void *dst);

/* ---- base64.c: strict base64 (RFC 4648 alphabet, '=' padding) ----
 * Whitespace is skipped anywhere; any other character outside the alphabet,
 * misplaced padding or non-zero padding bits are errors. A padded quad ends
 * one encoded stream and another may follow directly (VTK encodes a
 * compression header and its blocks as separate streams). */
typedef struct {
    const char *s;          /* text */
    size_t len, pos;        /* length, next character */
    unsigned char carry[3]; /* decoded bytes not yet handed out */
    int ncarry, carry_at;
} um_b64;
void um_b64_init(um_b64 *b, const char *s, size_t len);
/* Decode exactly n bytes into out; -1 (no message) if the text is invalid
 * or ends first: *why says which ("bad character", ...). */
int um_b64_read(um_b64 *b, void *out, size_t n, const char **why);
/* 1 if only whitespace remains (and no decoded byte is left over). */
int um_b64_at_end(const um_b64 *b);

#endif
