/* view_render.c -- the render workers of umbra view (see view_render.h). */
#include "view_render.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct shot {
    char *path, *announce;
    umbra_render_options ro;
    umbra_tf *tf;
    unsigned long gen;
    struct shot *next;
} shot;

typedef struct msg {
    char *text, *path;
    int failed;
    struct msg *next;
} msg;

struct um_viewer_renderer {
    const umbra_volume *vol;
    double background[3];
    int alpha;
    umbra_debug_options debug;      /* --simd, --no-empty-skip */
    void (*wake)(void *);
    void *wake_user;

    pthread_mutex_t mu;
    pthread_cond_t cv;              /* any change: request, settle, shot, quit, preview idle */
    int quit;

    /* The newest request. */
    unsigned long gen;              /* 0: none yet */
    umbra_render_options ro;
    umbra_tf *tf;
    int interactive;
    double hold_until;              /* ms (now_ms): no refinement before (a key may follow) */

    /* What the workers took on. */
    unsigned long preview_gen, half_gen, full_gen;
    int preview_busy;
    double last_full_ms;            /* the last full render's time (0: none yet) */
    int rung;                       /* preview quality (preview worker only) */

    um_viewer_frame *ready;
    shot *shots;
    msg *msgs;

    pthread_t preview_thread, refine_thread;
    int have_preview, have_refine;
};

/* The previews' quality ladder: image divisor and step (voxels). The
 * preview worker climbs or descends it to keep a preview near 20-50 ms. */
static const struct { int div; double step; } ladder[] = {
    {8, 2.0}, {6, 2.0}, {4, 2.0}, {4, 1.0}, {3, 1.0}, {2, 1.0},
};
enum { LADDER_START = 3, LADDER_TOP = 5 };
#define PREVIEW_SLOW_MS 55.0
#define PREVIEW_FAST_MS 20.0
/* After a discrete change (a key) refinement waits this long, so that
 * changes in quick succession (s s s through the shadow methods) do not
 * start full renders that would be stale at once: a render cannot be
 * stopped once started. */
#define HOLD_MS 250.0
/* A half-size frame first only when a full one takes longer than this
 * (it costs about a sixth of a full one, and delays it by that much). */
#define HALF_WORTH_MS 1000.0

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* Wait for a change, or until the hold is over if one is on. */
static void wait_change(um_viewer_renderer *vr, int held)
{
    if (!held) { pthread_cond_wait(&vr->cv, &vr->mu); return; }
    double until = vr->hold_until;
    struct timespec ts;
    ts.tv_sec = (time_t)(until / 1e3);
    ts.tv_nsec = (long)((until - (double)ts.tv_sec * 1e3) * 1e6);
    if (ts.tv_nsec >= 1000000000L) { ts.tv_sec++; ts.tv_nsec -= 1000000000L; }
    if (ts.tv_nsec < 0) ts.tv_nsec = 0;
    pthread_cond_timedwait(&vr->cv, &vr->mu, &ts);
}

static umbra_tf *tf_copy(const umbra_tf *t)
{
    if (!t) return NULL;
    umbra_tf *c = umbra_tf_new(t->color, t->ncolor, t->opacity, t->nopacity);
    if (!c) return NULL;
    memcpy(c->name, t->name, sizeof c->name);
    c->ignored_gradient = t->ignored_gradient;
    if (t->ngradient > 0 && umbra_tf_set_gradient_opacity(c, t->gradient, t->ngradient)) { umbra_tf_free(c); return NULL; }
    return c;
}

void um_viewer_frame_free(um_viewer_frame *f)
{
    if (!f) return;
    free(f->argb);
    free(f);
}

/* The PNG writer's conversion (src/image.c): over the background, sRGB,
 * rounded; so the window shows the bytes a screenshot holds. */
static float srgb_encode(float v)
{
    if (!(v > 0.f)) return 0.f;
    if (v >= 1.f) return 1.f;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.f / 2.4f) - 0.055f;
}

