/* test_world.c -- world space (DESIGN 6, issue #22 item 1): one asymmetric
 * phantom in patient space (LPS), stored as a NRRD in LPS, a NRRD in LPS
 * whose z axis is flipped (a reflection), a MetaImage with a flipping
 * TransformMatrix and AnatomicalOrientation, an oblique NRRD in LPS, a
 * NIfTI in RAS with an oblique qform, and a DICOM series (GDCM, oblique in-plane), must render to the
 * same image from each named view, with the phantom's parts where anatomy
 * says; --space index draws the index frame; info names the space; convert
 * writes a NRRD in left-posterior-superior whose corner voxels Teem places
 * where the source's are. */
#include "testutil.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <nifti2_io.h>
#include <teem/nrrd.h>

/* The grid (every file's, in its own layout) and the phantom's centre. */
#define NX 40
#define NY 36
#define NZ 44
static const int64_t DIMS[3] = {NX, NY, NZ};
static const double SP[3] = {1.0, 1.1, 0.9};
static const double C[3] = {12.5, -30, 40};     /* LPS, mm */
static char dir[256];

static const char *path_of(const char *name)
{
    static char buf[8][512];
    static int i;
    i = (i + 1) % 8;
    snprintf(buf[i], sizeof buf[i], "%s/%s", dir, name);
    return buf[i];
}

static double logistic(double x) { return 1 / (1 + exp(-x)); }

/* The phantom at an LPS position: a round body at the centre, a bar from
 * it towards the patient's left (+x), a ball at superior-anterior
 * (+z, -y). */
static double phantom(const double p[3])
{
    double x = p[0] - C[0], y = p[1] - C[1], z = p[2] - C[2];
    double body = 500 * exp(-(x * x + y * y + z * z) / (2 * 3.0 * 3.0));
    double bar = 900 * exp(-(y * y + z * z) / (2 * 1.6 * 1.6)) * logistic(x / 1.0) * logistic((11 - x) / 1.0);
    double by = y + 8, bz = z - 9;
    double ball = 800 * exp(-(x * x + by * by + bz * bz) / (2 * 2.4 * 2.4));
    return body + bar + ball;
}

/* A file's placement: voxel i at origin + D (i * SP), D's columns the axes. */
typedef struct { double origin[3], d[3][3]; } placement;

static void position(const placement *pl, int i, int j, int k, double p[3])
{
    const double idx[3] = {i * SP[0], j * SP[1], k * SP[2]};
    for (int r = 0; r < 3; r++) p[r] = pl->origin[r] + pl->d[r][0] * idx[0] + pl->d[r][1] * idx[1] + pl->d[r][2] * idx[2];
}

/* The origin that puts the grid's centre on C. */
static void centre_on_c(placement *pl)
{
    for (int r = 0; r < 3; r++) {
        pl->origin[r] = C[r];
        for (int a = 0; a < 3; a++) pl->origin[r] -= pl->d[r][a] * 0.5 * (DIMS[a] - 1) * SP[a];
    }
}

/* The phantom sampled on a placement's grid, uint16, x fastest. */
static uint16_t *sample(const placement *pl)
{
    uint16_t *v = malloc(sizeof(uint16_t) * NX * NY * NZ);
    for (int k = 0; k < NZ; k++)
        for (int j = 0; j < NY; j++)
            for (int i = 0; i < NX; i++) {
                double p[3];
                position(pl, i, j, k, p);
                v[i + NX * (j + NY * k)] = (uint16_t)lround(phantom(p));
            }
    return v;
}

static void write_file(const char *name, const char *header, const void *data, size_t n)
{
    FILE *f = fopen(path_of(name), "wb");
    if (!f) { perror(name); exit(2); }
    fputs(header, f);
    if (data) fwrite(data, 1, n, f);
    fclose(f);
}

static const size_t BYTES = sizeof(uint16_t) * NX * NY * NZ;

