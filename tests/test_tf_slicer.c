/* test_tf_slicer.c -- 3D Slicer volume properties: the number strings, .vp
 * files, presets.xml, the Slicer presets, and the same image from a Slicer
 * file as from a ParaView JSON of the same points. */
#include "testutil.h"

#include <unistd.h>

static double opacity_at(const umbra_tf *tf, double s)
{
    double rgb[3], a;
    umbra_tf_eval(tf, s, rgb, &a);
    return a;
}

static int near(double a, double b) { return fabs(a - b) < 1e-9; }

/* A .vp file's text: six shading lines, then the three strings. */
static char *vp_text(const char *scalar, const char *gradient, const char *color)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "1\n1\n0.9\n0.1\n0.2\n10\n%s\n%s\n%s\n", scalar, gradient, color);
    return buf;
}

static void test_strings(void)
{
    /* .vp: two opacity points, three colour points. */
    const char *vp = vp_text("4 0 0 100 0.5", "4 0 1 255 1", "12 0 1 0 0 50 0 1 0 100 0 0 1");
    umbra_tf *tf = umbra_tf_parse_slicer(vp, strlen(vp), "dir/Test.vp");
    CHECK(tf != NULL, "parse .vp: %s", umbra_error());
    if (tf) {
        double rgb[3], a;
        CHECK(tf->nopacity == 2 && tf->ncolor == 3, "points %d %d", tf->nopacity, tf->ncolor);
        umbra_tf_eval(tf, 25, rgb, &a);
        CHECK(near(a, 0.125), "opacity at 25: %g", a);
        CHECK(near(rgb[0], 0.5) && near(rgb[1], 0.5) && rgb[2] == 0, "colour at 25: %g %g %g", rgb[0], rgb[1], rgb[2]);
        umbra_tf_eval(tf, 75, rgb, &a);
        CHECK(near(a, 0.375) && near(rgb[1], 0.5) && near(rgb[2], 0.5), "at 75: %g", a);
        CHECK(tf->opacity[0].midpoint == 0.5 && tf->opacity[0].sharpness == 0, "linear points");
        CHECK(!strcmp(tf->name, "Test"), "name from the file: %s", tf->name);
        CHECK(tf->ignored_gradient == 0, "constant gradient opacity is not ignored");
        umbra_tf_free(tf);
    }
    /* Windows line ends, an empty gradient line, no final newline. */
    const char *crlf = "1\r\n0\r\n0.9\r\n0.1\r\n0.2\r\n10\r\n4 0 0 1 1\r\n\r\n8 0 0 0 0 1 1 1 1";
    tf = umbra_tf_parse_slicer(crlf, strlen(crlf), "crlf.vp");
    CHECK(tf != NULL && tf->ignored_gradient == 0, "CRLF .vp: %s", umbra_error());
    if (tf) CHECK(near(opacity_at(tf, 0.5), 0.5), "CRLF eval");
    umbra_tf_free(tf);

    /* Gradient opacity that matters sets the flag; one that is 1 for every
     * magnitude >= 0 does not. */
    const char *grads[] = {"4 0 0 100 1", "2 0 0.5", "6 0 1 50 0.2 100 1"};
    for (size_t i = 0; i < sizeof grads / sizeof grads[0]; i++) {
        vp = vp_text("4 0 0 1 1", grads[i], "8 0 0 0 0 1 1 1 1");
        tf = umbra_tf_parse_slicer(vp, strlen(vp), "g.vp");
        CHECK(tf && tf->ngradient > 0 && tf->ignored_gradient == 0, "gradient '%s' applied", grads[i]);
        umbra_tf_free(tf);
    }
    const char *flat[] = {"", "0", "2 5 1", "4 -10 0 0 1", "6 0 1 985.12 1 988 1"};
    for (size_t i = 0; i < sizeof flat / sizeof flat[0]; i++) {
        vp = vp_text("4 0 0 1 1", flat[i], "8 0 0 0 0 1 1 1 1");
        tf = umbra_tf_parse_slicer(vp, strlen(vp), "g.vp");
        CHECK(tf && tf->ngradient == 0 && tf->ignored_gradient == 0, "gradient '%s' not applied: %s", flat[i], umbra_error());
        umbra_tf_free(tf);
    }

    /* Slicer's x rule: a repeated x becomes the next double up (a step),
     * a smaller one is raised to its predecessor. */
    vp = vp_text("8 0 0 10 0 10 1 5 1", "", "8 0 1 1 1 10 1 1 1");
    tf = umbra_tf_parse_slicer(vp, strlen(vp), "step.vp");
    CHECK(tf != NULL, "step: %s", umbra_error());
    if (tf) {
        CHECK(opacity_at(tf, 10) == 0 && opacity_at(tf, 10.001) == 1 && opacity_at(tf, 9) == 0, "step at 10");
        int increasing = 1;
        for (int i = 1; i < tf->nopacity; i++) increasing &= tf->opacity[i].x > tf->opacity[i - 1].x;
        CHECK(increasing, "x made strictly increasing");
        umbra_tf_free(tf);
    }

    /* One XML element, with the attributes in any order; an XML entity. */
    const char *xml = "<VolumeProperty name=\"A&amp;B\" colorTransfer=\"8 0 0 0 0 100 1 1 1\" "
                      "scalarOpacity=\"4 0 0 100 1\" shade=\"1\" gradientOpacity=\"4 0 0 10 1\"/>";
    tf = umbra_tf_parse_slicer(xml, strlen(xml), "elem.xml");
    CHECK(tf != NULL, "XML element: %s", umbra_error());
    if (tf) {
        CHECK(!strcmp(tf->name, "A&B"), "XML name %s", tf->name);
        CHECK(near(opacity_at(tf, 30), 0.3) && tf->ngradient > 0 && tf->ignored_gradient == 0, "XML eval and gradient applied");
        umbra_tf_free(tf);
    }
}

