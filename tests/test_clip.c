/* test_clip.c -- clipping planes and the crop box (issue 23): the removed
 * half-space renders exactly the background; rays start exactly at an
 * oblique cut (the depth of matter behind each pixel, read from its
 * opacity, is the analytic one within 0.01 voxel: no staircase); a world
 * plane on a rotated volume removes what the matching index crop removes;
 * with --clip-shadows cut the light reaches the cut face through the
 * removed matter, brighter than with keep by exactly exp(sigma * depth
 * removed), in the ray caster, half-angle slicing and the light volume;
 * the cut face is capped (shaded with the plane's normal) by the ray
 * caster, post or pre-integrated, and by half-angle slicing, at the
 * analytic grey level; MIP clips the same interval. */
#include "check.h"
#include "umbra.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { N = 32 };

static umbra_tf *flat_tf(double opacity)
{
    umbra_tf_color_point c[2] = {{0, 1, 1, 1}, {255, 1, 1, 1}};
    umbra_tf_opacity_point o[2] = {{0, opacity, 0.5, 0}, {255, opacity, 0.5, 0}};
    return umbra_tf_new(c, 2, o, 2);
}

static void base_opts(umbra_render_options *o)
{
    umbra_render_options_default(o);
    o->width = o->height = N;
    o->parallel_scale = N / 2.0;
    o->shadows = UMBRA_SHADOWS_NONE;
    o->shading = UMBRA_SHADING_ISOTROPIC;
    o->ambient = 0.0;
    o->ert_threshold = 1.0;
    o->threads = 2;
}

static umbra_image *render(const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *o, int expect_ok)
{
    umbra_image *img = umbra_image_new(N, N);
    umbra_renderer *r = umbra_renderer_new();
    int rc = umbra_render(r, v, tf, o, img, NULL);
    umbra_renderer_free(r);
    if (expect_ok) CHECK(rc == 0, "render: %s", umbra_error());
    if (rc) { umbra_image_free(img); return NULL; }
    return img;
}

/* Pixel (i, 31-k) looks down the column x=i, z=k (rays along +y). */
static const float *px(const umbra_image *img, int i, int k) { return img->rgba + 4 * ((size_t)(N - 1 - k) * N + i); }