/* A NRRD with a space: line (or "space dimension: 3" when space is NULL). */
static void write_nrrd(const char *name, const char *space, const placement *pl)
{
    uint16_t *v = sample(pl);
    char h[1024];
    snprintf(h, sizeof h,
             "NRRD0004\ntype: ushort\ndimension: 3\nsizes: %d %d %d\n%s%s%s"
             "space directions: (%.17g,%.17g,%.17g) (%.17g,%.17g,%.17g) (%.17g,%.17g,%.17g)\n"
             "space origin: (%.17g,%.17g,%.17g)\nendian: little\nencoding: raw\n\n",
             NX, NY, NZ, space ? "space: " : "space dimension: 3", space ? space : "", "\n",
             pl->d[0][0] * SP[0], pl->d[1][0] * SP[0], pl->d[2][0] * SP[0],
             pl->d[0][1] * SP[1], pl->d[1][1] * SP[1], pl->d[2][1] * SP[1],
             pl->d[0][2] * SP[2], pl->d[1][2] * SP[2], pl->d[2][2] * SP[2],
             pl->origin[0], pl->origin[1], pl->origin[2]);
    write_file(name, h, v, BYTES);
    free(v);
}

/* A MetaImage (ITK: LPS; TransformMatrix lists each axis's direction). */
static void write_mhd(const char *name, const placement *pl, const char *orientation)
{
    uint16_t *v = sample(pl);
    char h[1024];
    snprintf(h, sizeof h,
             "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
             "CompressedData = False\nTransformMatrix = %g %g %g %g %g %g %g %g %g\n"
             "Offset = %.17g %.17g %.17g\nCenterOfRotation = 0 0 0\nAnatomicalOrientation = %s\n"
             "ElementSpacing = %.17g %.17g %.17g\nDimSize = %d %d %d\nElementType = MET_USHORT\n"
             "ElementDataFile = LOCAL\n",
             pl->d[0][0], pl->d[1][0], pl->d[2][0], pl->d[0][1], pl->d[1][1], pl->d[2][1],
             pl->d[0][2], pl->d[1][2], pl->d[2][2], pl->origin[0], pl->origin[1], pl->origin[2],
             orientation, SP[0], SP[1], SP[2], NX, NY, NZ);
    write_file(name, h, v, BYTES);
    free(v);
}

/* A NIfTI-1 in RAS with a qform rotating by angle about axis (through the
 * grid's centre); *pl becomes its placement in LPS, from niftilib's
 * reading of the stored (float) quaternion. */
static void write_nifti(const char *name, double angle, const double axis[3], placement *pl)
{
    nifti_1_header h;
    memset(&h, 0, sizeof h);
    h.sizeof_hdr = 348;
    h.dim[0] = 3; h.dim[1] = NX; h.dim[2] = NY; h.dim[3] = NZ;
    h.dim[4] = h.dim[5] = h.dim[6] = h.dim[7] = 1;
    h.datatype = DT_UINT16;
    h.bitpix = 16;
    h.pixdim[0] = 1;       /* qfac */
    for (int a = 0; a < 3; a++) h.pixdim[1 + a] = (float)SP[a];
    h.vox_offset = 352;
    h.qform_code = 1;
    h.sform_code = 0;
    h.xyzt_units = NIFTI_UNITS_MM;
    double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]), s = sin(angle / 2);
    h.quatern_b = (float)(s * axis[0] / n);
    h.quatern_c = (float)(s * axis[1] / n);
    h.quatern_d = (float)(s * axis[2] / n);
    memcpy(h.magic, "n+1\0", 4);
    /* The offset that puts the centre on C (RAS: -Cx, -Cy, Cz). */
    nifti_dmat44 m = nifti_quatern_to_dmat44(h.quatern_b, h.quatern_c, h.quatern_d, 0, 0, 0,
                                             h.pixdim[1], h.pixdim[2], h.pixdim[3], 1);
    const double cras[3] = {-C[0], -C[1], C[2]};
    double off[3];
    for (int r = 0; r < 3; r++) {
        off[r] = cras[r];
        for (int a = 0; a < 3; a++) off[r] -= m.m[r][a] * 0.5 * (DIMS[a] - 1);
    }
    h.qoffset_x = (float)off[0];
    h.qoffset_y = (float)off[1];
    h.qoffset_z = (float)off[2];
    m = nifti_quatern_to_dmat44(h.quatern_b, h.quatern_c, h.quatern_d, h.qoffset_x, h.qoffset_y, h.qoffset_z,
                                h.pixdim[1], h.pixdim[2], h.pixdim[3], 1);
    for (int r = 0; r < 3; r++) {
        const double flip = r < 2 ? -1 : 1;      /* RAS -> LPS */
        pl->origin[r] = flip * m.m[r][3];
        for (int a = 0; a < 3; a++) pl->d[r][a] = flip * m.m[r][a] / h.pixdim[1 + a];
    }
    uint16_t *v = sample(pl);
    FILE *f = fopen(path_of(name), "wb");
    fwrite(&h, sizeof h, 1, f);
    const char ext[4] = {0, 0, 0, 0};
    fwrite(ext, 4, 1, f);
    fwrite(v, 1, BYTES, f);
    fclose(f);
    free(v);
}

