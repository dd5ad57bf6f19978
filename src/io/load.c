/* load.c -- umbra_volume_load: the reader by options, folder, file name
 * or first bytes (the table in readers.c), then the checks every volume
 * passes and its statistics. */
#include "base/error.h"
#include "base/mem.h"
#include "base/files.h"
#include "data/volume.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <libdeflate.h>
#include <zlib.h>

void umbra_load_options_default(umbra_load_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->raw_type = UMBRA_UINT8;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && !strcasecmp(s + n - m, suffix);
}

/* The first bytes of a file say what some formats are (files named
 * without a known extension, e.g. DICOM slices named by number). */
static int sniff(const char *path, unsigned char *buf, size_t cap)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) return 0;
    FILE *f = um_open_regular(path);
    if (!f) return 0;
    size_t n = fread(buf, 1, cap, f);
    fclose(f);
    return (int)n;
}

int um_is_dicom_file(const char *path)
{
    unsigned char b[132];
    return um_is_dicom_magic(b, (size_t)sniff(path, b, sizeof b));
}

/* The reader of a file: by its name's ending, else by its first bytes;
 * NULL with a message when no reader takes it. */
static const um_reader *reader_for(const char *path)
{
    for (const um_reader *rd = um_readers; rd->name; rd++)
        for (const char *const *e = rd->endings; e && *e; e++)
            if (ends_with(path, *e)) return rd;
    if (ends_with(path, ".raw")) {
        umbra_error_set("'%s' is a headerless raw file: give its layout with --raw NX,NY,NZ,TYPE", path);
        return NULL;
    }
    if (um_file_size(path) < 0) return NULL;
    unsigned char head[UM_MAGIC_BYTES];
    size_t n = (size_t)sniff(path, head, sizeof head);
    for (const um_reader *rd = um_readers; rd->name; rd++)
        if (rd->magic && rd->magic(head, n)) return rd;
    char known[512] = "";
    size_t len = 0;
    for (const um_reader *rd = um_readers; rd->name; rd++)
        for (const char *const *e = rd->endings; e && *e; e++)
            len += (size_t)snprintf(known + len, len < sizeof known ? sizeof known - len : 0, "%s ", *e);
    umbra_error_set("'%s': unknown volume format (umbra reads %sfiles, DICOM files and folders, TIFF folders, "
                    "and raw with --raw)", path, known);
    return NULL;
}

/* DICOM files directly in a folder (by extension or magic). */
static int dicom_folder_count(const char *path)
{
    DIR *d = opendir(path);
    if (!d) return 0;
    int n = 0;
    struct dirent *e;
    size_t pl = strlen(path);
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        if (ends_with(e->d_name, ".dcm") || ends_with(e->d_name, ".dicom") || ends_with(e->d_name, ".ima")) { n++; continue; }
        size_t fl = strlen(e->d_name);
        char *f = malloc(pl + fl + 2);
        if (!f) break;
        snprintf(f, pl + fl + 2, "%s/%s", path, e->d_name);
        n += um_is_dicom_file(f);
        free(f);
    }
    closedir(d);
    return n;
}

/* The renderer works in float: spacings and the volume's extent must be
 * finite floats with room to spare. Spacing is refused below FLT_MIN (a
 * subnormal float step overflows every count derived from it) and the
 * box, origin plus dims * spacing along each axis, must stay within
 * UM_EXTENT_MAX, so that squared lengths of it still fit in a float. */
#define UM_EXTENT_MAX 1e18
static int check_frame(const char *path, const umbra_volume *vol)
{
    for (int a = 0; a < 3; a++) {
        double s = vol->spacing[a], o = vol->origin[a];
        if (!(s > 0) || !isfinite(s))
            return umbra_error_set("'%s': spacing %g along %c is not a positive number", path, s, "xyz"[a]);
        if (s < FLT_MIN)
            return umbra_error_set("'%s': spacing %g along %c is below %g, the smallest the renderer's "
                                   "floats hold at full precision", path, s, "xyz"[a], (double)FLT_MIN);
        if (!isfinite(o)) return umbra_error_set("'%s': the origin is not finite", path);
        double extent = (double)vol->dims[a] * s;
        if (!(extent <= UM_EXTENT_MAX) || !(fabs(o) <= UM_EXTENT_MAX - extent))
            return umbra_error_set("'%s': the volume's extent along %c (origin %g, %lld voxels of spacing %g) "
                                   "reaches beyond %g", path, "xyz"[a], o, (long long)vol->dims[a], s,
                                   UM_EXTENT_MAX);
    }
    return 0;
}