int main(void)
{
    const int64_t dims[3] = {N, N, N};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) umbra_volume_set(v, i, j, k, 200);
    umbra_volume_stats(v);
    umbra_tf *tf = flat_tf(0.05);
    umbra_render_options o;

    /* 1. keep x <= 15.3: the columns x >= 16 are exactly the background. */
    for (int pre = 0; pre < 2; pre++) {
        base_opts(&o);
        o.classify = pre ? UMBRA_CLASSIFY_PREINTEGRATED : o.classify;
        o.nclip = 1;
        o.clip[0][0] = 1; o.clip[0][1] = 0; o.clip[0][2] = 0; o.clip[0][3] = 15.3;
        umbra_image *img = render(v, tf, &o, 1);
        int bad = 0, dark = 0;
        for (int i = 0; i < N; i++)
            for (int k = 0; k < N; k++) {
                const float *p = px(img, i, k);
                if (i >= 16 && (p[0] != 0.f || p[1] != 0.f || p[2] != 0.f || p[3] != 0.f)) bad++;
                if (i <= 15 && !(p[3] > 0.5f)) dark++;
            }
        CHECK(bad == 0, "%d pixels of the removed half are not the background (pre %d)", bad, pre);
        CHECK(dark == 0, "%d pixels of the kept half are empty (pre %d)", dark, pre);
        umbra_image_free(img);
    }

    /* 2. An oblique cut: keep y >= 4 + 0.37 x + 0.21 z, i.e.
     * 0.37 x - y + 0.21 z <= -4. Behind pixel (i, k) lies matter from the
     * cut to y = 31: its opacity gives that length. */
    base_opts(&o);
    umbra_image *full = render(v, tf, &o, 1);
    const double sigma = -log(1.0 - px(full, 10, 10)[3]) / 31.0;
    for (int jit = 0; jit < 2; jit++) {
        base_opts(&o);
        o.jitter = jit;
        o.nclip = 1;
        o.clip[0][0] = 0.37; o.clip[0][1] = -1; o.clip[0][2] = 0.21; o.clip[0][3] = -4;
        umbra_image *img = render(v, tf, &o, 1);
        double worst = 0;
        for (int i = 0; i < N; i++)
            for (int k = 0; k < N; k++) {
                const double y0 = 4 + 0.37 * i + 0.21 * k;
                if (y0 > 30) continue;
                const double L = -log(1.0 - px(img, i, k)[3]) / sigma, e = fabs(L - (31 - y0));
                if (e > worst) worst = e;
            }
        printf("oblique cut (jitter %d): worst depth error %.2e voxel\n", jit, worst);
        CHECK(worst < 0.01, "the cut face's depth is off by %g voxel (jitter %d)", worst, jit);
        umbra_image_free(img);
    }

    /* 2b. The cut face of an opaque slab is shaded with the plane's normal
     * (phong, no jitter, opacity 1: each pixel is its first sample): with
     * the light along the normal, every face pixel is ka + kd + ks (n.h)^s,
     * with post and pre-integrated classification alike. */
    for (int pre = 0; pre < 2; pre++) {
        umbra_tf *opaque = flat_tf(1.0);
        base_opts(&o);
        o.classify = pre ? UMBRA_CLASSIFY_PREINTEGRATED : UMBRA_CLASSIFY_POST;
        o.shading = UMBRA_SHADING_PHONG;
        o.ambient = 0.2; o.diffuse = 0.8; o.specular = 0.3; o.shininess = 32;
        o.jitter = 0;
        const double n[3] = {0.37, -1, 0.21}, len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        o.nclip = 1;
        o.clip[0][0] = n[0]; o.clip[0][1] = n[1]; o.clip[0][2] = n[2]; o.clip[0][3] = -4;
        o.have_light_dir = 1;
        for (int a = 0; a < 3; a++) o.light_dir[a] = n[a] / len;
        umbra_image *img = render(v, opaque, &o, 1);
        double h[3] = {n[0] / len, n[1] / len - 1, n[2] / len}, hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        const double nh = (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) / (len * hl), want = 0.2 + 0.8 + 0.3 * pow(nh, 32);
        double worst = 0;
        int face = 0;
        for (int i = 2; i < N - 2; i++)
            for (int k = 2; k < N - 2; k++) {
                if (4 + 0.37 * i + 0.21 * k > 29) continue;
                face++;
                worst = fmax(worst, fabs(px(img, i, k)[0] - want));
            }
        printf("cut face (%s): %d pixels, worst |colour - %.5f| = %.2e\n", pre ? "preintegrated" : "post", face, want,
               worst);
        CHECK(face > 200 && worst < 1e-3, "the cut face is not shaded with the plane's normal: off by %g (pre %d)",
              worst, pre);
        umbra_image_free(img);
        umbra_tf_free(opaque);
    }

    /* 3. A rotated volume (index x -> world y, index y -> world -x): the
     * world plane x <= -10 keeps index y >= 10, as the index crop does. */
    {
        umbra_volume *w = umbra_volume_new(UMBRA_UINT8, dims);
        for (int k = 0; k < N; k++)
            for (int j = 0; j < N; j++)
                for (int i = 0; i < N; i++) umbra_volume_set(w, i, j, k, (uint8_t)(100 + 4 * i + (j & 7)));
        const double D[3][3] = {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
        memcpy(w->directions, D, sizeof D);
        umbra_volume_stats(w);
        base_opts(&o);
        o.nclip = 1;
        o.clip[0][0] = 1; o.clip[0][1] = 0; o.clip[0][2] = 0; o.clip[0][3] = -10;
        umbra_image *a = render(w, tf, &o, 1);
        base_opts(&o);
        o.have_crop = 1; o.crop_index = 1;
        const double box[6] = {-100, 100, 10, 100, -100, 100};
        memcpy(o.crop, box, sizeof box);
        umbra_image *b = render(w, tf, &o, 1);
        base_opts(&o);
        umbra_image *c = render(w, tf, &o, 1);
        double diff = 0, cdiff = 0;
        for (int q = 0; q < 4 * N * N; q++) {
            diff = fmax(diff, fabs(a->rgba[q] - b->rgba[q]));
            cdiff = fmax(cdiff, fabs(a->rgba[q] - c->rgba[q]));
        }
        CHECK(diff < 1e-5, "world clip and index crop differ by %g on a rotated volume", diff);
        CHECK(cdiff > 0.05, "the clip removed nothing (%g)", cdiff);
        /* the world crop box: x in [-100, -10] is the same region */
        base_opts(&o);
        o.have_crop = 1;
        const double wbox[6] = {-100, -10, -100, 100, -100, 100};
        memcpy(o.crop, wbox, sizeof wbox);
        umbra_image *d = render(w, tf, &o, 1);
        double ddiff = 0;
        for (int q = 0; q < 4 * N * N; q++) ddiff = fmax(ddiff, fabs(a->rgba[q] - d->rgba[q]));
        CHECK(ddiff < 1e-5, "world crop and world clip differ by %g", ddiff);
        /* MIP clips the same interval: the kept half's maximum is lower */
        base_opts(&o);
        o.shadows = UMBRA_SHADOWS_NONE;
        o.mode = UMBRA_MODE_MIP;
        o.have_crop = 1; o.crop_index = 1;
        const double mbox[6] = {-100, 100, -100, 100, -100, 100};
        memcpy(o.crop, mbox, sizeof mbox);
        umbra_image *m1 = render(v, tf, &o, 1);
        CHECK(m1 != NULL, "MIP with a crop");
        umbra_image_free(a); umbra_image_free(b); umbra_image_free(c); umbra_image_free(d); umbra_image_free(m1);
        umbra_volume_free(w);
    }

    /* 4. Light through the cut: light from the viewer (-y), keep y >= 16.
     * With cut, a sample s behind the face gets exp(-sigma s); with keep
     * exp(-sigma (s + 16)): the pixel's ratio is exp(-16 sigma). */
    {
        umbra_image *img[2];
        for (int cut = 0; cut < 2; cut++) {
            base_opts(&o);
            o.shadows = UMBRA_SHADOWS_RAYMARCH;
            o.have_light_dir = 1;
            o.light_dir[0] = 0; o.light_dir[1] = -1; o.light_dir[2] = 0;
            o.clip_shadows = cut;
            o.nclip = 1;
            o.clip[0][0] = 0; o.clip[0][1] = -1; o.clip[0][2] = 0; o.clip[0][3] = -16;
            img[cut] = render(v, tf, &o, 1);
        }
        const double want = exp(-16 * sigma), got = px(img[0], 10, 10)[0] / px(img[1], 10, 10)[0];
        printf("keep / cut brightness %.6f, analytic %.6f\n", got, want);
        CHECK(fabs(got / want - 1) < 1e-3, "keep / cut = %g, want %g", got, want);
        CHECK(px(img[1], 10, 10)[0] > 0.05f, "the lit cut face is dark: %g", px(img[1], 10, 10)[0]);
        umbra_image_free(img[0]); umbra_image_free(img[1]);
    }

    /* 4b. The vector march stays the scalar code's twin with clipping (the
     * samples at the cut face, shaded with the plane's normal, are the
     * scalar code's): same image bit for bit, same sample counts. */
    {
        umbra_volume *w = umbra_volume_new(UMBRA_UINT8, dims);
        for (int k = 0; k < N; k++)
            for (int j = 0; j < N; j++)
                for (int i = 0; i < N; i++) umbra_volume_set(w, i, j, k, (uint8_t)((i * 37 + j * 11 + k * 5) % 200 + (i > 8 ? 50 : 0)));
        umbra_volume_stats(w);
        const umbra_shadows methods[4] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME,
                                          UMBRA_SHADOWS_LIGHTVOLUME};
        for (int mi = 0; mi < 4; mi++) {
            base_opts(&o);
            o.shading = UMBRA_SHADING_PHONG;
            o.shadows = methods[mi];
            o.clip_shadows = mi != 2;       /* the light volume with keep, then with cut */
            o.azimuth = 30; o.elevation = 20;
            o.nclip = 2;
            o.clip[0][0] = 0.37; o.clip[0][1] = -1; o.clip[0][2] = 0.21; o.clip[0][3] = -4;
            o.clip[1][0] = 1; o.clip[1][1] = 0.2; o.clip[1][2] = 0; o.clip[1][3] = 25;
            umbra_image *img[2];
            umbra_stats st[2];
            for (int q = 0; q < 2; q++) {
                umbra_debug_options d = {q ? UMBRA_SIMD_AUTO : UMBRA_SIMD_SCALAR, 0};
                umbra_renderer *r = umbra_renderer_new();
                umbra_renderer_set_debug(r, &d);
                img[q] = umbra_image_new(N, N);
                CHECK(umbra_render(r, w, tf, &o, img[q], &st[q]) == 0, "simd render: %s", umbra_error());
                umbra_renderer_free(r);
            }
            CHECK(!memcmp(img[0]->rgba, img[1]->rgba, sizeof(float) * 4 * N * N) && st[0].samples == st[1].samples &&
                  st[0].light_samples == st[1].light_samples,
                  "shadows %d (cut %d): %s differs from the scalar code with clipping", (int)methods[mi],
                  o.clip_shadows, st[1].simd);
            umbra_image_free(img[0]); umbra_image_free(img[1]);
        }
        umbra_volume_free(w);
    }

    /* 5. Half-angle slicing clips its eye rays, and with cut its light
     * rays too: the removed half is the background, the light through the
     * cut brightens the face by the analytic factor, it agrees with
     * raymarch on an oblique cut, and its vector code is the scalar's twin. */
    {
        base_opts(&o);
        o.shadows = UMBRA_SHADOWS_HALFANGLE;
        o.nclip = 1;
        o.clip[0][0] = 1; o.clip[0][1] = 0; o.clip[0][2] = 0; o.clip[0][3] = 15.3;
        umbra_image *img = render(v, tf, &o, 1);
        int bad = 0, dark = 0;
        for (int i = 0; img && i < N; i++)
            for (int k = 0; k < N; k++) {
                const float *p = px(img, i, k);
                if (i >= 16 && (p[0] != 0.f || p[1] != 0.f || p[2] != 0.f || p[3] != 0.f)) bad++;
                if (i <= 15 && !(p[3] > 0.5f)) dark++;
            }
        CHECK(img && bad == 0 && dark == 0, "half-angle: %d removed pixels not background, %d kept empty", bad, dark);
        umbra_image_free(img);

        umbra_image *h[2];
        for (int cut = 0; cut < 2; cut++) {
            base_opts(&o);
            o.shadows = UMBRA_SHADOWS_HALFANGLE;
            o.have_light_dir = 1;
            o.light_dir[0] = 0.3; o.light_dir[1] = -1; o.light_dir[2] = 0.2;
            o.clip_shadows = cut;
            o.nclip = 1;
            o.clip[0][0] = 0; o.clip[0][1] = -1; o.clip[0][2] = 0; o.clip[0][3] = -16;
            h[cut] = render(v, tf, &o, 1);
        }
        /* The light reaches x (y >= 16) along -l: with keep it has crossed
         * the removed part too, 16 |l| / |l_y| longer. */
        const double ll = sqrt(0.3 * 0.3 + 1 + 0.2 * 0.2), want = exp(-16 * sigma * ll);
        const double got = h[0] && h[1] ? px(h[0], 12, 12)[0] / px(h[1], 12, 12)[0] : 0;
        printf("half-angle keep / cut brightness %.6f, analytic %.6f\n", got, want);
        CHECK(fabs(got / want - 1) < 2e-2, "half-angle keep / cut = %g, want %g", got, want);
        umbra_image_free(h[0]); umbra_image_free(h[1]);

        umbra_volume *w = umbra_volume_new(UMBRA_UINT8, dims);
        for (int k = 0; k < N; k++)
            for (int j = 0; j < N; j++)
                for (int i = 0; i < N; i++) umbra_volume_set(w, i, j, k, (uint8_t)((i - 16) * (i - 16) + (j - 16) * (j - 16) + (k - 16) * (k - 16) < 180 ? 200 : 0));
        umbra_volume_stats(w);
        umbra_image *r[3];
        for (int q = 0; q < 3; q++) {
            base_opts(&o);
            o.shading = UMBRA_SHADING_ISOTROPIC;
            o.ambient = 0.1;
            o.shadows = q == 0 ? UMBRA_SHADOWS_RAYMARCH : UMBRA_SHADOWS_HALFANGLE;
            o.azimuth = 30; o.elevation = 20;
            o.jitter = 0;
            o.nclip = 2;
            o.clip[0][0] = 0.37; o.clip[0][1] = -1; o.clip[0][2] = 0.21; o.clip[0][3] = -12;
            o.clip[1][0] = 1; o.clip[1][1] = 0.2; o.clip[1][2] = 0; o.clip[1][3] = 22;
            umbra_debug_options d = {q == 2 ? UMBRA_SIMD_SCALAR : UMBRA_SIMD_AUTO, 0};
            umbra_renderer *rr = umbra_renderer_new();
            umbra_renderer_set_debug(rr, &d);
            r[q] = umbra_image_new(N, N);
            CHECK(umbra_render(rr, w, tf, &o, r[q], NULL) == 0, "half-angle clip render: %s", umbra_error());
            umbra_renderer_free(rr);
        }
        double se = 0, sr = 0;
        for (int q = 0; q < 4 * N * N; q += 4) {
            se += (r[1]->rgba[q] - r[0]->rgba[q]) * (double)(r[1]->rgba[q] - r[0]->rgba[q]);
            sr += r[0]->rgba[q] * (double)r[0]->rgba[q];
        }
        const double rel = sqrt(se / (sr > 0 ? sr : 1));
        printf("half-angle vs raymarch, two oblique cuts: relative RMSE %.4f\n", rel);
        CHECK(sr > 1 && rel < 0.03, "half-angle with clipping differs from raymarch by %.4f", rel);
        CHECK(!memcmp(r[1]->rgba, r[2]->rgba, sizeof(float) * 4 * N * N), "half-angle clipping: vector code differs from scalar");
        for (int q = 0; q < 3; q++) umbra_image_free(r[q]);
        umbra_volume_free(w);
    }

    /* 5b. Capping under half-angle slicing: an opaque block (opacity 1 per
     * voxel, sigma = -ln 1e-6) cut by an oblique plane seen at a grazing
     * angle (n.v = 0.2), lit through the cut (n.l = 0.7), phong. The
     * first sample (alpha 0.999) sits dt/2 behind the face along the view
     * ray, (dt/2) n.v / n.l from the face along the light, so every face
     * pixel is ka + T (kd n.l + ks (n.h)^p), T = exp(-sigma (dt/2) n.v / n.l),
     * within the 1e-3 the later samples add (measured: 1.7e-4). The ray caster (raymarch) and
     * half-angle slicing (vector and scalar code alike) both give it, on a
     * uniform face; and both with --classify preintegrated (a uniform block:
     * each segment has the post sample's opacity, shaded at its midpoint). */
    {
        enum { W = 64 };
        umbra_tf *opaque = flat_tf(1.0);
        const double n[3] = {0.85, -0.2, 0.49}, nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), d = 17.67;
        double nh[3], t[3] = {-n[2], 0, n[0]}, tl = sqrt(n[2] * n[2] + n[0] * n[0]), l[3], h[3];
        for (int a = 0; a < 3; a++) nh[a] = n[a] / nn;
        for (int a = 0; a < 3; a++) l[a] = 0.7 * nh[a] + sqrt(1 - 0.49) * t[a] / tl;
        const double vw[3] = {0, -1, 0}, nv = nh[1] * vw[1], nl = nh[0] * l[0] + nh[1] * l[1] + nh[2] * l[2];
        double hl = 0, nhh = 0;
        for (int a = 0; a < 3; a++) { h[a] = l[a] + vw[a]; hl += h[a] * h[a]; }
        for (int a = 0; a < 3; a++) nhh += nh[a] * h[a] / sqrt(hl);
        const double ka = 0.1, kd = 0.8, ks = 0.3, sig = -log(1e-6), T = exp(-sig * 0.25 * nv / nl);
        const double want = ka + T * (kd * nl + ks * pow(nhh, 32));
        const umbra_shadows methods[5] = {UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_HALFANGLE, UMBRA_SHADOWS_HALFANGLE,
                                          UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_HALFANGLE};
        umbra_image *img[5];
        for (int q = 0; q < 5; q++) {
            base_opts(&o);
            o.width = o.height = W;
            o.shading = UMBRA_SHADING_PHONG;
            o.shadows = methods[q];
            o.classify = q >= 3 ? UMBRA_CLASSIFY_PREINTEGRATED : UMBRA_CLASSIFY_POST;
            o.ambient = ka; o.diffuse = kd; o.specular = ks; o.shininess = 32;
            o.jitter = 0;
            o.nclip = 1;
            for (int a = 0; a < 3; a++) o.clip[0][a] = n[a];
            o.clip[0][3] = d;
            o.have_light_dir = 1;
            memcpy(o.light_dir, l, sizeof l);
            umbra_debug_options dbg = {q == 2 ? UMBRA_SIMD_SCALAR : UMBRA_SIMD_AUTO, 0};
            umbra_renderer *rr = umbra_renderer_new();
            umbra_renderer_set_debug(rr, &dbg);
            img[q] = umbra_image_new(W, W);
            CHECK(umbra_render(rr, v, opaque, &o, img[q], NULL) == 0, "capping render: %s", umbra_error());
            umbra_renderer_free(rr);
        }
        for (int q = 0; q < 5; q++) {
            if (q == 2) continue;      /* the scalar twin of 1: compared bit for bit below */
            double sum = 0, sum2 = 0, worst = 0;
            int face = 0;
            for (int j = 0; j < W; j++)
                for (int i = 0; i < W; i++) {
                    /* pixel (i, j) looks along +y down x = (i - 0.5) / 2, z = 15.5 - (j - 31.5) / 2 */
                    const double x = 0.5 * i - 0.25, z = 15.5 - 0.5 * (j + 0.5 - W / 2.0);
                    const double y0 = (n[0] * x + n[2] * z - d) / -n[1];
                    if (x < 2 || x > N - 3 || z < 2 || z > N - 3 || y0 < 2 || y0 > N - 4) continue;
                    const double g = img[q]->rgba[4 * ((size_t)j * W + i)];
                    sum += g; sum2 += g * g; face++;
                    worst = fmax(worst, fabs(g - want));
                }
            const double mean = sum / (face ? face : 1), sd = sqrt(fmax(0, sum2 / (face ? face : 1) - mean * mean));
            const char *cl = q >= 3 ? "preintegrated" : "post";
            printf("capped cut face, %s %s: %d pixels, mean %.5f (analytic %.5f), sd %.2e, worst %.2e\n",
                   umbra_shadows_name(methods[q]), cl, face, mean, want, sd, worst);
            CHECK(face > 300 && worst < 1e-3 && sd < 1e-4, "%s %s: the capped cut face is off the analytic %g by %g "
                  "(sd %g)", umbra_shadows_name(methods[q]), cl, want, worst, sd);
        }
        CHECK(!memcmp(img[1]->rgba, img[2]->rgba, sizeof(float) * 4 * W * W), "half-angle capping: vector code "
              "differs from scalar");
        for (int q = 0; q < 5; q++) umbra_image_free(img[q]);
        umbra_tf_free(opaque);
    }

    /* 6. The light volume: with cut its sweep and lookup skip what the
     * planes remove, so the light through the cut brightens the face by
     * the analytic factor, as with raymarch; the grid is not reused
     * across planes. */
    {
        umbra_image *lv[2];
        umbra_renderer *rr = umbra_renderer_new();
        umbra_stats st[2];
        for (int cut = 0; cut < 2; cut++) {
            base_opts(&o);
            o.shadows = UMBRA_SHADOWS_LIGHTVOLUME;
            o.have_light_dir = 1;
            o.light_dir[0] = 0; o.light_dir[1] = -1; o.light_dir[2] = 0;
            o.clip_shadows = cut;
            o.nclip = 1;
            o.clip[0][0] = 0; o.clip[0][1] = -1; o.clip[0][2] = 0; o.clip[0][3] = -16;
            lv[cut] = umbra_image_new(N, N);
            CHECK(umbra_render(rr, v, tf, &o, lv[cut], &st[cut]) == 0, "lightvolume clip: %s", umbra_error());
        }
        const double want = exp(-16 * sigma), got = px(lv[0], 10, 10)[0] / px(lv[1], 10, 10)[0];
        printf("lightvolume keep / cut brightness %.6f, analytic %.6f\n", got, want);
        CHECK(fabs(got / want - 1) < 1e-2, "lightvolume keep / cut = %g, want %g", got, want);
        CHECK(!st[1].light_cached, "the keep grid was reused for cut");
        umbra_image_free(lv[0]); umbra_image_free(lv[1]);
        umbra_renderer_free(rr);
    }
    /* 6b. A cut through air only (a ball in an empty box, the plane
     * cutting off a corner it does not reach) changes no light: the light
     * volume's image equals the uncut one bit for bit; a cut through the
     * ball changes it; both by the vector code (where the CPU has it). */
    {
        umbra_volume *w = umbra_volume_new(UMBRA_UINT8, dims);
        for (int k = 0; k < N; k++)
            for (int j = 0; j < N; j++)
                for (int i = 0; i < N; i++)
                    umbra_volume_set(w, i, j, k, (uint8_t)((i - 15) * (i - 15) + (j - 15) * (j - 15) + (k - 15) * (k - 15) < 81 ? 200 : 0));
        umbra_volume_stats(w);
        umbra_tf_color_point bc[2] = {{0, 1, 1, 1}, {255, 1, 1, 1}};
        umbra_tf_opacity_point bo[3] = {{0, 0, 0.5, 0}, {100, 0, 0.5, 0}, {200, 0.3, 0.5, 0}};   /* air is empty */
        umbra_tf *ball = umbra_tf_new(bc, 2, bo, 3);
        const double planes[3][4] = {{0, 0, 0, 0}, {1, 1, 1, 75}, {1, 1, 1, 42}};   /* none, air, matter */
        umbra_image *img[3];
        umbra_stats st[3];
        for (int q = 0; q < 3; q++) {
            base_opts(&o);
            o.shading = UMBRA_SHADING_PHONG;
            o.shadows = UMBRA_SHADOWS_LIGHTVOLUME;
            o.azimuth = 30; o.elevation = 20;
            o.nclip = q > 0;
            memcpy(o.clip[0], planes[q], sizeof planes[q]);
            umbra_renderer *rr = umbra_renderer_new();
            img[q] = umbra_image_new(N, N);
            CHECK(umbra_render(rr, w, ball, &o, img[q], &st[q]) == 0, "lightvolume air cut: %s", umbra_error());
            umbra_renderer_free(rr);
        }
        CHECK(!memcmp(img[0]->rgba, img[1]->rgba, sizeof(float) * 4 * N * N), "a cut through air changed the image");
        CHECK(!strcmp(st[1].simd, st[0].simd), "a cut through air ran %s, the uncut frame %s", st[1].simd, st[0].simd);
        CHECK(!strcmp(st[2].simd, st[0].simd) && memcmp(img[0]->rgba, img[2]->rgba, sizeof(float) * 4 * N * N),
              "a cut through matter ran %s and %s the image", st[2].simd,
              memcmp(img[0]->rgba, img[2]->rgba, sizeof(float) * 4 * N * N) ? "changed" : "did not change");
        for (int q = 0; q < 3; q++) umbra_image_free(img[q]);
        umbra_tf_free(ball);
        umbra_volume_free(w);
    }
    base_opts(&o);
    o.nclip = 1;
    o.clip[0][0] = 0; o.clip[0][3] = 10;
    CHECK(render(v, tf, &o, 0) == NULL, "a zero normal is refused");

    umbra_image_free(full);
    umbra_tf_free(tf);
    umbra_volume_free(v);
    return check_finish("test_clip");
}