static void expect_error(const char *text, const char *what, const char *also)
{
    umbra_tf *tf = umbra_tf_parse_slicer(text, strlen(text), what);
    CHECK(tf == NULL, "accepted bad %s: %s", what, text);
    CHECK(strstr(umbra_error(), what) != NULL, "message names the source %s: %s", what, umbra_error());
    if (also) CHECK(strstr(umbra_error(), also) != NULL, "message mentions '%s': %s", also, umbra_error());
    umbra_tf_free(tf);
}

static void test_errors(void)
{
    const char *good_c = "8 0 0 0 0 1 1 1 1", *good_s = "4 0 0 1 1";
    char name[32];
    struct { const char *s, *g, *c, *also; } bad[] = {
        {"6 0 0 1 1", "", NULL, "says 6 numbers follow but 4 do"},     /* count too big */
        {"2 0 0 1 1", "", NULL, "says 2"},                               /* count too small */
        {"4 0 0 x 1", "", NULL, "value 3 ('x') is not a finite number"},
        {"4 0 0 1 nan", "", NULL, "not a finite number"},
        {"4 0 0 1 1e999", "", NULL, "not a finite number"},
        {"-4 0 0 1 1", "", NULL, "negative"},
        {"99999999999999999999999 0 0", "", NULL, "large"},
        {"1099511627776 0 0 1 1", "", NULL, "says 1099511627776"},      /* 2^40 */
        {"4.0 0 0 1 1", "", NULL, "count"},
        {"3 0 0 1", "", NULL, "multiple of 2"},
        {"", "", NULL, "no points"},
        {"0", "", NULL, "no points"},
        {NULL, "3 0 1 2", NULL, "gradientOpacity"},
        {NULL, "", "7 0 0 0 0 1 1 1", "multiple of 4"},
        {NULL, "", "", "colorTransfer (line 9) has no points"},
        {NULL, "", "8 0 0 0 0 1 1 1", "says 8"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        snprintf(name, sizeof name, "bad%zu.vp", i);
        expect_error(vp_text(bad[i].s ? bad[i].s : good_s, bad[i].g, bad[i].c ? bad[i].c : good_c), name,
                     bad[i].also);
    }
    expect_error("1\n1\n0.9\n0.1\n", "short.vp", "9 lines");
    expect_error("{\"RGBPoints\": [0, 0, 0, 0]}\n\n\n\n\n\n\n\n\n", "json.vp", "line 1");
    expect_error("1\n1\n0.9 0.8\n0.1\n0.2\n10\n4 0 0 1 1\n\n8 0 0 0 0 1 1 1 1\n", "twonum.vp", "line 3");
    expect_error("<MRML><VolumeProperty name=\"x\"", "broken.xml", "not valid XML");
    expect_error("<MRML><Other/></MRML>", "none.xml", "no VolumeProperty");
    expect_error("<VolumeProperty name=\"N\" scalarOpacity=\"4 0 0 1 1\"/>", "nocolor.xml", "colorTransfer");
    expect_error("<VolumeProperty name=\"N\" scalarOpacity=\"4 0 0 1\" colorTransfer=\"8 0 0 0 0 1 1 1 1\"/>",
                 "short.xml", "VolumeProperty 'N' scalarOpacity says 4");
}

static void test_presets(void)
{
    const char *required[] = {"ct-aaa", "ct-bones", "ct-chest-contrast-enhanced", "ct-chest-contrast",
                              "ct-coronary-arteries", "ct-lung", "ct-muscle", "ct-cardiac", "ct-air", "ct-fat",
                              "ct-liver-vasculature", "mr-angio", "mr-t2-brain", "slicer-mr-default", "mr-mip",
                              "CT-AAA", "MR-Default"};
    for (size_t i = 0; i < sizeof required / sizeof required[0]; i++) {
        umbra_tf *tf = umbra_tf_preset(required[i], NULL);
        CHECK(tf != NULL, "preset %s: %s", required[i], umbra_error());
        umbra_tf_free(tf);
    }
    /* Every listed preset loads, has sorted points, and evaluates to
     * colours and opacities in [0,1]; names are unique. */
    int n = 0, slicer = 0;
    for (int i = 0; umbra_tf_preset_name(i); i++, n++) {
        const char *name = umbra_tf_preset_name(i), *desc = umbra_tf_preset_description(i);
        CHECK(desc && *desc, "description of %s", name);
        for (int j = 0; j < i; j++) CHECK(strcmp(name, umbra_tf_preset_name(j)) != 0, "duplicate %s", name);
        if (desc && strstr(desc, "3D Slicer")) slicer++;
        umbra_tf *tf = umbra_tf_preset(name, NULL);
        CHECK(tf != NULL, "listed preset %s loads: %s", name, umbra_error());
        if (!tf) continue;
        int sorted = 1, in_range = 1;
        for (int k = 1; k < tf->nopacity; k++) sorted &= tf->opacity[k].x > tf->opacity[k - 1].x;
        for (int k = 1; k < tf->ncolor; k++) sorted &= tf->color[k].x > tf->color[k - 1].x;
        for (double s = -3100; s <= 3700; s += 7.3) {
            double rgb[3], a;
            umbra_tf_eval(tf, s, rgb, &a);
            in_range &= a >= 0 && a <= 1 && rgb[0] >= 0 && rgb[0] <= 1 && rgb[1] >= 0 && rgb[1] <= 1 &&
                        rgb[2] >= 0 && rgb[2] <= 1;
        }
        CHECK(sorted, "%s: x strictly increasing", name);
        CHECK(in_range, "%s: values in [0,1]", name);
        CHECK(tf->ignored_gradient == 0, "%s: Slicer's gradient opacities here are all 1", name);
        CHECK(!strcmp(tf->name, name), "%s: name %s", name, tf->name);
        umbra_tf_free(tf);
    }
    CHECK(slicer == 14, "14 Slicer presets listed, got %d (of %d)", slicer, n);
    CHECK(umbra_tf_preset_name(n + 1) == NULL && umbra_tf_preset_description(n) == NULL, "end of the list");

    /* umbra's own mr-default stays; Slicer's is slicer-mr-default. */
    umbra_tf *mine = umbra_tf_preset("mr-default", NULL), *theirs = umbra_tf_preset("MR-Default", NULL);
    CHECK(mine && theirs && !strcmp(mine->name, "mr-default") && !strcmp(theirs->name, "slicer-mr-default"),
          "mr-default is umbra's");
    if (theirs) CHECK(theirs->nopacity == 6 && theirs->opacity[5].x == 1024, "MR-Default points");
    umbra_tf_free(mine);
    umbra_tf_free(theirs);
    umbra_tf *alias = umbra_tf_preset("ct-chest-contrast", NULL);
    CHECK(alias && !strcmp(alias->name, "ct-chest-contrast-enhanced"), "alias");
    umbra_tf_free(alias);

    /* Spot values by hand from presets.xml. CT-AAA scalarOpacity
     * "12 -3024 0 143.556 0 166.222 0.686275 214.389 0.696078 419.736 0.833333 3071 0.803922". */
    umbra_tf *tf = umbra_tf_preset("ct-aaa", NULL);
    if (tf) {
        double rgb[3], a;
        CHECK(opacity_at(tf, 0) == 0 && opacity_at(tf, 143.556) == 0, "CT-AAA: water and fat hidden");
        a = opacity_at(tf, 155);
        CHECK(near(a, 0.686275 * (155 - 143.556) / (166.222 - 143.556)), "CT-AAA at 155 HU: %g", a);
        a = opacity_at(tf, 300);
        CHECK(near(a, 0.696078 + (0.833333 - 0.696078) * (300 - 214.389) / (419.736 - 214.389)),
              "CT-AAA at 300 HU: %g", a);
        CHECK(near(opacity_at(tf, 419.736), 0.833333), "CT-AAA at a point");
        CHECK(near(opacity_at(tf, 5000), 0.803922) && opacity_at(tf, -5000) == 0, "CT-AAA clamped");
        /* colorTransfer 166.222 -> (0.882353 0.603922 0.290196), 214.389 -> white */
        umbra_tf_eval(tf, 190, rgb, &a);
        double w = (190 - 166.222) / (214.389 - 166.222);
        CHECK(near(rgb[0], 0.882353 + w * (1 - 0.882353)) && near(rgb[1], 0.603922 + w * (1 - 0.603922)) &&
              near(rgb[2], 0.290196 + w * (1 - 0.290196)), "CT-AAA colour at 190 HU: %g %g %g",
              rgb[0], rgb[1], rgb[2]);
        umbra_tf_free(tf);
    }
    /* CT-Lung: "12 -1000 0 -600 0 -599 0.15 -400 0.15 -399 0 2952 0" */
    tf = umbra_tf_preset("ct-lung", NULL);
    if (tf) {
        double rgb[3], a;
        CHECK(near(opacity_at(tf, -599.5), 0.075) && near(opacity_at(tf, -500), 0.15) &&
              near(opacity_at(tf, -399.25), 0.0375) && opacity_at(tf, 0) == 0 && opacity_at(tf, -800) == 0,
              "CT-Lung opacity");
        /* colorTransfer -530 -> (0.134704 0.781726 0.0724558), -460 -> (0.929244 1 0.109473) */
        umbra_tf_eval(tf, -495, rgb, &a);
        CHECK(near(rgb[0], 0.5 * (0.134704 + 0.929244)) && near(rgb[1], 0.5 * (0.781726 + 1)) &&
              near(rgb[2], 0.5 * (0.0724558 + 0.109473)), "CT-Lung colour at -495 HU");
        umbra_tf_free(tf);
    }
    /* CT-Air (trailing space in its colorTransfer): opaque air. */
    tf = umbra_tf_preset("ct-air", NULL);
    if (tf) {
        CHECK(near(opacity_at(tf, -1000), 0.705882 + (0.715686 - 0.705882) * (2024.0 / 2124.0)) &&
              near(opacity_at(tf, -700), 0.715686 * 0.5) && opacity_at(tf, 0) == 0, "CT-Air opacity");
        umbra_tf_free(tf);
    }
}

/* ---- the same image from a Slicer file as from ParaView JSON ---- */

static double hu_ball(double x, double y, double z)
{
    double r = sqrt((x - 11.5) * (x - 11.5) + (y - 11.5) * (y - 11.5) + (z - 11.5) * (z - 11.5));
    return 600 - 110 * r;          /* 600 HU in the middle, air outside */
}

static int write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    int ok = fputs(text, f) >= 0;
    return fclose(f) == 0 && ok ? 0 : -1;
}

