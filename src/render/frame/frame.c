/* frame.c -- progress reports of a frame's phases. */
#include "render/frame/frame.h"
#include "umbra.h"

void um_progress(um_frame *fr, const char *phase, int64_t done, int64_t total, int worker)
{
    if (!fr->opt->progress || worker != 0 || total <= 0) return;
    fr->opt->progress(fr->opt->progress_user, phase, (double)done / (double)total);
}
