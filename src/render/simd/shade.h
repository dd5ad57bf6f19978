/* shade.h -- vector shading, the twin of render/core/shade.c. */
#ifndef UMBRA_SIMD_SHADE_H
#define UMBRA_SIMD_SHADE_H

#include "render/simd/classify.h"

/* ---- shading ---- */

/* x^n as shade.c's ipow, lane by lane the same products. */
static inline VF ipow_v(VF x, int n)
{
    VF r = SPLAT(1.f);
    while (n) {
        if (n & 1) r = MUL(r, x);
        x = MUL(x, x);
        n >>= 1;
    }
    return r;
}

/* um_shade for W samples: colour (c.r, c.g, c.b), gradient g, light
 * transmittance T; out gets the shaded colour. */
ALWAYS_INLINE void shade_v(const um_shader *sh, const um_view *vw, const classes *c, const vec3 *g,
                           const VF T[3], VF out[3])
{
    const VF col[3] = {c->r, c->g, c->b};
    if (sh->mode == UMBRA_SHADING_PHASE) {
        for (int k = 0; k < 3; k++) out[k] = MUL(MUL(MUL(col[k], SPLAT(vw->phase)), SPLAT(sh->light[k])), T[k]);
        return;
    }
    VF iso[3];
    for (int k = 0; k < 3; k++) iso[k] = MUL(col[k], ADD(SPLAT(sh->ka), MUL(SPLAT(sh->kd * sh->light[k]), T[k])));
    if (sh->mode == UMBRA_SHADING_ISOTROPIC) {
        for (int k = 0; k < 3; k++) out[k] = iso[k];
        return;
    }
    VF mag = SQRT(ADD(ADD(MUL(g->x, g->x), MUL(g->y, g->y)), MUL(g->z, g->z)));
    VM no_normal = LT(mag, SPLAT(sh->gmin));
    VF inv = DIV(SPLAT(-1.f), mag);
    VF nx = MUL(g->x, inv), ny = MUL(g->y, inv), nz = MUL(g->z, inv);
    VF nl = ADD(ADD(MUL(nx, SPLAT(sh->l[0])), MUL(ny, SPLAT(sh->l[1]))), MUL(nz, SPLAT(sh->l[2])));
    VF nh = ADD(ADD(MUL(nx, SPLAT(vw->h[0])), MUL(ny, SPLAT(vw->h[1]))), MUL(nz, SPLAT(vw->h[2])));
    if (sh->two_sided) {
        VM flip = LT(nl, FZERO());
        nl = NEG_WHERE(flip, nl);
        nh = NEG_WHERE(flip, nh);
    }
    VF diff = ZERO_UNLESS(GT(nl, FZERO()), nl), spec = FZERO();
    if (sh->ks > 0.f) {
        VM lit = GT(nh, FZERO());
        if (sh->int_shininess) {
            spec = ZERO_UNLESS(lit, ipow_v(nh, sh->int_shininess));
        } else if (M_BITS(lit)) {
            float h[W], o[W];
            STOREU(h, nh);
            for (int j = 0; j < W; j++) o[j] = h[j] > 0.f ? powf(h[j], sh->shininess) : 0.f;
            spec = LOADU(o);
        }
    }
    VF w = MUL(mag, SPLAT(sh->gscale));
    w = SELECT(GT(w, SPLAT(1.f)), SPLAT(1.f), w);
    for (int k = 0; k < 3; k++) {
        VF ph = ADD(MUL(col[k], ADD(SPLAT(sh->ka), MUL(MUL(SPLAT(sh->kd * sh->light[k]), T[k]), diff))),
                    MUL(MUL(SPLAT(sh->ks * sh->light[k]), T[k]), spec));
        if (sh->mode == UMBRA_SHADING_HYBRID) ph = ADD(MUL(w, ph), MUL(SUB(SPLAT(1.f), w), iso[k]));
        out[k] = SELECT(no_normal, iso[k], ph);
    }
}

#endif
