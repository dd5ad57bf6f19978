/* main.c -- umbra-mpi: sort-last distributed rendering (docs/NOTES.md,
 * "Distributed rendering"). Under mpirun every rank parses the same
 * command line as umbra render (tools/cli), takes its brick of a k-d
 * decomposition (decompose.c, brick_load.c), renders it as its part of the
 * whole volume (umbra_render_options.have_brick), and IceT blends the
 * ranks' images front to back (composite.c); rank 0 adds the background
 * and writes the image through umbra's atomic writer. A program of its
 * own, so that umbra never links MPI. Each phase ends with um_mpi_agree:
 * a rank's failure stops every rank, with one message and no output. */
#include "agree.h"
#include "brick_load.h"
#include "composite.h"
#include "decompose.h"
#include "exchange.h"
#include "cli/args.h"
#include "cli/fail.h"
#include "cli/input.h"
#include "cli/options.h"
#include "render/core/camera.h"
#include "base/sys.h"
#include "umbra.h"

#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char usage[] =
"umbra-mpi " UMBRA_VERSION " -- umbra render, distributed over MPI ranks (sort-last, IceT)\n"
"\n"
"usage:\n"
"  mpirun -np N umbra-mpi render INPUT -o OUT.png|OUT.pfm [render options]\n"
"\n"
"Every rank renders one brick of a k-d decomposition of the volume (the\n"
"volume's box split along its longest axis, in proportion to the ranks on\n"
"each side) with the whole volume's camera and sample positions; IceT\n"
"blends the ranks' images front to back and rank 0 writes the image. The\n"
"options are umbra render's (umbra --help), with these limits:\n"
"  --shadows none           the default here\n"
"  --shadows lightvolume    the light grid swept across the ranks in light order\n"
"                           (each rank its own nodes, layers exchanged with its\n"
"                           neighbours; bricks behind each other along the light\n"
"                           wait for each other); with --ert 1 umbra render's\n"
"                           lightvolume image up to rounding\n"
"                           halfangle and raymarch are refused (they need light\n"
"                           from the other bricks ray by ray)\n"
"  --mode composite, --classify post; no --orientation-marker, --scalar-bar,\n"
"  --turntable, --path, label maps (--labels, --tf labels), --channel or --rgba\n"
"  --ert A                  early termination acts within each brick (a pixel\n"
"                           differs from umbra render's by at most 1 - A; --ert 1:\n"
"                           the same image up to rounding)\n"
"  --stats                  one JSON line per rank: brick, times (the light sweep's\n"
"                           and its waiting), bytes sent, peak memory\n"
"Each rank reads only its brick's rows of raw-encoded files (--raw, NRRD and\n"
"MetaImage raw in one file, uncompressed NIfTI, .vvd, .dat); other files it\n"
"loads whole and keeps its brick.\n"
"umbra itself does not link MPI: this is the distributed program.\n"
"Running as root needs mpirun --allow-run-as-root.\n";

static const char *const image_exts[] = {".png", ".pfm", NULL};

/* The options umbra-mpi takes beyond what umbra render checks; 0 or 1
 * after um_cli_fail. */
static int check_cli(um_cli *c)
{
    if (c->positional_count != 1) return um_cli_fail("render needs one INPUT (usage: umbra-mpi render INPUT -o OUT.png)");
    if (!c->output) return um_cli_fail("render needs an output: -o OUT.png or -o OUT.pfm");
    c->input = c->positional[0];
    if (!c->have_shadows) c->ro.shadows = UMBRA_SHADOWS_NONE;
    if (c->ro.shadows != UMBRA_SHADOWS_NONE && c->ro.shadows != UMBRA_SHADOWS_LIGHTVOLUME)
        return um_cli_fail("--shadows %s is not done across ranks (it needs light from the other bricks): "
                           "umbra-mpi renders --shadows none or lightvolume", umbra_shadows_name(c->ro.shadows));
    if (c->turntable || c->path) return um_cli_fail("umbra-mpi renders one image: no --turntable or --path");
    if (c->labels || c->label_table || (c->tf && !strcmp(c->tf, "labels")))
        return um_cli_fail("umbra-mpi draws no label maps (--labels, --label-table, --tf labels): each rank would "
                           "need the labels' brick too");
    if (c->nchannels || c->rgba)
        return um_cli_fail("umbra-mpi draws no channels or colour volumes (--channel, --rgba): each rank would "
                           "need their bricks too");
    return 0;
}