/* A DICOM series through the GDCM writer program. */
static int write_dicom(const char *name, const placement *pl)
{
    uint16_t *v = sample(pl);
    write_file("dicom.raw", "", v, BYTES);
    free(v);
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && '%s' '%s' '%s' %d %d %d %.17g %.17g %.17g %.17g %.17g %.17g "
             "%.17g %.17g %.17g %.17g %.17g %.17g", path_of(name), WORLD_DICOM_WRITER, path_of("dicom.raw"),
             path_of(name), NX, NY, NZ, SP[0], SP[1], SP[2], pl->origin[0], pl->origin[1], pl->origin[2],
             pl->d[0][0], pl->d[1][0], pl->d[2][0], pl->d[0][1], pl->d[1][1], pl->d[2][1]);
    return system(cmd);
}

/* ------------------------------------------------------------- rendering */

static umbra_tf *tf;

static umbra_image *render_with(const umbra_volume *v, const umbra_render_options *o, const char *what)
{
    umbra_image *img = umbra_image_new(o->width, o->height);
    umbra_renderer *r = umbra_renderer_new();
    int rc = umbra_render(r, v, tf, o, img, NULL);
    CHECK(rc == 0, "%s: render: %s", what, umbra_error());
    umbra_renderer_free(r);
    return img;
}

static umbra_image *render_view(const umbra_volume *v, umbra_view view, int index_space, const char *what)
{
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 96;
    o.parallel_scale = 26;
    o.named_view = view;
    o.index_space = index_space;
    o.threads = 2;
    umbra_image *img = umbra_image_new(96, 96);
    umbra_renderer *r = umbra_renderer_new();
    int rc = umbra_render(r, v, tf, &o, img, NULL);
    CHECK(rc == 0, "%s: render: %s", what, umbra_error());
    umbra_renderer_free(r);
    return img;
}

/* Mean and largest absolute difference over the colour channels. */
static void diff(const umbra_image *a, const umbra_image *b, double *mean, double *max)
{
    double s = 0, m = 0;
    size_t n = (size_t)a->width * a->height;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double d = fabs(a->rgba[4 * i + c] - b->rgba[4 * i + c]);
            s += d;
            m = fmax(m, d);
        }
    *mean = s / (3.0 * n);
    *max = m;
}

/* The brightness-weighted centroid, relative to the image's centre (x
 * right, y up, pixels). */
static void centroid(const umbra_image *img, double *cx, double *cy)
{
    double s = 0, sx = 0, sy = 0;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            const float *p = img->rgba + 4 * ((size_t)y * img->width + x);
            double w = p[0] + p[1] + p[2];
            s += w;
            sx += w * (x + 0.5 - img->width / 2.0);
            sy += w * (img->height / 2.0 - y - 0.5);
        }
    *cx = s > 0 ? sx / s : 0;
    *cy = s > 0 ? sy / s : 0;
}

static umbra_volume *load(const char *name)
{
    umbra_load_options lo;
    umbra_load_options_default(&lo);
    lo.quiet = 1;
    umbra_volume *v = umbra_volume_load(path_of(name), &lo);
    CHECK(v != NULL, "load %s: %s", name, umbra_error());
    return v;
}

/* Where each view must show the bar (patient left) and the ball
 * (superior-anterior): the sign of the centroid's x and y. */
