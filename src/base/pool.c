/* parallel.c -- a small persistent thread pool. The caller hands out a
 * range of task indices, split into one contiguous share per worker; each
 * worker takes tasks from the front of its own share (one atomic counter
 * each) and then steals from the others'. The shares fall the same way in
 * every run, so the slicer's rows mostly stay on the core that holds
 * their data from the slice before (with one counter for all, rows hop
 * between cores). Each task
 * writes only its own output, so results never depend on which worker
 * ran what (bit-identical images for any thread count).
 *
 * Half-angle slicing runs two short parallel phases per slice, a thousand
 * or more per frame, some of a few microseconds. So helpers wait by
 * spinning briefly before sleeping on a condition variable, and the caller
 * waits only for helpers that joined the run: a helper still asleep (a
 * wake-up through the kernel takes longer than such a phase) is not waited
 * for, and simply finds the work done, or joins a later run.
 *
 * The protocol: `generation` is odd while the caller sets a run up, even
 * once it is published. A helper joins a published run by incrementing
 * `active` and then checking the generation has not changed (else it backs
 * off); the caller sets a run up only when `active` is 0 (no helper is in
 * the previous one), and returns from it when `active` is 0 again. */
#include "base/pool.h"
#include "umbra.h"

#include <stdio.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define CPU_RELAX() _mm_pause()
#else
#define CPU_RELAX() ((void)0)
#endif

enum { SPIN = 4000, MAX_WORKERS = 64 };

/* Each worker's share of a run's tasks: a contiguous range it takes from
 * the front, the others steal from when theirs is done. */
typedef struct {
    _Alignas(64) atomic_llong next;
    int64_t end;
} share;

struct um_pool {
    int nthreads;                  /* including the caller */
    pthread_t *threads;
    pthread_mutex_t mu;
    pthread_cond_t start, done;
    atomic_ulong generation;       /* odd: a run is being set up; even: published */
    atomic_int active;             /* helpers inside the current run */
    atomic_int quit;
    void (*fn)(void *, int64_t, int);
    void *ctx;
    int64_t ntasks;
    share *shares;                 /* nthreads of them */
};

typedef struct { um_pool *p; int id; } worker_arg;

/* Own share first, then the others' in turn. */
static void work(um_pool *p, int id)
{
    for (int k = 0; k < p->nthreads; k++) {
        share *sh = &p->shares[(id + k) % p->nthreads];
        for (;;) {
            int64_t t = atomic_fetch_add(&sh->next, 1);
            if (t >= sh->end) break;
            p->fn(p->ctx, t, id);
        }
    }
}

/* A published run the helper has not joined yet. */
static int new_run(um_pool *p, unsigned long seen)
{
    unsigned long g = atomic_load(&p->generation);
    return g != seen && !(g & 1);
}

/* A helper leaves a run (or backs off from one it came too late for):
 * the last one out wakes the caller, which may be asleep in wait_idle
 * for exactly this. Backing off without it lost that wake-up, and the
 * caller slept for ever (test_tsan's pool test found it under TSan). */
static void leave(um_pool *p)
{
    if (atomic_fetch_sub(&p->active, 1) == 1) {
        pthread_mutex_lock(&p->mu);
        pthread_cond_signal(&p->done);
        pthread_mutex_unlock(&p->mu);
    }
}

static void *worker_main(void *arg)
{
    worker_arg *wa = arg;
    um_pool *p = wa->p;
    int id = wa->id;
    unsigned long seen = 0;
    free(wa);
    for (;;) {
        for (int i = 0; i < SPIN && !new_run(p, seen) && !atomic_load(&p->quit); i++) CPU_RELAX();
        if (!new_run(p, seen) && !atomic_load(&p->quit)) {
            pthread_mutex_lock(&p->mu);
            while (!atomic_load(&p->quit) && !new_run(p, seen)) pthread_cond_wait(&p->start, &p->mu);
            pthread_mutex_unlock(&p->mu);
        }
        if (atomic_load(&p->quit)) break;
        unsigned long g = atomic_load(&p->generation);
        atomic_fetch_add(&p->active, 1);
        if (atomic_load(&p->generation) != g || (g & 1)) {     /* the run moved on: back off */
            leave(p);
            continue;
        }
        seen = g;
        work(p, id);
        leave(p);
    }
    return NULL;
}

/* Wait until no helper is inside a run. */
static void wait_idle(um_pool *p)
{
    for (int i = 0; i < SPIN && atomic_load(&p->active) > 0; i++) CPU_RELAX();
    if (atomic_load(&p->active) == 0) return;
    pthread_mutex_lock(&p->mu);
    while (atomic_load(&p->active) > 0) pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
}

um_pool *um_pool_new(int threads)
{
    um_pool *p = calloc(1, sizeof *p);
    if (!p) { umbra_error_set("out of memory creating threads"); return NULL; }
    if (threads < 1) threads = 1;
    if (threads > MAX_WORKERS) threads = MAX_WORKERS;
    p->nthreads = threads;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->start, NULL);
    pthread_cond_init(&p->done, NULL);
    atomic_init(&p->generation, 0);
    atomic_init(&p->active, 0);
    atomic_init(&p->quit, 0);
    p->threads = calloc((size_t)threads, sizeof *p->threads);
    p->shares = aligned_alloc(64, (size_t)threads * sizeof *p->shares);
    if (!p->threads || !p->shares) {
        free(p->threads);
        free(p->shares);
        free(p);
        umbra_error_set("out of memory creating threads");
        return NULL;
    }
    for (int i = 0; i < threads; i++) { atomic_init(&p->shares[i].next, 0); p->shares[i].end = 0; }
    for (int i = 1; i < threads; i++) {
        worker_arg *wa = malloc(sizeof *wa);
        if (!wa || (wa->p = p, wa->id = i, pthread_create(&p->threads[i], NULL, worker_main, wa) != 0)) {
            free(wa);
            p->nthreads = i;          /* run with the threads we got */
            break;
        }
    }
    return p;
}

void um_pool_free(um_pool *p)
{
    if (!p) return;
    pthread_mutex_lock(&p->mu);
    atomic_store(&p->quit, 1);
    pthread_cond_broadcast(&p->start);
    pthread_mutex_unlock(&p->mu);
    for (int i = 1; i < p->nthreads; i++) pthread_join(p->threads[i], NULL);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->start);
    pthread_cond_destroy(&p->done);
    free(p->threads);
    free(p->shares);
    free(p);
}

int um_pool_threads(const um_pool *p) { return p->nthreads; }

void um_pool_run(um_pool *p, int64_t ntasks, void (*fn)(void *, int64_t, int), void *ctx)
{
    if (ntasks <= 0) return;
    if (p->nthreads == 1 || ntasks == 1) {
        for (int64_t t = 0; t < ntasks; t++) fn(ctx, t, 0);
        return;
    }
    atomic_fetch_add(&p->generation, 1);      /* odd: setting up; late joiners back off */
    wait_idle(p);
    p->fn = fn;
    p->ctx = ctx;
    p->ntasks = ntasks;
    for (int i = 0; i < p->nthreads; i++) {
        p->shares[i].end = ntasks * (i + 1) / p->nthreads;
        atomic_store(&p->shares[i].next, ntasks * i / p->nthreads);
    }
    pthread_mutex_lock(&p->mu);
    atomic_fetch_add(&p->generation, 1);      /* even: published */
    pthread_cond_broadcast(&p->start);
    pthread_mutex_unlock(&p->mu);
    work(p, 0);
    wait_idle(p);
}
