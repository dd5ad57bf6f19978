/* brick.c -- a brick render's set-up (brick.h): what the ray caster needs
 * to take exactly the samples of its own region of a larger volume. */
#include "render/brick.h"
#include "base/error.h"

#include <string.h>

/* Index coordinates are floats in the ray caster: a whole volume below
 * 2^24 voxels per axis keeps every integer exact, and p - offset exact
 * for 0 <= offset <= p (the brick's points share the whole's). */
#define MAX_WHOLE_SIDE (1 << 24)

int um_brick_setup(um_frame *fr, const umbra_render_options *o, const umbra_volume *vol, umbra_volume *whole)
{
    if (o->shadows != UMBRA_SHADOWS_NONE && o->shadows != UMBRA_SHADOWS_LIGHTVOLUME)
        return umbra_error_set("a brick of a distributed render takes --shadows none or lightvolume only (%s "
                               "needs light from the other bricks)", umbra_shadows_name(o->shadows));
    if (o->shadows == UMBRA_SHADOWS_LIGHTVOLUME &&
        (!o->light_exchange || !o->light_exchange->begin || !o->light_exchange->layer))
        return umbra_error_set("a brick of a distributed render with --shadows lightvolume needs the light "
                               "grid's exchange between the bricks (umbra_render_options.light_exchange)");
    if (o->mode != UMBRA_MODE_COMPOSITE)
        return umbra_error_set("a brick of a distributed render takes --mode composite only (its images are "
                               "blended front to back)");
    if (o->classify != UMBRA_CLASSIFY_POST)
        return umbra_error_set("a brick of a distributed render takes --classify post only (a pre-integrated "
                               "segment can span two bricks)");
    if (o->labels)
        return umbra_error_set("a brick of a distributed render draws no label map (it would need the labels' "
                               "brick too)");
    if (o->nchannels || o->color[0] || o->color[1] || o->color[2])
        return umbra_error_set("a brick of a distributed render draws no channels or colour volumes (it would "
                               "need their bricks too)");
    if (o->orientation_marker || o->scalar_bar)
        return umbra_error_set("a brick of a distributed render draws no orientation marker or scalar bar "
                               "(they belong on the composited image)");
    for (int a = 0; a < 3; a++) {
        const int64_t W = o->whole_dims[a], off = o->brick_offset[a], lo = o->own_lo[a], hi = o->own_hi[a];
        if (W < 1 || W > MAX_WHOLE_SIDE)
            return umbra_error_set("the whole volume's size %lld along axis %d is outside 1 .. %d", (long long)W, a,
                                   MAX_WHOLE_SIDE);
        if (off < 0 || off + vol->dims[a] > W)
            return umbra_error_set("the brick (voxels %lld .. %lld along axis %d) is not inside the whole volume's "
                                   "%lld", (long long)off, (long long)(off + vol->dims[a] - 1), a, (long long)W);
        if (lo < 0 || hi < lo || hi > W - 1)
            return umbra_error_set("the own region %lld .. %lld along axis %d is not inside 0 .. %lld",
                                   (long long)lo, (long long)hi, a, (long long)(W - 1));
        const int64_t need_lo = lo > 0 ? lo - 1 : 0, need_hi = hi + 1 < W - 1 ? hi + 1 : W - 1;
        const int empty = lo == hi && hi < W - 1;     /* [lo, lo): no sample */
        if (!empty && (off > need_lo || off + vol->dims[a] - 1 < need_hi))
            return umbra_error_set("the brick (voxels %lld .. %lld along axis %d) must hold its own region and a "
                                   "voxel more each side, %lld .. %lld", (long long)off,
                                   (long long)(off + vol->dims[a] - 1), a, (long long)need_lo, (long long)need_hi);
    }
    *whole = *vol;
    whole->data = NULL;
    memset(&fr->brick, 0, sizeof fr->brick);
    fr->brick.on = 1;
    fr->brick.whole = whole;
    for (int a = 0; a < 3; a++) {
        whole->dims[a] = o->whole_dims[a];
        fr->brick.hi[a] = (float)(o->whole_dims[a] - 1);
        fr->brick.off[a] = (float)o->brick_offset[a];
        fr->brick.lo[a] = (float)o->own_lo[a];
        fr->brick.own_hi[a] = (float)o->own_hi[a];
        fr->brick.closed[a] = o->own_hi[a] == o->whole_dims[a] - 1;
    }
    return 0;
}
