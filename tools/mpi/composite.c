/* composite.c -- sort-last compositing with IceT (composite.h). IceT's
 * BLEND mode takes colours premultiplied by alpha, as umbra's images are,
 * and with ORDERED_COMPOSITE it applies "over" in icetCompositeOrder's
 * order. One tile, the whole image, displayed on rank 0. */
#include "composite.h"

#include <IceT.h>
#include <IceTMPI.h>
#include <stdio.h>
#include <string.h>

int um_mpi_composite(MPI_Comm comm, const int *order, umbra_image *img, um_composite_stats *st,
                     char *msg, size_t msg_size)
{
    int rank;
    MPI_Comm_rank(comm, &rank);
    IceTCommunicator icomm = icetCreateMPICommunicator(comm);
    IceTContext ctx = icetCreateContext(icomm);
    icetDiagnostics(ICET_DIAG_ERRORS);
    icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
    icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);
    icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
    icetEnable(ICET_ORDERED_COMPOSITE);
    icetDisable(ICET_CORRECT_COLORED_BACKGROUND);
    icetResetTiles();
    icetAddTile(0, 0, img->width, img->height, 0);
    icetStrategy(ICET_STRATEGY_SEQUENTIAL);
    icetSingleImageStrategy(ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC);
    int size;
    MPI_Comm_size(comm, &size);
    IceTInt ranks[4096];
    if (size > (int)(sizeof ranks / sizeof ranks[0])) {
        snprintf(msg, msg_size, "at most %zu ranks", sizeof ranks / sizeof ranks[0]);
        icetDestroyContext(ctx);
        icetDestroyMPICommunicator(icomm);
        return -1;
    }
    for (int i = 0; i < size; i++) ranks[i] = order[i];
    icetCompositeOrder(ranks);
    /* No geometry bounds: every pixel of every rank's image counts. */
    static const IceTDouble identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    static const IceTFloat none[4] = {0, 0, 0, 0};
    IceTImage out = icetCompositeImage(img->rgba, NULL, NULL, identity, identity, none);
    int rc = 0;
    if (rank == 0) {
        if (icetImageIsNull(out) || icetImageGetNumPixels(out) != (IceTSizeType)img->width * img->height) {
            snprintf(msg, msg_size, "IceT returned no composited image");
            rc = -1;
        } else {
            memcpy(img->rgba, icetImageGetColorcf(out), (size_t)img->width * img->height * 4 * sizeof(float));
        }
    }
    IceTDouble ms = 0, bytes = 0;
    icetGetDoublev(ICET_COMPOSITE_TIME, &ms);
    IceTInt b = 0;
    icetGetIntegerv(ICET_BYTES_SENT, &b);
    bytes = (double)b;
    if (st) { st->ms = ms * 1e3; st->bytes = bytes; }
    icetDestroyContext(ctx);
    icetDestroyMPICommunicator(icomm);
    return rc;
}