static const struct { umbra_view view; int sx, sy; } expect[] = {
    {UMBRA_VIEW_ANTERIOR, 1, 1},     /* left on the image's right, superior up */
    {UMBRA_VIEW_POSTERIOR, -1, 1},
    {UMBRA_VIEW_LEFT, -1, 1},        /* from the left: anterior (the ball) on the image's left */
    {UMBRA_VIEW_RIGHT, 1, 1},
    {UMBRA_VIEW_SUPERIOR, -1, 1},    /* from above, anterior up: left on the image's left */
    {UMBRA_VIEW_INFERIOR, 1, 1},     /* from below (radiological): left on the image's right */
};

static void views(void)
{
    placement ref = {{0}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    centre_on_c(&ref);
    placement flipz = {{0}, {{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}};
    centre_on_c(&flipz);
    placement flip = {{0}, {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}};
    centre_on_c(&flip);
    const double a = 20 * M_PI / 180;
    placement dcm = {{0}, {{cos(a), -sin(a), 0}, {sin(a), cos(a), 0}, {0, 0, 1}}};
    centre_on_c(&dcm);
    /* An oblique NRRD in LPS: 25 degrees about (2,-1,1). */
    placement obl;
    {
        const double ax[3] = {2 / sqrt(6.0), -1 / sqrt(6.0), 1 / sqrt(6.0)}, t = 25 * M_PI / 180, c = cos(t), s = sin(t);
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++) {
                double cross = 0;         /* [ax]_x */
                if (r == 0) cross = k == 1 ? -ax[2] : k == 2 ? ax[1] : 0;
                if (r == 1) cross = k == 0 ? ax[2] : k == 2 ? -ax[0] : 0;
                if (r == 2) cross = k == 0 ? -ax[1] : k == 1 ? ax[0] : 0;
                obl.d[r][k] = c * (r == k) + s * cross + (1 - c) * ax[r] * ax[k];
            }
        centre_on_c(&obl);
    }
    placement nii;
    write_nrrd("oblique.nrrd", "left-posterior-superior", &obl);
    write_nrrd("ref.nrrd", "left-posterior-superior", &ref);
    write_nrrd("flipz.nrrd", "LPS", &flipz);
    write_mhd("flip.mhd", &flip, "RPS");
    const double axis[3] = {1, 2, 3};
    write_nifti("oblique.nii", 30 * M_PI / 180, axis, &nii);
    CHECK(write_dicom("dicom", &dcm) == 0, "the GDCM writer");

    const char *names[] = {"ref.nrrd", "flipz.nrrd", "flip.mhd", "oblique.nii", "dicom", "oblique.nrrd"};
    umbra_volume *vols[6];
    for (int i = 0; i < 6; i++) {
        vols[i] = load(names[i]);
        if (vols[i]) CHECK(vols[i]->space == UMBRA_SPACE_LPS, "%s is in LPS (%s)", names[i], umbra_space_name(vols[i]->space));
    }
    if (!vols[0]) return;
    for (size_t e = 0; e < sizeof expect / sizeof *expect; e++) {
        const char *vn = umbra_view_name(expect[e].view);
        umbra_image *want = render_view(vols[0], expect[e].view, 0, vn);
        double cx, cy;
        centroid(want, &cx, &cy);
        printf("  %-10s centroid %+6.2f %+6.2f px\n", vn, cx, cy);
        CHECK(cx * expect[e].sx > 2 && cy * expect[e].sy > 2, "%s: the phantom's parts lie where anatomy says "
              "(centroid %.2f, %.2f; want signs %d, %d)", vn, cx, cy, expect[e].sx, expect[e].sy);
        for (int i = 1; i < 6; i++) {
            if (!vols[i]) continue;
            umbra_image *got = render_view(vols[i], expect[e].view, 0, names[i]);
            double mean, max;
            diff(want, got, &mean, &max);
            printf("  %-10s %-12s mean |diff| %.5f, max %.4f\n", vn, names[i], mean, max);
            CHECK(mean < 0.001 && max < 0.06, "%s from %s: the image differs from ref.nrrd's (mean %.5f, max %.4f)",
                  names[i], vn, mean, max);
            umbra_image_free(got);
        }
        umbra_image_free(want);
    }

    /* Every shadow method, a perspective camera and a world light
     * direction: the reflected (flipz), flipped and oblique grids give
     * ref's image. (Perspective: only the grids with ref's box, since the
     * default eye distance fits the box's corners.) */
    for (int m = 0; m < 4; m++)
        for (int persp = 0; persp < 2; persp++) {
            umbra_render_options o;
            umbra_render_options_default(&o);
            o.width = o.height = 64;
            o.shadows = (umbra_shadows)m;
            o.named_view = persp ? UMBRA_VIEW_RIGHT : UMBRA_VIEW_NONE;
            o.azimuth = persp ? 0 : 35;
            o.elevation = persp ? 0 : 20;
            o.perspective_fov = persp ? 30 : 0;
            o.parallel_scale = persp ? 0 : 26;
            o.have_light_dir = 1;
            o.light_dir[0] = 0.3; o.light_dir[1] = -1; o.light_dir[2] = 0.6;
            o.threads = 2;
            char what[96];
            snprintf(what, sizeof what, "%s, %s", umbra_shadows_name(o.shadows), persp ? "perspective, right" : "view 35,20");
            umbra_image *want = render_with(vols[0], &o, what);
            for (int i = 1; i < (persp ? 3 : 6); i++) {
                if (!vols[i]) continue;
                umbra_image *got = render_with(vols[i], &o, what);
                double mean, max;
                diff(want, got, &mean, &max);
                printf("  %-30s %-12s mean |diff| %.5f, max %.4f\n", what, names[i], mean, max);
                CHECK(mean < 0.001 && max < 0.06, "%s, %s: the image differs from ref.nrrd's (mean %.5f, max %.4f)",
                      names[i], what, mean, max);
                umbra_image_free(got);
            }
            umbra_image_free(want);
        }

    /* --space index: the flipped MetaImage drawn as its index grid, as a
     * copy with identity directions draws it (and not as the world). */
    if (vols[2]) {
        umbra_render_options o;
        umbra_render_options_default(&o);
        umbra_volume *idv = load("flip.mhd");
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) idv->directions[r][c] = r == c;
        umbra_image *world = render_view(vols[2], UMBRA_VIEW_NONE, 0, "flip world");
        umbra_image *index = render_view(vols[2], UMBRA_VIEW_NONE, 1, "flip index");
        umbra_image *plain = render_view(idv, UMBRA_VIEW_NONE, 0, "flip identity");
        umbra_image *refimg = render_view(vols[0], UMBRA_VIEW_NONE, 0, "ref world");
        double mean, max;
        diff(index, plain, &mean, &max);
        CHECK(max == 0, "--space index draws the index frame exactly (max %g)", max);
        diff(world, index, &mean, &max);
        printf("  flip.mhd world vs index: mean |diff| %.5f, max %.4f\n", mean, max);
        CHECK(mean > 0.003 && max > 0.2, "the world and the index frame differ for a flipped volume (mean %.5f)", mean);
        diff(world, refimg, &mean, &max);
        CHECK(mean < 0.004, "the default view (0,0) of flip.mhd is ref.nrrd's (mean %.5f)", mean);
        umbra_image_free(world);
        umbra_image_free(index);
        umbra_image_free(plain);
        umbra_image_free(refimg);
        umbra_volume_free(idv);
    }
    for (int i = 0; i < 6; i++) umbra_volume_free(vols[i]);
}

