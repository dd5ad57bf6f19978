/* frame.c -- progress reports of a frame's phases, and their cancel. */
#include "render/frame/frame.h"
#include "umbra.h"

int um_progress(um_frame *fr, const char *phase, int64_t done, int64_t total, int worker)
{
    if (um_cancelled(fr)) return 1;
    if (!fr->opt->progress || worker != 0 || total <= 0) return 0;
    if (fr->opt->progress(fr->opt->progress_user, phase, (double)done / (double)total)) {
        atomic_store_explicit(&fr->cancelled, 1, memory_order_relaxed);
        return 1;
    }
    return 0;
}

int um_cancel_error(void)
{
    return umbra_error_set("cancelled by the progress callback");
}
