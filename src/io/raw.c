/* raw.c -- headerless raw volumes: the layout comes from the options. */
#include "base/atomic.h"
#include "base/error.h"
#include "base/sys.h"
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <errno.h>
#include <string.h>

umbra_volume *um_read_raw(const char *path, const umbra_load_options *opt)
{
    int64_t bytes = um_io_volume_bytes(path, opt->raw_dims, opt->raw_type);
    if (bytes < 0) return NULL;
    int64_t size = um_file_size(path);
    if (size < 0) return NULL;
    if (size < bytes) {
        umbra_error_set("'%s' is truncated: %lld x %lld x %lld %s needs %lld bytes but the file has %lld",
                        path, (long long)opt->raw_dims[0], (long long)opt->raw_dims[1],
                        (long long)opt->raw_dims[2], umbra_type_name(opt->raw_type),
                        (long long)bytes, (long long)size);
        return NULL;
    }
    if (size > bytes && !opt->quiet)
        fprintf(stderr, "umbra: warning: '%s' has %lld bytes after the %lld the volume needs; they are ignored\n",
                path, (long long)(size - bytes), (long long)bytes);
    FILE *f = um_open_regular(path);
    if (!f) return NULL;
    umbra_volume *vol = um_io_read_volume(f, path, 0, opt->raw_dims, opt->raw_type, opt->raw_big_endian);
    fclose(f);
    return vol;
}

int umbra_volume_save_raw(const umbra_volume *vol, const char *path)
{
    if (um_host_is_big_endian())
        return umbra_error_set("writing raw on a big-endian host is not supported");
    um_atomic_file af;
    if (um_atomic_open(&af, path)) return -1;
    size_t n = umbra_volume_bytes(vol);
    if (fwrite(vol->data, 1, n, af.f) != n) {
        umbra_error_set("cannot write '%s': %s", path, strerror(errno));
        um_atomic_abort(&af);
        return -1;
    }
    return um_atomic_commit(&af);
}