/* Named views' refusals; a sheared matrix is drawn by its polar factor. */
static void refusals(void)
{
    placement ref = {{0}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    centre_on_c(&ref);
    write_nrrd("nospace.nrrd", NULL, &ref);
    umbra_volume *v = load("nospace.nrrd");
    if (!v) return;
    CHECK(v->space == UMBRA_SPACE_NONE && !v->file_space[0], "no space: %s", umbra_space_name(v->space));
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 32;
    umbra_image *img = umbra_image_new(32, 32);
    umbra_renderer *r = umbra_renderer_new();
    o.named_view = UMBRA_VIEW_ANTERIOR;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) != 0 && strstr(umbra_error(), "no anatomical space"),
          "a named view of a volume without space is refused: %s", umbra_error());
    v->space = UMBRA_SPACE_LPS;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) == 0, "a named view of an LPS volume: %s", umbra_error());
    o.have_view_dir = 1;
    o.view_dir[1] = 1;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) != 0 && strstr(umbra_error(), "view direction"),
          "a named view with a view direction is refused: %s", umbra_error());
    o.have_view_dir = 0;
    o.azimuth = 30;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) != 0 && strstr(umbra_error(), "azimuth"),
          "a named view with an azimuth is refused: %s", umbra_error());
    o.azimuth = 0;
    o.index_space = 1;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) != 0 && strstr(umbra_error(), "index"),
          "a named view with --space index is refused: %s", umbra_error());

    /* Sheared: the nearest rotation of [[1, 0.2, 0], [0, 1, 0], [0, 0, 1]]
     * (columns normalised) is a rotation about z. */
    umbra_render_options_default(&o);
    o.width = o.height = 48;
    umbra_image *a = umbra_image_new(48, 48), *b = umbra_image_new(48, 48);
    CHECK(umbra_volume_orthonormal(v), "identity directions are orthonormal");
    double n = sqrt(1 + 0.04);
    v->directions[0][1] = 0.2 / n;
    v->directions[1][1] = 1 / n;
    CHECK(!umbra_volume_orthonormal(v), "sheared directions are not orthonormal");
    CHECK(umbra_render(r, v, tf, &o, a, NULL) == 0, "sheared: %s", umbra_error());
    /* The polar factor of a 2x2 [[1, s], [0, c]]: a rotation by atan2(s, 1 + c)... computed by
     * orthonormalising symmetrically: R = M (M^T M)^(-1/2), here checked by rendering it. */
    double m00 = 1, m01 = 0.2 / n, m10 = 0, m11 = 1 / n;
    double th = atan2(m01 - m10, m00 + m11);     /* the rotation nearest a 2x2 matrix */
    v->directions[0][0] = cos(th); v->directions[0][1] = sin(th);
    v->directions[1][0] = -sin(th); v->directions[1][1] = cos(th);
    CHECK(umbra_render(r, v, tf, &o, b, NULL) == 0, "rotated: %s", umbra_error());
    double mean, max;
    diff(a, b, &mean, &max);
    CHECK(max < 1e-4, "a sheared matrix renders as its nearest rotation (max %g)", max);
    umbra_image_free(a);
    umbra_image_free(b);
    umbra_image_free(img);
    umbra_renderer_free(r);
    umbra_volume_free(v);
}