static um_viewer_frame *make_frame(const umbra_image *img, const double bg[3])
{
    um_viewer_frame *f = calloc(1, sizeof *f);
    size_t n = (size_t)img->width * img->height;
    if (!f || !(f->argb = malloc(n * sizeof *f->argb))) { free(f); return NULL; }
    f->width = img->width;
    f->height = img->height;
    for (size_t i = 0; i < n; i++) {
        const float *p = img->rgba + 4 * i;
        float a = p[3] > 1.f ? 1.f : p[3] < 0.f ? 0.f : p[3];
        uint32_t c[3];
        for (int k = 0; k < 3; k++)
            c[k] = (uint32_t)lrintf(srgb_encode(p[k] + (1.f - a) * (float)bg[k]) * 255.f);
        f->argb[i] = 0xFF000000u | c[0] << 16 | c[1] << 8 | c[2];
    }
    return f;
}

/* Keep the better of the ready frame and f: a newer request, or the same
 * at a higher level. */
static void publish(um_viewer_renderer *vr, um_viewer_frame *f)
{
    pthread_mutex_lock(&vr->mu);
    um_viewer_frame *r = vr->ready;
    if (!r || f->gen > r->gen || (f->gen == r->gen && f->level >= r->level)) {
        um_viewer_frame_free(r);
        vr->ready = f;
        f = NULL;
    }
    pthread_mutex_unlock(&vr->mu);
    um_viewer_frame_free(f);
    vr->wake(vr->wake_user);
}

/* Publish img as a frame of the given level, with what it was rendered
 * from (ro, without its progress hook); nothing if memory is short. */
static void publish_image(um_viewer_renderer *vr, const umbra_image *img, int level, unsigned long gen, double step,
                          double ms, int light_cached, const umbra_render_options *ro)
{
    um_viewer_frame *f = make_frame(img, vr->background);
    if (!f) return;
    f->level = level;
    f->gen = gen;
    f->step = step;
    f->render_ms = ms;
    f->light_cached = light_cached;
    f->ro = *ro;
    f->ro.progress = NULL;
    f->ro.progress_user = NULL;
    publish(vr, f);
}

static void post(um_viewer_renderer *vr, const char *text, const char *path, int failed)
{
    msg *m = calloc(1, sizeof *m);
    if (!m) return;
    m->text = strdup(text);
    m->path = path ? strdup(path) : NULL;
    m->failed = failed;
    pthread_mutex_lock(&vr->mu);
    msg **tail = &vr->msgs;
    while (*tail) tail = &(*tail)->next;
    *tail = m;
    pthread_mutex_unlock(&vr->mu);
    vr->wake(vr->wake_user);
}

/* Render ro through tf into *img (reallocated to ro's size); the wall
 * time in *ms. Errors are posted, each different one once. */
static int render(um_viewer_renderer *vr, umbra_renderer *r, umbra_image **img, const umbra_render_options *ro,
                  const umbra_tf *tf, umbra_stats *st, double *ms, char *last_error, size_t errlen)
{
    if (!*img || (*img)->width != ro->width || (*img)->height != ro->height) {
        umbra_image_free(*img);
        *img = umbra_image_new(ro->width, ro->height);
    }
    double t0 = now_ms();
    int rc = !*img || !tf ? (umbra_error_set("out of memory"), -1) : umbra_render(r, vr->vol, tf, ro, *img, st);
    *ms = now_ms() - t0;
    if (rc) {
        if (strcmp(last_error, umbra_error())) {
            snprintf(last_error, errlen, "%s", umbra_error());
            post(vr, last_error, NULL, 1);
        }
        return -1;
    }
    last_error[0] = '\0';
    return 0;
}

