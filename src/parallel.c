/* parallel.c -- a small persistent thread pool. The caller hands out a
 * range of task indices; workers take them from one atomic counter. Each
 * task writes only its own output, so results never depend on which
 * worker ran what (bit-identical images for any thread count). */
#include "internal.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>

struct umbra_pool {
    int nthreads;                  /* including the caller */
    pthread_t *threads;
    pthread_mutex_t mu;
    pthread_cond_t start, done;
    unsigned long generation;      /* bumped for every run */
    int busy;                      /* helpers still working on this run */
    int quit;
    void (*fn)(void *, int64_t, int);
    void *ctx;
    int64_t ntasks;
    atomic_llong next;
};

typedef struct { umbra_pool *p; int id; } worker_arg;

static void work(umbra_pool *p, int id)
{
    for (;;) {
        int64_t t = atomic_fetch_add(&p->next, 1);
        if (t >= p->ntasks) break;
        p->fn(p->ctx, t, id);
    }
}

static void *worker_main(void *arg)
{
    worker_arg *wa = arg;
    umbra_pool *p = wa->p;
    int id = wa->id;
    unsigned long seen = 0;
    free(wa);
    pthread_mutex_lock(&p->mu);
    for (;;) {
        while (!p->quit && p->generation == seen) pthread_cond_wait(&p->start, &p->mu);
        if (p->quit) break;
        seen = p->generation;
        pthread_mutex_unlock(&p->mu);
        work(p, id);
        pthread_mutex_lock(&p->mu);
        if (--p->busy == 0) pthread_cond_signal(&p->done);
    }
    pthread_mutex_unlock(&p->mu);
    return NULL;
}

umbra_pool *umbra_pool_new(int threads)
{
    umbra_pool *p = calloc(1, sizeof *p);
    if (!p) { umbra_error_set("out of memory creating threads"); return NULL; }
    if (threads < 1) threads = 1;
    p->nthreads = threads;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->start, NULL);
    pthread_cond_init(&p->done, NULL);
    p->threads = calloc((size_t)threads, sizeof *p->threads);
    if (!p->threads) { free(p); umbra_error_set("out of memory creating threads"); return NULL; }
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

void umbra_pool_free(umbra_pool *p)
{
    if (!p) return;
    pthread_mutex_lock(&p->mu);
    p->quit = 1;
    pthread_cond_broadcast(&p->start);
    pthread_mutex_unlock(&p->mu);
    for (int i = 1; i < p->nthreads; i++) pthread_join(p->threads[i], NULL);
    pthread_mutex_destroy(&p->mu);
    pthread_cond_destroy(&p->start);
    pthread_cond_destroy(&p->done);
    free(p->threads);
    free(p);
}

int umbra_pool_threads(const umbra_pool *p) { return p->nthreads; }

void umbra_pool_run(umbra_pool *p, int64_t ntasks, void (*fn)(void *, int64_t, int), void *ctx)
{
    if (ntasks <= 0) return;
    if (p->nthreads == 1 || ntasks == 1) {
        for (int64_t t = 0; t < ntasks; t++) fn(ctx, t, 0);
        return;
    }
    pthread_mutex_lock(&p->mu);
    p->fn = fn;
    p->ctx = ctx;
    p->ntasks = ntasks;
    atomic_store(&p->next, 0);
    p->busy = p->nthreads - 1;
    p->generation++;
    pthread_cond_broadcast(&p->start);
    pthread_mutex_unlock(&p->mu);
    work(p, 0);
    pthread_mutex_lock(&p->mu);
    while (p->busy > 0) pthread_cond_wait(&p->done, &p->mu);
    pthread_mutex_unlock(&p->mu);
}