/* The bricks' front-to-back order for this view. */
static int view_order(const um_kd *kd, const umbra_volume *brick, const umbra_render_options *ro, int *order)
{
    umbra_volume whole = *brick;
    for (int a = 0; a < 3; a++) whole.dims[a] = ro->whole_dims[a];
    whole.data = NULL;
    um_camera cam;
    if (um_camera_setup(&cam, ro, &whole)) return -1;
    double dir[3], eye[3];
    for (int a = 0; a < 3; a++) {
        dir[a] = cam.forward[a] / whole.spacing[a];
        eye[a] = (cam.eye[a] - whole.origin[a]) / whole.spacing[a];
    }
    um_kd_order(kd, dir, cam.perspective ? eye : NULL, order);
    return 0;
}

typedef struct {
    int rank, size;
    um_cli c;
    um_kd kd;
    umbra_volume *brick;
    umbra_tf *tf;
    umbra_renderer *r;
    umbra_image *img;
    int *order;
    um_light_ex lx;          /* lightvolume: the grid's layers between the ranks */
    umbra_light_exchange lxo;
    int read_whole;          /* the file was read whole, the brick cut out */
    char msg[1024];
} run_state;

/* One rank's render; 0, or 1 after the ranks agreed on a failure. */
static int run(run_state *s, int argc, char **argv)
{
    um_cli *c = &s->c;
    um_cli_init(c);
    int failed = um_cli_parse(c, argc, argv, 2) || check_cli(c);
    if (um_mpi_agree(MPI_COMM_WORLD, failed, s->msg)) return 1;
    /* The output's folder and name before anything is read. */
    failed = s->rank == 0 && (um_cli_check_output(c->output, image_exts) || um_cli_save_scene());
    if (um_mpi_agree(MPI_COMM_WORLD, failed, s->msg)) return 1;

    double t0 = MPI_Wtime();
    int64_t whole_dims[3] = {0, 0, 0};
    s->brick = um_brick_load(c->input, &c->load, &c->ro, s->rank, s->size, &s->kd, whole_dims, &s->read_whole);
    failed = !s->brick && um_cli_fail("%s", umbra_error());
    if (um_mpi_agree(MPI_COMM_WORLD, failed, s->msg)) return 1;
    const um_brick *b = &s->kd.bricks[s->rank];
    c->ro.have_brick = 1;
    for (int a = 0; a < 3; a++) {
        c->ro.whole_dims[a] = whole_dims[a];
        c->ro.brick_offset[a] = b->lo[a];
        c->ro.own_lo[a] = b->own_lo[a];
        c->ro.own_hi[a] = b->own_hi[a];
    }
    /* The TF's defaults and the classification need the whole volume's
     * statistics. */
    if (um_brick_stats(MPI_COMM_WORLD, s->brick, b, s->msg, sizeof s->msg)) failed = 1;
    if (um_mpi_agree(MPI_COMM_WORLD, failed, s->msg)) return 1;
    double t_load = MPI_Wtime();

    const char *tfname = c->tf ? c->tf : "gray";
    s->tf = umbra_tf_from_arg(tfname, s->brick);
    failed = !s->tf && um_cli_fail("%s", umbra_error());
    if (!failed && c->ngradient > 0) {
        if (umbra_tf_set_gradient_opacity(s->tf, c->gradient, c->ngradient)) failed = um_cli_fail("%s", umbra_error());
        else s->tf->ignored_gradient = 0;
    }
    if (!failed && s->rank == 0 && !c->quiet) {
        char warning[512];
        if (s->tf->ignored_gradient)
            fprintf(stderr, "umbra-mpi: warning: '%s' has a gradient opacity, which umbra does not apply\n", tfname);
        if (umbra_tf_check(s->tf, s->brick, warning, sizeof warning)) fprintf(stderr, "umbra-mpi: warning: %s\n", warning);
    }
    if (!failed && c->ro.named_view != UMBRA_VIEW_NONE && !c->ro.index_space && s->brick->space == UMBRA_SPACE_NONE)
        failed = um_cli_fail("'%s' names no anatomical space, so it has no %s side: use --view AZ,EL", c->input,
                             umbra_view_name(c->ro.named_view));
    if (um_mpi_agree(MPI_COMM_WORLD, failed, s->msg)) return 1;

    s->img = umbra_image_new(c->ro.width, c->ro.height);
    s->r = umbra_renderer_new();
    s->order = malloc((size_t)s->size * sizeof *s->order);
    umbra_stats st;
    memset(&st, 0, sizeof st);
    um_light_ex_init(&s->lx, &s->lxo, MPI_COMM_WORLD, s->msg, sizeof s->msg);
    if (c->ro.shadows == UMBRA_SHADOWS_LIGHTVOLUME) c->ro.light_exchange = &s->lxo;
    failed = !s->img || !s->r || !s->order || umbra_renderer_set_debug(s->r, &c->debug) ||
             umbra_render(s->r, s->brick, s->tf, &c->ro, s->img, &st) ||
             view_order(&s->kd, s->brick, &c->ro, s->order);
    /* The light sweep's start is a verdict of its own (exchange.c): a rank
     * that failed before it met the others there through this agree; when
     * they agreed there on a failure, nothing collective follows. */
    if (s->lx.agreed < 0) return 1;
    if (failed) um_cli_fail("%s", !s->order ? "out of memory" : umbra_error());
    if (um_mpi_agree(MPI_COMM_WORLD, failed, s->msg)) return 1;
    double t_render = MPI_Wtime();

    um_composite_stats cs = {0, 0};
    failed = um_mpi_composite(MPI_COMM_WORLD, s->order, s->img, &cs, s->msg, sizeof s->msg) != 0;
    if (!failed && s->rank == 0 && umbra_image_write(s->img, c->output, c->background, c->alpha))
        failed = um_cli_fail("%s", umbra_error());
    if (um_mpi_agree(MPI_COMM_WORLD, failed, s->msg)) return 1;
    double t_end = MPI_Wtime();
    if (c->stats) {
        const um_brick *b = &s->kd.bricks[s->rank];
        printf("{\"rank\":%d,\"ranks\":%d,\"brick_lo\":[%lld,%lld,%lld],\"brick_hi\":[%lld,%lld,%lld],"
               "\"ms_load\":%.3f,\"ms_render\":%.3f,\"ms_composite\":%.3f,\"ms_total\":%.3f,"
               "\"icet_ms\":%.3f,\"icet_bytes_sent\":%.0f,\"samples\":%lld,\"ms_light\":%.3f,\"ms_light_wait\":%.3f,"
               "\"light_bytes_sent\":%.0f,\"light_grid_bytes\":%zu,\"read_whole\":%s,\"peak_rss_mib\":%.1f}\n",
               s->rank, s->size, (long long)b->lo[0], (long long)b->lo[1], (long long)b->lo[2],
               (long long)b->hi[0], (long long)b->hi[1], (long long)b->hi[2], (t_load - t0) * 1e3,
               (t_render - t_load) * 1e3, (t_end - t_render) * 1e3, (t_end - t0) * 1e3, cs.ms, cs.bytes,
               (long long)st.samples, st.ms_light, s->lx.ms_wait, s->lx.bytes_sent, st.light_bytes,
               s->read_whole ? "true" : "false", um_peak_rss_mib());
        fflush(stdout);
    }
    return 0;
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    run_state s;
    memset(&s, 0, sizeof s);
    MPI_Comm_rank(MPI_COMM_WORLD, &s.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &s.size);
    int rc;
    int help = argc < 2 || !strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help");
    for (int i = 2; i < argc; i++) help |= !strcmp(argv[i], "--help") || !strcmp(argv[i], "-h");
    if (help) {
        if (s.rank == 0) fputs(usage, argc < 2 ? stderr : stdout);
        rc = argc < 2;
    } else if (argc >= 2 && !strcmp(argv[1], "--version")) {
        if (s.rank == 0) printf("umbra-mpi %s\n", UMBRA_VERSION);
        rc = 0;
    } else if (strcmp(argv[1], "render")) {
        if (s.rank == 0) fprintf(stderr, "umbra-mpi: unknown command '%s' (umbra-mpi does render; see umbra-mpi --help)\n", argv[1]);
        rc = 1;
    } else {
        /* Every rank's messages into its buffer: um_mpi_agree prints one. */
        um_cli_set_command(NULL);
        um_cli_capture(s.msg, sizeof s.msg);
        um_scene_args ex = {0};
        int failed = um_cli_expand_args(&argc, &argv, &ex);
        rc = um_mpi_agree(MPI_COMM_WORLD, failed, s.msg) ? 1 : run(&s, argc, argv);
        um_scene_args_free(&ex);
    }
    umbra_image_free(s.img);
    umbra_renderer_free(s.r);
    umbra_tf_free(s.tf);
    umbra_volume_free(s.brick);
    um_kd_free(&s.kd);
    um_light_ex_free(&s.lx);
    free(s.order);
    MPI_Finalize();
    return rc;
}