/* The options of a preview: 1/div of the size, at least the given step. */
static void preview_options(umbra_render_options *o, const umbra_render_options *full, int div, double step)
{
    *o = *full;
    o->width = (full->width + div / 2) / div;
    o->height = (full->height + div / 2) / div;
    if (o->width < 1) o->width = 1;
    if (o->height < 1) o->height = 1;
    if (full->shadows == UMBRA_SHADOWS_LIGHTVOLUME) {
        /* One step and a coarser grid for every preview, so the preview
         * renderer's light grid stays valid while only the camera moves. */
        step = 1.0;
        o->light_grid_scale = fmax(0.01, 0.5 * full->light_grid_scale);
    }
    if (o->step < step) o->step = step;
    if (o->light_buffer > 0) o->light_buffer = o->light_buffer / div > 2 ? o->light_buffer / div : 2;
    o->light_blur = full->light_blur / div;
    /* Slicing and the light sweep meet at a barrier per slice or layer: for
     * a small image one thread is as fast, and much faster when the cores
     * are busy (a barrier then waits for a descheduled thread). */
    if (full->shadows == UMBRA_SHADOWS_HALFANGLE || full->shadows == UMBRA_SHADOWS_LIGHTVOLUME) o->threads = 1;
    o->progress = NULL;
    o->progress_user = NULL;
}

static void *preview_main(void *arg)
{
    um_viewer_renderer *vr = arg;
    umbra_renderer *r = umbra_renderer_new();
    if (r) umbra_renderer_set_debug(r, &vr->debug);
    umbra_image *img = NULL;
    char last_error[512] = "";
    pthread_mutex_lock(&vr->mu);
    for (;;) {
        int level = -1;
        while (!vr->quit) {
            int held = 0;
            if (vr->gen && vr->preview_gen != vr->gen) { level = UM_VIEWER_LEVEL_PREVIEW; break; }
            if (vr->gen && !vr->interactive && vr->half_gen != vr->gen &&
                !(vr->last_full_ms > 0 && vr->last_full_ms < HALF_WORTH_MS) && vr->rung < LADDER_TOP) {
                if (now_ms() >= vr->hold_until) { level = UM_VIEWER_LEVEL_HALF; break; }
                held = 1;
            }
            wait_change(vr, held);
        }
        if (vr->quit) break;
        unsigned long gen = vr->gen;
        int interactive = vr->interactive;
        umbra_render_options o, req = vr->ro;
        int div = level == UM_VIEWER_LEVEL_HALF ? 2 : ladder[vr->rung].div;
        double step = level == UM_VIEWER_LEVEL_HALF ? 1.0 : ladder[vr->rung].step;
        preview_options(&o, &vr->ro, div, step);
        umbra_tf *tf = tf_copy(vr->tf);
        if (level == UM_VIEWER_LEVEL_PREVIEW) vr->preview_gen = gen;
        else vr->half_gen = gen;
        vr->preview_busy = 1;
        pthread_mutex_unlock(&vr->mu);

        umbra_stats st;
        double ms;
        int rc = r ? render(vr, r, &img, &o, tf, &st, &ms, last_error, sizeof last_error) : -1;
        umbra_tf_free(tf);

        pthread_mutex_lock(&vr->mu);
        vr->preview_busy = 0;
        if (rc == 0 && level == UM_VIEWER_LEVEL_PREVIEW && interactive) {
            if (ms > PREVIEW_SLOW_MS && vr->rung > 0) vr->rung--;
            else if (ms < PREVIEW_FAST_MS && vr->rung < LADDER_TOP) vr->rung++;
        }
        pthread_cond_broadcast(&vr->cv);
        pthread_mutex_unlock(&vr->mu);
        if (rc == 0) {
            publish_image(vr, img, level, gen, o.step, ms, st.light_cached, &req);
        }
        pthread_mutex_lock(&vr->mu);
    }
    pthread_mutex_unlock(&vr->mu);
    umbra_image_free(img);
    umbra_renderer_free(r);
    return NULL;
}

/* The refine worker's progress callback: wait while a preview renders, so
 * that previews get the cores (halfangle and the light sweep call this
 * between slices/layers from the rendering thread); cancel the frame when
 * the viewer quits, so closing the window does not wait for it. */
