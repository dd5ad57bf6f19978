/* pool.h -- a persistent thread pool (pool.c). */
#ifndef UMBRA_BASE_POOL_H
#define UMBRA_BASE_POOL_H

#include <stdint.h>

typedef struct umbra_pool umbra_pool;
umbra_pool *umbra_pool_new(int threads);
void umbra_pool_free(umbra_pool *p);
int umbra_pool_threads(const umbra_pool *p);
/* Run fn(ctx, task, worker) for task = 0..ntasks-1 on all workers (the
 * caller is worker 0); returns when all are done. Which worker runs a
 * task varies, so results must not depend on it. */
void umbra_pool_run(umbra_pool *p, int64_t ntasks,
                    void (*fn)(void *ctx, int64_t task, int worker), void *ctx);

#endif
