/* components.c -- multi-component arrays (vectors, colours, channels)
 * reduced to the one scalar a volume holds, as the load options ask:
 * one component in its own type, or the Euclidean magnitude as float32. */
#include "base/error.h"
#include "base/mem.h"
#include "base/sys.h"
#include "io/io.h"
#include "umbra.h"

#include <math.h>
#include <string.h>

int um_io_component_check(const char *path, const char *what, int64_t ncomp, const umbra_load_options *opt)
{
    if (ncomp == 1) {
        if (opt->have_component && opt->component > 0)
            return umbra_error_set("'%s': %s has one component; --component %d does not exist", path, what,
                                   opt->component);
        return 0;
    }
    if (!opt->have_component)
        return umbra_error_set("'%s': %s has %lld components; choose one with --component N (0..%lld) or "
                               "--component magnitude", path, what, (long long)ncomp, (long long)ncomp - 1);
    if (opt->component >= ncomp)
        return umbra_error_set("'%s': %s has %lld components; --component %d does not exist (0..%lld)", path,
                               what, (long long)ncomp, opt->component, (long long)ncomp - 1);
    return 0;
}

/* Value i of type t at src, as a double. */
static double value_at(const unsigned char *src, umbra_type t, int64_t i)
{
    const size_t vs = umbra_type_size(t);
    const unsigned char *p = src + (size_t)i * vs;
    switch (t) {
    case UMBRA_UINT8: return *p;
    case UMBRA_INT8: return *(const int8_t *)p;
    case UMBRA_UINT16: { uint16_t v; memcpy(&v, p, 2); return v; }
    case UMBRA_INT16: { int16_t v; memcpy(&v, p, 2); return v; }
    case UMBRA_UINT32: { uint32_t v; memcpy(&v, p, 4); return v; }
    case UMBRA_INT32: { int32_t v; memcpy(&v, p, 4); return v; }
    case UMBRA_FLOAT32: { float v; memcpy(&v, p, 4); return v; }
    case UMBRA_FLOAT64: { double v; memcpy(&v, p, 8); return v; }
    default: return 0;
    }
}

int64_t um_io_tuple_bytes(const char *path, const int64_t dims[3], umbra_type t, int64_t ncomp)
{
    const int64_t bytes = um_io_volume_bytes(path, dims, t);
    if (bytes < 0) return -1;
    uint64_t all;
    if (ncomp < 1 || !um_mul_u64((uint64_t)bytes, (uint64_t)ncomp, &all) || all > (uint64_t)INT64_MAX / 2)
        return umbra_error_set("'%s': %lld x %lld x %lld voxels of %lld %s components are absurdly many bytes", path,
                               (long long)dims[0], (long long)dims[1], (long long)dims[2], (long long)ncomp,
                               umbra_type_name(t));
    return (int64_t)all;
}

umbra_type um_io_component_type(umbra_type t, const umbra_load_options *opt)
{
    return opt->have_component && opt->component < 0 ? UMBRA_FLOAT32 : t;
}

void um_io_component_reduce(const void *src, umbra_type t, int64_t ncomp, int64_t n, int64_t voxel_stride,
                            int64_t comp_stride, int swap, int component, void *dst)
{
    const size_t vs = umbra_type_size(t);
    const int c = ncomp > 1 ? component : 0;
    const unsigned char *s = src;
    unsigned char tuple[8];
    for (int64_t i = 0; i < n; i++) {
        const unsigned char *at = s + (size_t)(i * voxel_stride) * vs;
        if (component >= 0) {
            unsigned char *d = (unsigned char *)dst + (size_t)i * vs;
            memcpy(d, at + (size_t)(c * comp_stride) * vs, vs);
            if (swap) um_swap_bytes(d, 1, vs);
            continue;
        }
        double sum = 0;
        for (int64_t k = 0; k < ncomp; k++) {
            memcpy(tuple, at + (size_t)(k * comp_stride) * vs, vs);
            if (swap) um_swap_bytes(tuple, 1, vs);
            const double x = value_at(tuple, t, 0);
            sum += x * x;
        }
        ((float *)dst)[i] = (float)sqrt(sum);
    }
}

/* The volume of dims from src's values, component k of voxel i at value
 * i * voxel_stride + k * comp_stride. */
static umbra_volume *strided(const char *path, const void *src, umbra_type t, int64_t ncomp, const int64_t dims[3],
                             int64_t voxel_stride, int64_t comp_stride, int swap, const umbra_load_options *opt)
{
    const umbra_type out = um_io_component_type(t, opt);
    if (um_io_volume_bytes(path, dims, out) < 0) return NULL;
    umbra_volume *vol = umbra_volume_new(out, dims);
    if (!vol) { um_error_prefix(path); return NULL; }
    const int comp = opt->have_component ? opt->component : 0;
    um_io_component_reduce(src, t, ncomp, umbra_volume_count(vol), voxel_stride, comp_stride, swap, comp, vol->data);
    return vol;
}

umbra_volume *um_io_component_volume(const char *path, const void *src, umbra_type t, int64_t ncomp,
                                        const int64_t dims[3], int swap, const umbra_load_options *opt)
{
    return strided(path, src, t, ncomp, dims, ncomp, 1, swap, opt);
}

umbra_volume *um_io_component_planes(const char *path, const void *src, umbra_type t, int64_t ncomp,
                                     const int64_t dims[3], int swap, const umbra_load_options *opt)
{
    return strided(path, src, t, ncomp, dims, 1, dims[0] * dims[1] * dims[2], swap, opt);
}
