/* test_api.c -- the API's long-run rules: render options checked by their
 * struct_size, volumes over caller memory (umbra_volume_wrap), in-place
 * edits made visible by umbra_volume_modified (every cache rebuilt), and
 * frames cancelled by the progress callback (the renderer stays usable). */
#include "testutil.h"

#include <stdio.h>
#include <string.h>

enum { N = 40, W = 64, H = 64 };

static const umbra_shadows methods[] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_HALFANGLE,
                                        UMBRA_SHADOWS_LIGHTVOLUME, UMBRA_SHADOWS_RAYMARCH};

static double field(double x, double y, double z)
{
    double a = exp(-((x - 14) * (x - 14) + (y - 18) * (y - 18) + (z - 20) * (z - 20)) / 60.0);
    double b = exp(-((x - 26) * (x - 26) + (y - 22) * (y - 22) + (z - 16) * (z - 16)) / 40.0);
    return 100 * (a + 0.9 * b);
}

static float *make_data(void)
{
    float *d = malloc((size_t)N * N * N * sizeof *d);
    if (!d) exit(2);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) d[i + N * (j + N * k)] = (float)field(i, j, k);
    return d;
}

static void options(umbra_render_options *o, umbra_shadows s)
{
    umbra_render_options_default(o);
    o->width = W;
    o->height = H;
    o->azimuth = 30;
    o->elevation = 20;
    o->shadows = s;
    o->threads = 2;
}

static int same(const umbra_image *a, const umbra_image *b)
{
    return !memcmp(a->rgba, b->rgba, (size_t)a->width * a->height * 4 * sizeof(float));
}

/* Render with r (a fresh renderer when r is NULL); exits on failure. */
static umbra_image *draw(umbra_renderer *r, const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *o,
                         umbra_stats *st)
{
    if (!r) return render(v, tf, o, st);
    umbra_image *img = umbra_image_new(o->width, o->height);
    if (!img || umbra_render(r, v, tf, o, img, st)) {
        fprintf(stderr, "render failed: %s\n", umbra_error());
        exit(2);
    }
    return img;
}

