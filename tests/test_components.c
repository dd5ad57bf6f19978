/* test_components.c -- multi-component data (--component N|magnitude):
 * VTK VECTORS and multi-component SCALARS, MetaImage channels; the
 * refusals without a choice; the render of a field's magnitude equals the
 * render of the same magnitudes stored as a scalar volume; the carotid's
 * velocity magnitude is the magnitude of its three components. */
#include "check.h"
#include "testfiles.h"
#include "umbra.h"

#include <math.h>
#include <stdint.h>

enum { NX = 12, NY = 10, NZ = 8, N = NX * NY * NZ };

static void put_be32(unsigned char *p, float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    p[0] = (unsigned char)(u >> 24); p[1] = (unsigned char)(u >> 16);
    p[2] = (unsigned char)(u >> 8); p[3] = (unsigned char)u;
}

/* The vector field of voxel i (a smooth one, not constant). */
static void field(int64_t i, float v[3])
{
    const int x = (int)(i % NX), y = (int)(i / NX % NY), z = (int)(i / (NX * NY));
    v[0] = (float)x - 5.5f;
    v[1] = 0.5f * ((float)y - 4.5f);
    v[2] = (float)(z * z) * 0.25f;
}

static void write_vtk_vectors(const char *name, const char *kind, int comps)
{
    char head[512];
    snprintf(head, sizeof head,
             "# vtk DataFile Version 3.0\nvectors\nBINARY\nDATASET STRUCTURED_POINTS\n"
             "DIMENSIONS %d %d %d\nSPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA %d\n", NX, NY, NZ, N);
    if (!strcmp(kind, "SCALARS"))
        snprintf(head + strlen(head), sizeof head - strlen(head), "SCALARS v float %d\nLOOKUP_TABLE default\n", comps);
    else
        snprintf(head + strlen(head), sizeof head - strlen(head), "VECTORS v float\n");
    static unsigned char data[N * 3 * 4];
    for (int64_t i = 0; i < N; i++) {
        float v[3];
        field(i, v);
        for (int c = 0; c < comps; c++) put_be32(data + (i * comps + c) * 4, v[c]);
    }
    write_parts(name, head, data, (size_t)N * comps * 4);
}

static umbra_volume *load(const char *name, int have, int comp)
{
    umbra_load_options o;
    umbra_load_options_default(&o);
    o.quiet = 1;
    o.have_component = have;
    o.component = comp;
    return umbra_volume_load(tmp_path(name), &o);
}

static float fval(const umbra_volume *v, int64_t i) { return ((const float *)v->data)[i]; }

static void test_vtk(void)
{
    write_vtk_vectors("vec.vtk", "VECTORS", 3);
    write_vtk_vectors("sc2.vtk", "SCALARS", 2);
    umbra_volume *v = load("vec.vtk", 0, 0);
    CHECK(!v && strstr(umbra_error(), "--component"), "VECTORS without --component: %s", umbra_error());
    umbra_volume_free(v);
    v = load("vec.vtk", 1, 3);
    CHECK(!v && strstr(umbra_error(), "0..2"), "component 3 of 3: %s", umbra_error());
    umbra_volume_free(v);
    for (int c = 0; c < 3; c++) {
        v = load("vec.vtk", 1, c);
        CHECK(v && v->type == UMBRA_FLOAT32 && v->dims[0] == NX && v->dims[2] == NZ, "component %d loads", c);
        int bad = 0;
        for (int64_t i = 0; v && i < N; i++) {
            float f[3];
            field(i, f);
            bad += fval(v, i) != f[c];
        }
        CHECK(v && !bad, "component %d: %d values differ", c, bad);
        umbra_volume_free(v);
    }
    v = load("vec.vtk", 1, UMBRA_COMPONENT_MAGNITUDE);
    int bad = 0;
    for (int64_t i = 0; v && i < N; i++) {
        float f[3];
        field(i, f);
        bad += fval(v, i) != (float)sqrt((double)f[0] * f[0] + (double)f[1] * f[1] + (double)f[2] * f[2]);
    }
    CHECK(v && !bad, "magnitude: %d values differ", bad);
    umbra_volume_free(v);
    v = load("sc2.vtk", 0, 0);
    CHECK(!v && strstr(umbra_error(), "2 components"), "2-component SCALARS refused: %s", umbra_error());
    umbra_volume_free(v);
    v = load("sc2.vtk", 1, 1);
    float f[3];
    field(77, f);
    CHECK(v && fval(v, 77) == f[1], "2-component SCALARS, component 1");
    umbra_volume_free(v);
}