static int pause_for_preview(void *user, const char *phase, double fraction)
{
    um_viewer_renderer *vr = user;
    (void)phase;
    (void)fraction;
    pthread_mutex_lock(&vr->mu);
    while (vr->preview_busy && !vr->quit) pthread_cond_wait(&vr->cv, &vr->mu);
    int quit = vr->quit;
    pthread_mutex_unlock(&vr->mu);
    return quit;
}

static void *refine_main(void *arg)
{
    um_viewer_renderer *vr = arg;
    umbra_renderer *r = umbra_renderer_new();
    if (r) umbra_renderer_set_debug(r, &vr->debug);
    umbra_image *img = NULL;        /* the last full render ... */
    unsigned long img_gen = 0;      /* ... and its request */
    char last_error[512] = "";
    pthread_mutex_lock(&vr->mu);
    for (;;) {
        shot *s = NULL;
        int full = 0;
        while (!vr->quit) {
            int held = 0;
            if (vr->shots) { s = vr->shots; vr->shots = s->next; break; }
            if (vr->gen && !vr->interactive && vr->full_gen != vr->gen) {
                if (now_ms() >= vr->hold_until) { full = 1; break; }
                held = 1;
            }
            wait_change(vr, held);
        }
        if (vr->quit) break;
        umbra_render_options o;
        umbra_tf *tf = NULL;
        unsigned long gen;
        if (full) {
            gen = vr->full_gen = vr->gen;
            o = vr->ro;
            tf = tf_copy(vr->tf);
        } else {
            gen = s->gen;
            o = s->ro;
        }
        pthread_mutex_unlock(&vr->mu);

        int rc = 0;
        if (!s || img_gen != gen || !img) {
            o.progress = pause_for_preview;
            o.progress_user = vr;
            umbra_stats st;
            double ms;
            rc = r ? render(vr, r, &img, &o, s ? s->tf : tf, &st, &ms, last_error, sizeof last_error) : -1;
            img_gen = rc ? 0 : gen;
            if (rc == 0) {
                pthread_mutex_lock(&vr->mu);
                vr->last_full_ms = ms;
                pthread_mutex_unlock(&vr->mu);
                publish_image(vr, img, UM_VIEWER_LEVEL_FULL, gen, o.step, ms, st.light_cached, &o);
            }
        }
        if (s) {
            if (rc == 0 && umbra_image_write(img, s->path, vr->background, vr->alpha) == 0)
                post(vr, s->announce, s->path, 0);
            else
                post(vr, umbra_error(), s->path, 1);
            free(s->path);
            free(s->announce);
            umbra_tf_free(s->tf);
            free(s);
        }
        umbra_tf_free(tf);
        pthread_mutex_lock(&vr->mu);
    }
    pthread_mutex_unlock(&vr->mu);
    umbra_image_free(img);
    umbra_renderer_free(r);
    return NULL;
}

um_viewer_renderer *um_viewer_renderer_start(const umbra_volume *vol, const double background[3], int alpha,
                                   const umbra_debug_options *debug, void (*wake)(void *user), void *wake_user)
{
    um_viewer_renderer *vr = calloc(1, sizeof *vr);
    if (!vr) return NULL;
    vr->vol = vol;
    vr->debug = *debug;
    memcpy(vr->background, background, sizeof vr->background);
    vr->alpha = alpha;
    vr->wake = wake;
    vr->wake_user = wake_user;
    vr->rung = LADDER_START;
    pthread_mutex_init(&vr->mu, NULL);
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);     /* as now_ms() */
    pthread_cond_init(&vr->cv, &ca);
    pthread_condattr_destroy(&ca);
    vr->have_preview = pthread_create(&vr->preview_thread, NULL, preview_main, vr) == 0;
    vr->have_refine = vr->have_preview && pthread_create(&vr->refine_thread, NULL, refine_main, vr) == 0;
    if (!vr->have_refine) {
        um_viewer_renderer_stop(vr);
        return NULL;
    }
    return vr;
}

