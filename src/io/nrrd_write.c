/* nrrd_write.c -- write a volume as an attached NRRD through Teem.
 *
 * Raw encoding in the host's byte order (the header says which), the type
 * kept, and the geometry as "space: left-posterior-superior" for a volume
 * in LPS (else "space dimension: 3"), "space directions" (each
 * axis' unit direction times its spacing) and "space origin" (the world
 * position of voxel 0), which Teem, 3D Slicer, ITK and ParaView read. The
 * file is written to a temporary name beside path and renamed, so an
 * existing file is never left half-written. */
#include "base/atomic.h"
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <teem/nrrd.h>

static int nrrd_type(umbra_type t)
{
    switch (t) {
    case UMBRA_UINT8: return nrrdTypeUChar;
    case UMBRA_INT8: return nrrdTypeChar;
    case UMBRA_UINT16: return nrrdTypeUShort;
    case UMBRA_INT16: return nrrdTypeShort;
    case UMBRA_UINT32: return nrrdTypeUInt;
    case UMBRA_INT32: return nrrdTypeInt;
    case UMBRA_FLOAT32: return nrrdTypeFloat;
    case UMBRA_FLOAT64: return nrrdTypeDouble;
    default: return nrrdTypeUnknown;
    }
}

/* Teem's message (biff), reduced to its last line, as umbra's error. */
static int teem_error(const char *path)
{
    char *err = biffGetDone(NRRD);
    char msg[512] = "Teem failed";
    if (err) {
        size_t n = strlen(err);
        while (n && (err[n - 1] == '\n' || err[n - 1] == ' ')) err[--n] = '\0';
        const char *last = strrchr(err, '\n');
        last = last ? last + 1 : err;
        while (*last == ' ' || *last == '[') last++;
        snprintf(msg, sizeof msg, "%s", last);
        free(err);
    }
    return umbra_error_set("cannot write '%s': %s", path, msg);
}

int umbra_volume_save_nrrd(const umbra_volume *vol, const char *path)
{
    int type = nrrd_type(vol->type);
    if (type == nrrdTypeUnknown) return umbra_error_set("cannot write '%s': invalid voxel type", path);
    for (int a = 0; a < 3; a++) {
        if (vol->dims[a] < 1) return umbra_error_set("cannot write '%s': dimension %c is %lld", path, "xyz"[a], (long long)vol->dims[a]);
        if (!(vol->spacing[a] > 0) || !isfinite(vol->spacing[a]) || !isfinite(vol->origin[a]))
            return umbra_error_set("cannot write '%s': the spacing or origin is not finite and positive", path);
    }
    pthread_mutex_lock(&um_teem_lock);
    Nrrd *n = nrrdNew();
    NrrdIoState *nio = nrrdIoStateNew();
    if (!n || !nio) {
        nrrdNix(n);
        nrrdIoStateNix(nio);
        pthread_mutex_unlock(&um_teem_lock);
        return umbra_error_set("out of memory writing '%s'", path);
    }
    int rc = -1;
    size_t size[3] = {(size_t)vol->dims[0], (size_t)vol->dims[1], (size_t)vol->dims[2]};
    um_atomic_file af;
    /* A volume in LPS says so (its matrix is in it); one without a space
     * gives only the space's dimension, as its source did. */
    if (nrrdWrap_nva(n, vol->data, type, 3, size) ||
        (vol->space == UMBRA_SPACE_LPS ? nrrdSpaceSet(n, nrrdSpaceLeftPosteriorSuperior) : nrrdSpaceDimensionSet(n, 3))) {
        teem_error(path);
        goto done;
    }
    double origin[NRRD_SPACE_DIM_MAX] = {vol->origin[0], vol->origin[1], vol->origin[2]};
    if (nrrdSpaceOriginSet(n, origin)) { teem_error(path); goto done; }
    for (int a = 0; a < 3; a++) {
        for (int r = 0; r < 3; r++) n->axis[a].spaceDirection[r] = vol->directions[r][a] * vol->spacing[a];
        n->axis[a].kind = nrrdKindDomain;
    }
    nio->format = nrrdFormatNRRD;
    nio->encoding = nrrdEncodingRaw;
    nio->endian = airMyEndian();
    nio->detachedHeader = AIR_FALSE;
    if (um_atomic_open(&af, path)) goto done;
    if (nrrdWrite(af.f, n, nio)) {
        teem_error(path);
        um_atomic_abort(&af);
        goto done;
    }
    rc = um_atomic_commit(&af);
done:
    nrrdIoStateNix(nio);
    nrrdNix(n);     /* the data belong to vol */
    pthread_mutex_unlock(&um_teem_lock);
    return rc;
}
