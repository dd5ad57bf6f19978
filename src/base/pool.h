/* pool.h -- a persistent thread pool (pool.c). */
#ifndef UMBRA_BASE_POOL_H
#define UMBRA_BASE_POOL_H

#include <stdint.h>

typedef struct um_pool um_pool;
um_pool *um_pool_new(int threads);
void um_pool_free(um_pool *p);
int um_pool_threads(const um_pool *p);
/* Run fn(ctx, task, worker) for task = 0..ntasks-1 on all workers (the
 * caller is worker 0); returns when all are done. Which worker runs a
 * task varies, so results must not depend on it. */
void um_pool_run(um_pool *p, int64_t ntasks,
                    void (*fn)(void *ctx, int64_t task, int worker), void *ctx);

#endif