/* The volume of path with its frame checked, no statistics. */
static umbra_volume *load_unsummed(const char *path, const umbra_load_options *opt)
{
    umbra_load_options defaults;
    if (!opt) { umbra_load_options_default(&defaults); opt = &defaults; }
    umbra_volume *vol;
    struct stat st;
    int exists = stat(path, &st) == 0, is_dir = exists && S_ISDIR(st.st_mode);
    /* A FIFO, a device or a socket as the input: refused before any
     * reader opens it (um_file_size says what it is). */
    if (exists && !is_dir && !S_ISREG(st.st_mode) && um_file_size(path) < 0) return NULL;
    if (opt->raw) vol = um_read_raw(path, opt);
    else if (is_dir) {
        /* A folder: a DICOM series, or a TIFF stack if it holds more TIFFs
         * than DICOM files. */
        int tiffs = um_tiff_folder_count(path);
        if (tiffs > 0 && tiffs > dicom_folder_count(path)) vol = um_read_tiff(path, opt);
        else vol = um_read_dicom(path, opt);
    } else {
        const um_reader *rd = reader_for(path);
        if (!rd) return NULL;
        vol = rd->read(path, opt);
    }
    if (!vol) return NULL;
    for (int a = 0; a < 3; a++) {
        if (opt->have_spacing) vol->spacing[a] = opt->spacing[a];
        if (opt->have_origin) vol->origin[a] = opt->origin[a];
    }
    if (check_frame(path, vol)) { umbra_volume_free(vol); return NULL; }
    return vol;
}

umbra_volume *umbra_volume_load(const char *path, const umbra_load_options *opt)
{
    umbra_volume *vol = load_unsummed(path, opt);
    if (vol && um_volume_stats_threads(vol, opt ? opt->threads : 0)) { umbra_volume_free(vol); return NULL; }
    return vol;
}

/* The readers of raw-encoded data read the box alone (um_io_read_volume);
 * from the others' whole volume it is cut out here. */
umbra_volume *umbra_volume_load_box(const char *path, const umbra_load_options *opt,
                                    void (*box)(void *user, const int64_t dims[3], int64_t lo[3], int64_t hi[3]),
                                    void *user, int64_t whole_dims[3], int *read_whole)
{
    um_io_box req = {box, user, 0, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    um_io_box_set(&req);
    umbra_volume *vol = load_unsummed(path, opt);
    um_io_box_set(NULL);
    if (!vol) return NULL;
    if (read_whole) *read_whole = !req.done;
    if (!req.done) {
        /* Read whole: choose the box now and keep only its voxels. */
        box(user, vol->dims, req.lo, req.hi);
        for (int a = 0; a < 3; a++) {
            req.whole[a] = vol->dims[a];
            if (req.lo[a] < 0 || req.hi[a] < req.lo[a] || req.hi[a] >= vol->dims[a]) {
                umbra_volume_free(vol);
                umbra_error_set("'%s': the box %lld .. %lld along %c is not inside the volume's %lld voxels", path,
                                (long long)req.lo[a], (long long)req.hi[a], "xyz"[a], (long long)req.whole[a]);
                return NULL;
            }
        }
        const int64_t bd[3] = {req.hi[0] - req.lo[0] + 1, req.hi[1] - req.lo[1] + 1, req.hi[2] - req.lo[2] + 1};
        umbra_volume *part = umbra_volume_new(vol->type, bd);
        if (!part) { umbra_volume_free(vol); um_error_prefix(path); return NULL; }
        const size_t es = umbra_type_size(vol->type), row = (size_t)bd[0] * es;
        char *dst = part->data;
        for (int64_t z = req.lo[2]; z <= req.hi[2]; z++)
            for (int64_t y = req.lo[1]; y <= req.hi[1]; y++, dst += row)
                memcpy(dst, (const char *)vol->data + (size_t)((z * vol->dims[1] + y) * vol->dims[0] + req.lo[0]) * es,
                       row);
        memcpy(part->spacing, vol->spacing, sizeof part->spacing);
        memcpy(part->origin, vol->origin, sizeof part->origin);
        memcpy(part->directions, vol->directions, sizeof part->directions);
        part->space = vol->space;
        memcpy(part->file_space, vol->file_space, sizeof part->file_space);
        umbra_volume_free(vol);
        vol = part;
    }
    for (int a = 0; a < 3; a++) whole_dims[a] = req.whole[a];
    return vol;
}
