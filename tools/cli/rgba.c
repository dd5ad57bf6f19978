/* rgba.c -- --rgba: the colour volumes and the opacity's volume (rgba.h). */
#include "rgba.h"
#include "fail.h"

#include <stdio.h>
#include <string.h>

static umbra_volume *component(const um_cli *c, int k)
{
    umbra_load_options lo = c->load;
    lo.have_component = 1;
    lo.component = k;
    lo.quiet = 1;
    return umbra_volume_load(c->input, &lo);
}

/* A float volume of vol's grid and placement, filled voxel by voxel. */
static umbra_volume *derived(const umbra_volume *like)
{
    umbra_volume *v = umbra_volume_new(UMBRA_FLOAT32, like->dims);
    if (!v) return NULL;
    memcpy(v->spacing, like->spacing, sizeof v->spacing);
    memcpy(v->origin, like->origin, sizeof v->origin);
    memcpy(v->directions, like->directions, sizeof v->directions);
    v->space = like->space;
    return v;
}

umbra_volume *um_cli_load_rgba(um_cli *c, um_cli_channels *ch)
{
    memset(ch, 0, sizeof *ch);
    for (int k = 0; k < 3; k++)
        if (!(ch->vol[1 + k] = component(c, k))) {
            um_cli_fail("--rgba: '%s' has no component %d (%s): it takes 3 or 4 components", c->input, k,
                        umbra_error());
            return NULL;
        }
    umbra_volume *a = component(c, 3), *extra = a ? component(c, 4) : NULL;
    if (extra) {
        umbra_volume_free(extra);
        umbra_volume_free(a);
        um_cli_fail("--rgba: '%s' has more than 4 components: it takes 3 (RGB) or 4 (RGBA)", c->input);
        return NULL;
    }
    const umbra_volume *r = ch->vol[1], *g = ch->vol[2], *b = ch->vol[3];
    if (r->type != UMBRA_UINT8 && r->type != UMBRA_FLOAT32 && r->type != UMBRA_FLOAT64) {
        umbra_volume_free(a);
        um_cli_fail("--rgba: '%s' holds %s components; colours are uint8 (0..255) or float (0..1)", c->input,
                    umbra_type_name(r->type));
        return NULL;
    }
    umbra_volume *out = derived(r);
    if (!out) { umbra_volume_free(a); um_cli_fail("%s", umbra_error()); return NULL; }
    const int64_t n = r->dims[0] * r->dims[1] * r->dims[2];
    float *o = out->data;
    const double unit = r->type == UMBRA_UINT8 ? 1.0 / 255.0 : 1.0;
    for (int64_t i = 0; i < n; i++) {
        const int64_t x = i % r->dims[0], y = (i / r->dims[0]) % r->dims[1], z = i / (r->dims[0] * r->dims[1]);
        if (a) o[i] = (float)(umbra_volume_get(a, x, y, z) * unit);
        else
            o[i] = (float)(0.2126 * umbra_volume_get(r, x, y, z) + 0.7152 * umbra_volume_get(g, x, y, z) +
                           0.0722 * umbra_volume_get(b, x, y, z));
    }
    c->rgba = a ? 4 : 3;
    umbra_volume_free(a);
    umbra_volume_stats(out);
    umbra_error_set("%s", "");        /* the missing alpha of RGB data is no error */
    for (int k = 0; k < 3; k++) c->ro.color[k] = ch->vol[1 + k];
    return out;
}

umbra_tf *um_cli_rgba_alpha_tf(void)
{
    umbra_tf_color_point col[1] = {{0, 1, 1, 1}};
    umbra_tf_opacity_point op[2] = {{0, 0, 0.5, 0}, {1, 1, 0.5, 0}};
    return umbra_tf_new(col, 1, op, 2);
}