static void test_mhd(void)
{
    static uint16_t d[N * 4];
    for (int64_t i = 0; i < N * 4; i++) d[i] = (uint16_t)(i * 7 % 65521);
    char head[400];
    snprintf(head, sizeof head, "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = MET_USHORT\n"
             "ElementNumberOfChannels = 4\nElementDataFile = ch.raw\n", NX, NY, NZ);
    write_text("ch.mhd", head);
    write_bytes("ch.raw", d, sizeof d);
    umbra_volume *v = load("ch.mhd", 0, 0);
    CHECK(!v && strstr(umbra_error(), "4 components"), "channels refused: %s", umbra_error());
    umbra_volume_free(v);
    v = load("ch.mhd", 1, 2);
    CHECK(v && v->type == UMBRA_UINT16 && v->dims[0] == NX, "channel 2 loads as uint16 %lld wide",
          v ? (long long)v->dims[0] : -1LL);
    int bad = 0;
    for (int64_t i = 0; v && i < N; i++) bad += ((const uint16_t *)v->data)[i] != d[4 * i + 2];
    CHECK(v && !bad, "channel 2: %d values differ", bad);
    umbra_volume_free(v);
}

/* The render of the magnitude equals the render of the same numbers
 * stored as a one-component volume. */
static void test_render(void)
{
    umbra_volume *m = load("vec.vtk", 1, UMBRA_COMPONENT_MAGNITUDE);
    int64_t dims[3] = {NX, NY, NZ};
    umbra_volume *s = umbra_volume_new(UMBRA_FLOAT32, dims);
    if (!m || !s) { CHECK(0, "volumes"); return; }
    memcpy(s->data, m->data, (size_t)N * 4);
    umbra_volume_stats(s);
    umbra_tf *tf = umbra_tf_preset("gray", m);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 64;
    o.shadows = UMBRA_SHADOWS_RAYMARCH;
    umbra_image *a = umbra_image_new(64, 64), *b = umbra_image_new(64, 64);
    umbra_renderer *r = umbra_renderer_new();
    CHECK(tf && a && b && r && !umbra_render(r, m, tf, &o, a, NULL) && !umbra_render(r, s, tf, &o, b, NULL),
          "renders: %s", umbra_error());
    double diff = 0, sum = 0;
    for (int i = 0; a && b && i < 64 * 64 * 4; i++) {
        diff += fabs((double)a->rgba[i] - b->rgba[i]);
        sum += a->rgba[i];
    }
    CHECK(diff == 0 && sum > 1, "magnitude render equals the scalar render (diff %g, sum %g)", diff, sum);
    umbra_renderer_free(r);
    umbra_image_free(a);
    umbra_image_free(b);
    umbra_tf_free(tf);
    umbra_volume_free(m);
    umbra_volume_free(s);
}

static void test_carotid(void)
{
    const char *path = UMBRA_SHARED_DATA "/carotid/carotid.vtk";
    if (access(path, R_OK)) { printf("carotid: not found, skipped\n"); return; }
    umbra_load_options o;
    umbra_load_options_default(&o);
    o.have_component = 1;
    umbra_volume *c[3], *m;
    for (int k = 0; k < 3; k++) { o.component = k; c[k] = umbra_volume_load(path, &o); }
    o.component = UMBRA_COMPONENT_MAGNITUDE;
    m = umbra_volume_load(path, &o);
    CHECK(m && c[0] && c[1] && c[2], "carotid's vectors load: %s", umbra_error());
    double worst = 0;
    for (int64_t i = 0; m && c[0] && c[1] && c[2] && i < umbra_volume_count(m); i++) {
        double x = fval(c[0], i), y = fval(c[1], i), z = fval(c[2], i);
        worst = fmax(worst, fabs(fval(m, i) - sqrt(x * x + y * y + z * z)));
    }
    CHECK(m && worst < 1e-5 * fmax(1, m->max), "carotid: magnitude of the components (worst %g)", worst);
    CHECK(m && m->min >= 0 && m->max > 1, "carotid: speeds from %g to %g", m ? m->min : 0, m ? m->max : 0);
    for (int k = 0; k < 3; k++) umbra_volume_free(c[k]);
    umbra_volume_free(m);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/umbra-components-XXXXXX");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }
    test_vtk();
    test_mhd();
    test_render();
    test_carotid();
    if (!check_failures) remove_tree(tmpdir);
    return check_finish("test_components");
}