void um_viewer_renderer_stop(um_viewer_renderer *vr)
{
    if (!vr) return;
    pthread_mutex_lock(&vr->mu);
    vr->quit = 1;
    pthread_cond_broadcast(&vr->cv);
    pthread_mutex_unlock(&vr->mu);
    if (vr->have_preview) pthread_join(vr->preview_thread, NULL);
    if (vr->have_refine) pthread_join(vr->refine_thread, NULL);
    um_viewer_frame_free(vr->ready);
    while (vr->shots) {
        shot *s = vr->shots;
        vr->shots = s->next;
        free(s->path);
        free(s->announce);
        umbra_tf_free(s->tf);
        free(s);
    }
    while (vr->msgs) {
        msg *m = vr->msgs;
        vr->msgs = m->next;
        free(m->text);
        free(m->path);
        free(m);
    }
    umbra_tf_free(vr->tf);
    pthread_cond_destroy(&vr->cv);
    pthread_mutex_destroy(&vr->mu);
    free(vr);
}

unsigned long um_viewer_renderer_submit(um_viewer_renderer *vr, const umbra_render_options *ro,
                                   const umbra_tf *tf, int interactive)
{
    umbra_tf *copy = tf_copy(tf);
    pthread_mutex_lock(&vr->mu);
    unsigned long gen = ++vr->gen;
    vr->ro = *ro;
    vr->ro.progress = NULL;
    vr->ro.progress_user = NULL;
    if (copy) {
        umbra_tf_free(vr->tf);
        vr->tf = copy;
    }
    vr->interactive = interactive;
    vr->hold_until = interactive || gen == 1 ? 0 : now_ms() + HOLD_MS;
    pthread_cond_broadcast(&vr->cv);
    pthread_mutex_unlock(&vr->mu);
    return gen;
}

void um_viewer_renderer_settle(um_viewer_renderer *vr)
{
    pthread_mutex_lock(&vr->mu);
    vr->interactive = 0;
    vr->hold_until = 0;            /* the user let go: refine now */
    pthread_cond_broadcast(&vr->cv);
    pthread_mutex_unlock(&vr->mu);
}

um_viewer_frame *um_viewer_renderer_take(um_viewer_renderer *vr)
{
    pthread_mutex_lock(&vr->mu);
    um_viewer_frame *f = vr->ready;
    vr->ready = NULL;
    pthread_mutex_unlock(&vr->mu);
    return f;
}

int um_viewer_renderer_screenshot(um_viewer_renderer *vr, const char *path, const char *announce)
{
    shot *s = calloc(1, sizeof *s);
    if (!s || !(s->path = strdup(path)) || !(s->announce = strdup(announce))) {
        if (s) { free(s->path); free(s); }
        return -1;
    }
    pthread_mutex_lock(&vr->mu);
    if (!vr->gen) {
        pthread_mutex_unlock(&vr->mu);
        free(s->path); free(s->announce); free(s);
        return -1;
    }
    s->ro = vr->ro;
    s->gen = vr->gen;
    s->tf = tf_copy(vr->tf);
    shot **tail = &vr->shots;
    while (*tail) tail = &(*tail)->next;
    *tail = s;
    pthread_cond_broadcast(&vr->cv);
    pthread_mutex_unlock(&vr->mu);
    return 0;
}

char *um_viewer_renderer_message(um_viewer_renderer *vr, int *failed, char **path)
{
    pthread_mutex_lock(&vr->mu);
    msg *m = vr->msgs;
    if (m) vr->msgs = m->next;
    pthread_mutex_unlock(&vr->mu);
    if (!m) return NULL;
    char *text = m->text;
    *failed = m->failed;
    if (path) *path = m->path;
    else free(m->path);
    free(m);
    return text;
}