/* ------------------------------------------------------------- the tool */

static int run(const char *cmd, char *out, size_t cap)
{
    FILE *p = popen(cmd, "r");
    if (!p) return -1;
    size_t n = fread(out, 1, cap - 1, p);
    out[n] = '\0';
    return pclose(p);
}

static void info(void)
{
    char cmd[2048], out[8192];
    snprintf(cmd, sizeof cmd, "'%s' info '%s' --json 2>&1", UMBRA_TOOL, path_of("oblique.nii"));
    CHECK(run(cmd, out, sizeof out) == 0 && strstr(out, "\"space\":\"LPS\"") &&
          strstr(out, "\"file_space\":\"RAS (NIfTI qform)\""), "info --json names the space: %s", out);
    snprintf(cmd, sizeof cmd, "'%s' info '%s' --json 2>&1", UMBRA_TOOL, path_of("nospace.nrrd"));
    CHECK(run(cmd, out, sizeof out) == 0 && strstr(out, "\"space\":\"none\"") && strstr(out, "\"file_space\":null"),
          "info --json without space: %s", out);
    snprintf(cmd, sizeof cmd, "'%s' info '%s' 2>&1", UMBRA_TOOL, path_of("flip.mhd"));
    CHECK(run(cmd, out, sizeof out) == 0 && strstr(out, "space:    LPS") && strstr(out, "index to world (LPS)"),
          "info names the space: %s", out);
    /* Sheared directions: info says so, render warns and draws them by
     * their nearest rotation. */
    placement shear = {{0}, {{1, 0.3 / sqrt(1.09), 0}, {0, 1 / sqrt(1.09), 0}, {0, 0, 1}}};
    centre_on_c(&shear);
    write_nrrd("shear.nrrd", "left-posterior-superior", &shear);
    snprintf(cmd, sizeof cmd, "'%s' info '%s' --json 2>&1", UMBRA_TOOL, path_of("shear.nrrd"));
    CHECK(run(cmd, out, sizeof out) == 0 && strstr(out, "\"orthonormal\":false"), "info --json of a sheared file: %s", out);
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --size 16x16 -o '%s' 2>&1", UMBRA_TOOL, path_of("shear.nrrd"),
             path_of("x.png"));
    CHECK(run(cmd, out, sizeof out) == 0 && strstr(out, "not perpendicular (sheared)"), "render warns of a shear: %s", out);
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --view anterior -o '%s' 2>&1", UMBRA_TOOL, path_of("nospace.nrrd"),
             path_of("x.png"));
    CHECK(run(cmd, out, sizeof out) != 0 && strstr(out, "nospace.nrrd' names no anatomical space") &&
          strstr(out, "--view AZ,EL"), "render --view anterior without space: %s", out);
}