static int same_points(const umbra_tf *a, const umbra_tf *b)
{
    return a->ncolor == b->ncolor && a->nopacity == b->nopacity &&
           !memcmp(a->color, b->color, (size_t)a->ncolor * sizeof *a->color) &&
           !memcmp(a->opacity, b->opacity, (size_t)a->nopacity * sizeof *a->opacity);
}

static void test_same_image(void)
{
    /* Slicer's CT-AAA, as a .vp file, in a presets.xml (second of two) and
     * as ParaView JSON with the same points. */
    static const char *so = "12 -3024 0 143.556 0 166.222 0.686275 214.389 0.696078 419.736 0.833333 3071 0.803922";
    static const char *ct = "24 -3024 0 0 0 143.556 0.615686 0.356863 0.184314 166.222 0.882353 0.603922 0.290196 "
                            "214.389 1 1 1 419.736 1 0.937033 0.954531 3071 0.827451 0.658824 1";
    static const char *json =
        "[{\"Name\": \"CT-AAA\", \"ColorSpace\": \"RGB\",\n"
        "  \"RGBPoints\": [-3024, 0, 0, 0, 143.556, 0.615686, 0.356863, 0.184314, 166.222, 0.882353, 0.603922, "
        "0.290196, 214.389, 1, 1, 1, 419.736, 1, 0.937033, 0.954531, 3071, 0.827451, 0.658824, 1],\n"
        "  \"Points\": [-3024, 0, 0.5, 0, 143.556, 0, 0.5, 0, 166.222, 0.686275, 0.5, 0, 214.389, 0.696078, 0.5, 0, "
        "419.736, 0.833333, 0.5, 0, 3071, 0.803922, 0.5, 0]}]\n";
    char dir[] = "/tmp/umbra_tf_slicer_XXXXXX";
    if (!mkdtemp(dir)) { CHECK(0, "mkdtemp failed"); return; }
    char vp[128], xml[128], js[128], sel[160], sel_bad[160], text[4096];
    snprintf(vp, sizeof vp, "%s/CT-AAA.vp", dir);
    snprintf(xml, sizeof xml, "%s/presets.xml", dir);
    snprintf(js, sizeof js, "%s/ct-aaa.json", dir);
    snprintf(sel, sizeof sel, "%s#CT-AAA", xml);
    snprintf(sel_bad, sizeof sel_bad, "%s#CT-Nothing", xml);
    snprintf(text, sizeof text, "1\n1\n0.9\n0.1\n0.2\n10\n%s\n4 0 1 255 1\n%s\n", so, ct);
    CHECK(write_file(vp, text) == 0, "write %s", vp);
    snprintf(text, sizeof text,
             "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<MRML>\n"
             "  <VolumeProperty name=\"Other\" scalarOpacity=\"4 0 0 1 1\" gradientOpacity=\"4 0 0 9 1\" "
             "colorTransfer=\"8 0 0 0 0 1 1 1 1\"/>\n"
             "  <VolumeProperty name=\"CT-AAA\" gradientOpacity=\"4 0 1 255 1\" scalarOpacity=\"%s\" "
             "specular=\"0.2\" shade=\"1\" colorTransfer=\"%s\" interpolation=\"1\"/>\n</MRML>\n", so, ct);
    CHECK(write_file(xml, text) == 0, "write %s", xml);
    CHECK(write_file(js, json) == 0, "write %s", js);

    umbra_tf *t_vp = umbra_tf_load(vp), *t_js = umbra_tf_load(js), *t_sel = umbra_tf_load(sel);
    umbra_tf *t_first = umbra_tf_load(xml), *t_preset = umbra_tf_preset("ct-aaa", NULL);
    CHECK(t_vp && t_js && t_sel && t_first && t_preset, "loading: %s", umbra_error());
    umbra_tf *t_bad = umbra_tf_load(sel_bad);
    CHECK(t_bad == NULL && strstr(umbra_error(), "CT-Nothing") && strstr(umbra_error(), "Other, CT-AAA"),
          "missing name: %s", umbra_error());
    umbra_tf_free(t_bad);
    if (t_first) CHECK(!strcmp(t_first->name, "Other") && t_first->ngradient > 0, "first of the XML");
    if (t_vp && t_js && t_sel && t_preset) {
        CHECK(!strcmp(t_vp->name, "CT-AAA") && !strcmp(t_sel->name, "CT-AAA"), "names %s %s", t_vp->name,
              t_sel->name);
        CHECK(same_points(t_vp, t_js) && same_points(t_sel, t_js) && same_points(t_preset, t_js),
              "same points from .vp, .xml#, preset and JSON");
        umbra_volume *vol = make_volume(24, 24, 24, hu_ball);
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = o.height = 40;
        umbra_image *a = render(vol, t_js, &o, NULL), *b = render(vol, t_vp, &o, NULL);
        umbra_image *c = render(vol, t_sel, &o, NULL), *d = render(vol, t_preset, &o, NULL);
        double sum = 0;
        for (size_t i = 0; i < (size_t)a->width * a->height; i++) sum += a->rgba[4 * i + 3];
        CHECK(sum > 10, "the image shows something (alpha sum %g)", sum);
        CHECK(images_identical(a, b), ".vp and JSON give the same image");
        CHECK(images_identical(a, c), "presets.xml#CT-AAA and JSON give the same image");
        CHECK(images_identical(a, d), "preset ct-aaa and JSON give the same image");
        umbra_image_free(a); umbra_image_free(b); umbra_image_free(c); umbra_image_free(d);
        umbra_volume_free(vol);
    }
    umbra_tf_free(t_vp); umbra_tf_free(t_js); umbra_tf_free(t_sel); umbra_tf_free(t_first);
    umbra_tf_free(t_preset);

    /* umbra_tf_from_arg reaches the .vp through umbra_tf_load. */
    umbra_tf *t_arg = umbra_tf_from_arg(vp, NULL);
    CHECK(t_arg && !strcmp(t_arg->name, "CT-AAA"), "from_arg .vp: %s", umbra_error());
    umbra_tf_free(t_arg);
    /* A missing .vp names the file. */
    char missing[160];
    snprintf(missing, sizeof missing, "%s/none.vp", dir);
    CHECK(umbra_tf_load(missing) == NULL && strstr(umbra_error(), "none.vp"), "missing file: %s", umbra_error());

    unlink(vp); unlink(xml); unlink(js);
    CHECK(rmdir(dir) == 0, "temporary folder removed");
}

int main(void)
{
    test_strings();
    test_errors();
    test_presets();
    test_same_image();
    return check_finish("test_tf_slicer");
}