static void test_struct_size(void)
{
    umbra_volume *v = make_volume(8, 8, 8, one);
    umbra_tf *tf = constant_tf(0.5, 1, 1, 1);
    umbra_image *img = umbra_image_new(16, 16);
    umbra_renderer *r = umbra_renderer_new();
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 16;
    CHECK(o.struct_size == sizeof o, "the default sets struct_size");
    CHECK(umbra_render(r, v, tf, &o, img, NULL) == 0, "options from the default render: %s", umbra_error());
    size_t sizes[] = {0, sizeof o - 8, sizeof o + 8};
    for (int i = 0; i < 3; i++) {
        o.struct_size = sizes[i];
        CHECK(umbra_render(r, v, tf, &o, img, NULL) == -1 && strstr(umbra_error(), "struct_size"),
              "struct_size %zu is refused with a message (%s)", sizes[i], umbra_error());
    }
    umbra_renderer_free(r);
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

static int releases;
static void release(void *user, void *data)
{
    CHECK(user == &releases, "release gets the user pointer");
    releases++;
    free(data);
}

static void test_wrap(void)
{
    const int64_t dims[3] = {N, N, N};
    float *d = make_data();
    umbra_volume *own = umbra_volume_new(UMBRA_FLOAT32, dims);
    memcpy(own->data, d, umbra_volume_bytes(own));
    own->spacing[2] = 1.5;
    own->origin[0] = -3;
    umbra_volume_stats(own);

    /* Refused orders and types leave the data the caller's. */
    CHECK(!umbra_volume_wrap(d, UMBRA_FLOAT32, dims, UMBRA_ORDER_Z_FASTEST, NULL, NULL, NULL, release, &releases) &&
              strstr(umbra_error(), "x fastest") && releases == 0,
          "a z-fastest array is refused (%s)", umbra_error());
    CHECK(!umbra_volume_wrap(d, UMBRA_TYPE_COUNT, dims, UMBRA_ORDER_X_FASTEST, NULL, NULL, NULL, release, &releases) &&
              releases == 0, "an invalid type is refused");
    const double bad_spacing[3] = {1, 0, 1};
    CHECK(!umbra_volume_wrap(d, UMBRA_FLOAT32, dims, UMBRA_ORDER_X_FASTEST, bad_spacing, NULL, NULL, release, &releases) &&
              releases == 0, "a zero spacing is refused");

    const double spacing[3] = {1, 1, 1.5}, origin[3] = {-3, 0, 0};
    umbra_volume *v = umbra_volume_wrap(d, UMBRA_FLOAT32, dims, UMBRA_ORDER_X_FASTEST, spacing, origin, NULL,
                                        release, &releases);
    CHECK(v && v->data == d, "wrap keeps the caller's pointer: %s", umbra_error());
    if (!v) return;
    CHECK(v->have_stats && v->min == own->min && v->max == own->max && v->mean == own->mean &&
              v->p99 == own->p99 && v->fg_lo == own->fg_lo, "wrap computes the statistics as load does");
    CHECK(v->directions[0][0] == 1 && v->directions[1][1] == 1 && v->directions[0][1] == 0, "NULL directions: identity");
    CHECK(umbra_volume_get(v, 3, 5, 7) == d[3 + N * (5 + N * 7)], "voxel (i,j,k) is d[i + nx*(j + ny*k)]");
    umbra_tf *tf = ramp_tf(10, 80, 0.6, 1, 0.8, 0.6);
    for (int m = 0; m < 4; m++) {
        umbra_render_options o;
        options(&o, methods[m]);
        umbra_image *a = draw(NULL, v, tf, &o, NULL), *b = draw(NULL, own, tf, &o, NULL);
        CHECK(same(a, b), "%s: a wrapped volume renders as its copy", umbra_shadows_name(methods[m]));
        umbra_image_free(a);
        umbra_image_free(b);
    }
    umbra_volume_free(v);
    CHECK(releases == 1, "umbra_volume_free calls release once (%d)", releases);

    /* Without release the data stays the caller's (ASan: no double free). */
    float *e = make_data();
    v = umbra_volume_wrap(e, UMBRA_FLOAT32, dims, UMBRA_ORDER_X_FASTEST, NULL, NULL, NULL, NULL, NULL);
    CHECK(v != NULL, "wrap without release");
    umbra_volume_free(v);
    CHECK(e[5] == (float)field(5, 0, 0), "the data outlives the volume");
    free(e);
    umbra_tf_free(tf);
    umbra_volume_free(own);
}

/* Zero the half z < N/2 and put a dense cube where there was nothing. */
static void edit(float *d)
{
    for (int k = 0; k < N / 2; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) d[i + N * (j + N * k)] = 0;
    for (int k = 30; k < 38; k++)
        for (int j = 2; j < 10; j++)
            for (int i = 30; i < 38; i++) d[i + N * (j + N * k)] = 90;
}

static void test_modified(void)
{
    const int64_t dims[3] = {N, N, N};
    umbra_tf *tf = ramp_tf(10, 80, 0.6, 1, 0.8, 0.6);
    umbra_volume *a = umbra_volume_new(UMBRA_FLOAT32, dims), *b = umbra_volume_new(UMBRA_FLOAT32, dims);
    CHECK(a->generation && b->generation && a->generation != b->generation, "every volume has its own generation");
    umbra_volume_free(a);
    umbra_volume_free(b);
    for (int m = 0; m < 4; m++) {
        const char *name = umbra_shadows_name(methods[m]);
        float *d = make_data();
        umbra_volume *v = umbra_volume_wrap(d, UMBRA_FLOAT32, dims, UMBRA_ORDER_X_FASTEST, NULL, NULL, NULL,
                                            release, &releases);
        umbra_render_options o;
        options(&o, methods[m]);
        umbra_renderer *r = umbra_renderer_new();
        umbra_image *before = draw(r, v, tf, &o, NULL);
        edit(d);
        const uint64_t gen = v->generation;
        /* Without umbra_volume_modified the renderer's caches are stale:
         * the empty-space cells still skip where the cube now is. */
        umbra_image *stale = draw(r, v, tf, &o, NULL), *fresh_stale = draw(NULL, v, tf, &o, NULL);
        CHECK(!same(stale, fresh_stale), "%s: without modified() the same renderer shows the old caches", name);
        const double old_mean = v->mean;
        CHECK(umbra_volume_modified(v) == 0 && v->generation != gen, "%s: modified() gives a new generation", name);
        CHECK(v->have_stats && v->min == 0 && v->mean != old_mean, "%s: modified() recomputes the statistics", name);
        umbra_stats st;
        umbra_image *after = draw(r, v, tf, &o, &st), *fresh = draw(NULL, v, tf, &o, NULL);
        CHECK(same(after, fresh), "%s: after modified() the same renderer's image equals a fresh one's", name);
        CHECK(!same(after, before), "%s: the edit shows", name);
        if (methods[m] == UMBRA_SHADOWS_LIGHTVOLUME) {
            CHECK(!st.light_cached, "the light grid was rebuilt after modified()");
            umbra_image *again = draw(r, v, tf, &o, &st);
            CHECK(st.light_cached && same(again, fresh), "the rebuilt light grid is cached and gives the same image");
            umbra_image_free(again);
        }
        umbra_image_free(before);
        umbra_image_free(stale);
        umbra_image_free(fresh_stale);
        umbra_image_free(after);
        umbra_image_free(fresh);
        umbra_renderer_free(r);
        umbra_volume_free(v);
    }
    umbra_tf_free(tf);
}

typedef struct {
    const char *phase;   /* cancel in this phase (NULL: any) ... */
    double at;           /* ... at the first call with fraction >= at */
    int cancelled, calls_after;
} canceller;

static int cancel_progress(void *user, const char *phase, double fraction)
{
    canceller *c = user;
    if (c->cancelled) { c->calls_after++; return 1; }
    if ((!c->phase || !strcmp(c->phase, phase)) && fraction >= c->at) c->cancelled = 1;
    return c->cancelled;
}

static void test_cancel(void)
{
    umbra_volume *v = make_volume(N, N, N, field);
    umbra_tf *tf = ramp_tf(10, 80, 0.6, 1, 0.8, 0.6);
    for (int m = 0; m < 4; m++) {
        const char *name = umbra_shadows_name(methods[m]);
        umbra_render_options o;
        options(&o, methods[m]);
        umbra_image *ref = draw(NULL, v, tf, &o, NULL);
        const char *phase = methods[m] == UMBRA_SHADOWS_HALFANGLE ? "slicing" : "rendering";
        canceller cases[3] = {{NULL, 0, 0, 0}, {phase, 0.5, 0, 0}, {"light grid", 0.5, 0, 0}};
        for (int c = 0; c < (methods[m] == UMBRA_SHADOWS_LIGHTVOLUME ? 3 : 2); c++) {
            umbra_renderer *r = umbra_renderer_new();
            umbra_image *img = umbra_image_new(W, H);
            o.progress = cancel_progress;
            o.progress_user = &cases[c];
            /* Halfway through the rays: one worker, so that the calling
             * thread, the one that reports, renders every tile (with two,
             * the other may take the second half before it reports). */
            o.threads = c == 1 ? 1 : 2;
            int rc = umbra_render(r, v, tf, &o, img, NULL);
            CHECK(rc == -1 && cases[c].cancelled && strstr(umbra_error(), "cancelled"),
                  "%s, cancel %d: -1 and \"cancelled\" (rc %d, %s)", name, c, rc, umbra_error());
            CHECK(cases[c].calls_after == 0, "%s, cancel %d: no progress after the cancel", name, c);
            o.progress = NULL;
            umbra_stats st;
            CHECK(umbra_render(r, v, tf, &o, img, &st) == 0 && same(img, ref),
                  "%s, cancel %d: the same renderer then renders the whole frame", name, c);
            if (methods[m] == UMBRA_SHADOWS_LIGHTVOLUME && c != 1)
                CHECK(!st.light_cached, "cancel %d: a cancelled light grid is not cached", c);
            umbra_image_free(img);
            umbra_renderer_free(r);
        }
        umbra_image_free(ref);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

int main(void)
{
    test_struct_size();
    test_wrap();
    test_modified();
    test_cancel();
    return check_finish("test_api");
}