/* convert writes a NRRD in LPS; Teem places its corner voxels where the
 * source file places them. */
static void convert_case(const char *src, const placement *pl, int spaced)
{
    char cmd[2048], out[4096];
    snprintf(cmd, sizeof cmd, "'%s' convert '%s' '%s' --quiet 2>&1", UMBRA_TOOL, path_of(src), path_of("out.nrrd"));
    CHECK(run(cmd, out, sizeof out) == 0, "convert %s: %s", src, out);
    Nrrd *n = nrrdNew();
    if (nrrdLoad(n, path_of("out.nrrd"), NULL)) {
        char *err = biffGetDone(NRRD);
        CHECK(0, "Teem reads the converted %s: %s", src, err);
        free(err);
        nrrdNuke(n);
        return;
    }
    if (spaced) CHECK(n->space == nrrdSpaceLeftPosteriorSuperior, "%s converted: space %s", src, airEnumStr(nrrdSpace, n->space));
    else CHECK(n->space == nrrdSpaceUnknown && n->spaceDim == 3, "%s converted: no space, dimension %u", src, n->spaceDim);
    double worst = 0;
    for (int c = 0; c < 8; c++) {
        int idx[3] = {(c & 1) ? NX - 1 : 0, (c & 2) ? NY - 1 : 0, (c & 4) ? NZ - 1 : 0};
        double want[3], got[3];
        position(pl, idx[0], idx[1], idx[2], want);
        for (int r = 0; r < 3; r++) {
            got[r] = n->spaceOrigin[r];
            for (int a = 0; a < 3; a++) got[r] += idx[a] * n->axis[a].spaceDirection[r];
            worst = fmax(worst, fabs(got[r] - want[r]));
        }
    }
    printf("  convert %-12s corners within %.3g mm\n", src, worst);
    CHECK(worst < 1e-4, "%s converted: Teem's corner positions are the source's (off by %g)", src, worst);
    nrrdNuke(n);
}

static void convert(void)
{
    placement ref = {{0}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
    centre_on_c(&ref);
    placement flip = {{0}, {{1, 0, 0}, {0, -1, 0}, {0, 0, -1}}};
    centre_on_c(&flip);
    placement nii;
    const double axis[3] = {1, 2, 3};
    write_nifti("oblique.nii", 30 * M_PI / 180, axis, &nii);
    convert_case("oblique.nii", &nii, 1);
    convert_case("flip.mhd", &flip, 1);
    convert_case("nospace.nrrd", &ref, 0);
    /* A RAS NRRD: converted to LPS on reading, written in LPS: Teem's
     * positions are the source's with x and y negated. */
    placement ras = ref;
    for (int r = 0; r < 2; r++) ras.origin[r] = -ref.origin[r];
    ras.d[0][0] = ras.d[1][1] = -1;     /* the LPS grid described in RAS */
    write_nrrd("ras.nrrd", "right-anterior-superior", &ras);
    convert_case("ras.nrrd", &ref, 1);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/umbra-test-world-XXXXXX");
    if (!mkdtemp(dir)) { perror("mkdtemp"); return 2; }
    tf = ramp_tf(150, 700, 0.6, 1, 0.9, 0.8);
    views();
    refusals();
    info();
    convert();
    umbra_tf_free(tf);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (check_failures == 0 && system(cmd) != 0) fprintf(stderr, "could not remove %s\n", dir);
    return check_finish("test_world");
}
