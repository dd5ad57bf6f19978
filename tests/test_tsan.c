/* test_tsan.c -- the thread pool and the multi-threaded renderers for
 * ThreadSanitizer. The pool: many short runs, every task exactly once. The
 * renderers: every shadow method (and every shading model once) with 2
 * and 3 threads on a small cloud, rendering twice with the same renderer
 * (so that the cached light grid is reused), and the images must equal
 * the single-thread one bit for bit. Built in every build (it is quick); the point is the
 * -DUMBRA_TSAN=ON build of .ci/run, where any data race fails it
 * (TSAN_OPTIONS=halt_on_error=1). */
#include "check.h"
#include "base/pool.h"
#include "umbra.h"

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

/* The thread pool itself: many short runs of a few tasks each (the
 * slicer's pattern), on 2 and 7 threads; every task must run exactly
 * once, whichever worker's share it was in. */
enum { POOL_RUNS = 20000, MAX_TASKS = 37 };
static atomic_int hits[MAX_TASKS];

static void pool_task(void *ctx, int64_t t, int worker)
{
    (void)ctx;
    (void)worker;
    atomic_fetch_add(&hits[t], 1);
}

static void test_pool(void)
{
    for (int threads = 2; threads <= 7; threads += 5) {
        um_pool *p = um_pool_new(threads);
        CHECK(p != NULL, "a pool of %d threads: %s", threads, umbra_error());
        if (!p) continue;
        int wrong = 0;
        for (int r = 0; r < POOL_RUNS; r++) {
            int n = 1 + (r * 7919) % MAX_TASKS;
            for (int i = 0; i < n; i++) atomic_init(&hits[i], 0);
            um_pool_run(p, n, pool_task, NULL);
            for (int i = 0; i < n; i++) wrong += atomic_load(&hits[i]) != 1;
        }
        CHECK(wrong == 0, "%d threads: %d tasks did not run exactly once in %d runs", threads, wrong, POOL_RUNS);
        um_pool_free(p);
    }
}

static umbra_image *render(umbra_renderer *r, const umbra_volume *vol, const umbra_tf *tf,
                           const umbra_render_options *o)
{
    umbra_image *img = umbra_image_new(o->width, o->height);
    if (!img) return NULL;
    umbra_stats st;
    if (umbra_render(r, vol, tf, o, img, &st)) {
        fprintf(stderr, "render: %s\n", umbra_error());
        umbra_image_free(img);
        return NULL;
    }
    return img;
}

static int same(const umbra_image *a, const umbra_image *b)
{
    return a && b && a->width == b->width && a->height == b->height &&
           !memcmp(a->rgba, b->rgba, (size_t)a->width * a->height * 4 * sizeof(float));
}

int main(void)
{
    test_pool();
    umbra_volume *vol = umbra_demo_cloud(24);
    umbra_tf *tf = vol ? umbra_tf_preset("cloud", vol) : NULL;
    CHECK(vol && tf, "demo cloud and TF: %s", umbra_error());
    if (!vol || !tf) return check_finish("test_tsan");
    const umbra_shadows methods[] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_HALFANGLE, UMBRA_SHADOWS_LIGHTVOLUME,
                                     UMBRA_SHADOWS_RAYMARCH};
    const umbra_shading shadings[] = {UMBRA_SHADING_PHONG, UMBRA_SHADING_ISOTROPIC, UMBRA_SHADING_HYBRID,
                                      UMBRA_SHADING_PHASE};
    for (size_t m = 0; m < sizeof methods / sizeof methods[0]; m++) {
        for (size_t s = 0; s < sizeof shadings / sizeof shadings[0]; s++) {
            /* Every method with phong; every shading with half-angle. */
            if (s > 0 && methods[m] != UMBRA_SHADOWS_HALFANGLE) continue;
            umbra_render_options o;
            umbra_render_options_default(&o);
            o.width = 40;
            o.height = 32;
            o.shadows = methods[m];
            o.shading = shadings[s];
            o.azimuth = 30;
            o.elevation = 20;
            if (o.shading == UMBRA_SHADING_PHASE) { o.density_scale = 20; o.phase_g = 0.4; }
            o.light_blur = methods[m] == UMBRA_SHADOWS_HALFANGLE ? 0.5 : 0;
            o.threads = 1;
            umbra_renderer *r1 = umbra_renderer_new();
            umbra_image *ref = r1 ? render(r1, vol, tf, &o) : NULL;
            CHECK(ref, "%s/%s, 1 thread", umbra_shadows_name(o.shadows), umbra_shading_name(o.shading));
            for (int threads = 2; threads <= 3; threads++) {
                o.threads = threads;
                umbra_renderer *r = umbra_renderer_new();
                for (int frame = 0; frame < 2; frame++) {
                    /* The second frame reuses the renderer (and its light grid). */
                    umbra_image *img = r ? render(r, vol, tf, &o) : NULL;
                    CHECK(same(img, ref), "%s/%s with %d threads, frame %d: not the 1-thread image",
                          umbra_shadows_name(o.shadows), umbra_shading_name(o.shading), threads, frame + 1);
                    umbra_image_free(img);
                }
                umbra_renderer_free(r);
            }
            umbra_image_free(ref);
            umbra_renderer_free(r1);
        }
    }
    umbra_tf_free(tf);
    umbra_volume_free(vol);
    return check_finish("test_tsan");
}
