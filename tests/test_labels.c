/* test_labels.c -- label tables (umbra_labels_load/_parse): every format
 * umbra reads them from, its errors, and the real segmentation in
 * ../shared/data/totalseg_example (a Caret XML table in a NIfTI header
 * extension). */
#include "check.h"
#include "umbra.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

static char dir[256];

static const char *write_file(const char *name, const void *data, size_t len)
{
    static char path[512];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    fwrite(data, 1, len, f);
    fclose(f);
    return path;
}

static int near(float a, double b) { return fabs(a - b) < 1e-6; }

/* Each text format gives label 1 red "liver" and label 5 half-green "kidney left". */
static void check_two(const umbra_labels *t, const char *what)
{
    CHECK(t && t->count == 2, "%s: %s", what, t ? "wrong count" : umbra_error());
    if (!t || t->count != 2) return;
    const umbra_label *a = umbra_labels_find(t, 1), *b = umbra_labels_find(t, 5);
    CHECK(a && !strcmp(a->name, "liver") && near(a->rgba[0], 1) && near(a->rgba[1], 0) && near(a->rgba[3], 1),
          "%s: label 1 (%s)", what, a ? a->name : "missing");
    CHECK(b && !strcmp(b->name, "kidney left") + !strcmp(b->name, "kidney_left") && fabs(b->rgba[1] - 0.5) < 0.003,
          "%s: label 5 (%s %g)", what, b ? b->name : "missing", b ? b->rgba[1] : 0);
    CHECK(!umbra_labels_find(t, 3), "%s: no label 3", what);
}

static void text_formats(void)
{
    const char *ctbl = "# Slicer colour table\n1 liver 255 0 0 255\n5 kidney_left 0 128 0 255\n";
    umbra_labels *t = umbra_labels_load(write_file("t.ctbl", ctbl, strlen(ctbl)));
    check_two(t, "ctbl");
    umbra_labels_free(t);

    const char *snap = "################################################\n"
                       "# ITK-SnAP Label Description File\n"
                       "    0     0    0    0        0  0  0    \"Clear Label\"\n"
                       "    1   255    0    0        1  1  1    \"liver\"\n"
                       "    5     0  128    0        1  1  1    \"kidney left\"\n";
    t = umbra_labels_load(write_file("snap.txt", snap, strlen(snap)));
    CHECK(t && t->count == 3 && umbra_labels_find(t, 0) && umbra_labels_find(t, 0)->rgba[3] == 0, "ITK-SNAP: label 0");
    if (t && t->count == 3) { memmove(t->label, t->label + 1, 2 * sizeof *t->label); t->count = 2; }
    check_two(t, "ITK-SNAP");
    umbra_labels_free(t);

    const char *json = "{\"5\": [0, 0.5, 0, 1, \"kidney left\"], \"1\": [1, 0, 0, 1, \"liver\"]}";
    t = umbra_labels_load(write_file("t.json", json, strlen(json)));
    check_two(t, "JSON");
    umbra_labels_free(t);

    const char *xml = "<LabelTable><Label Key=\"1\" Red=\"1\" Green=\"0\" Blue=\"0\" Alpha=\"1\"><![CDATA[liver]]></Label>"
                      "<Label Key=\"5\" Red=\"0\" Green=\"0.5\" Blue=\"0\" Alpha=\"1\">kidney left</Label></LabelTable>";
    t = umbra_labels_parse(xml, strlen(xml), "xml");
    check_two(t, "Caret XML");
    umbra_labels_free(t);

    /* A .seg.nrrd header (Slicer's segment fields; the data is not read). */
    const char *seg = "NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                      "Segment0_Color:=1 0 0\nSegment0_LabelValue:=1\nSegment0_Name:=liver\nSegment0_Layer:=0\n"
                      "Segment1_Color:=0 0.5 0\nSegment1_LabelValue:=5\nSegment1_Name:=kidney left\n\n"
                      "\001\001\001\001\005\005\005\005";
    t = umbra_labels_load(write_file("s.seg.nrrd", seg, strlen(seg)));   /* the 8 data bytes are not NUL */
    check_two(t, "seg.nrrd");
    umbra_labels_free(t);
}

/* A NIfTI-1 file whose header extension holds the XML table, gzipped. */
static void nifti_extension(void)
{
    unsigned char hdr[352 + 512];
    memset(hdr, 0, sizeof hdr);
    int32_t v = 348;
    memcpy(hdr, &v, 4);
    const char *xml = "<?xml version=\"1.0\"?><CaretExtension><LabelTable>"
                      "<Label Key=\"1\" Red=\"1\" Green=\"0\" Blue=\"0\" Alpha=\"1\">liver</Label>"
                      "<Label Key=\"5\" Red=\"0\" Green=\"0.5\" Blue=\"0\" Alpha=\"1\">kidney left</Label>"
                      "</LabelTable></CaretExtension>";
    int32_t esize = (int32_t)((8 + strlen(xml) + 15) / 16 * 16), ecode = 0;
    float vox = (float)(352 + esize);
    memcpy(hdr + 108, &vox, 4);
    hdr[348] = 1;
    memcpy(hdr + 352, &esize, 4);
    memcpy(hdr + 356, &ecode, 4);
    memcpy(hdr + 360, xml, strlen(xml));
    char path[512];
    snprintf(path, sizeof path, "%s/seg.nii.gz", dir);
    gzFile gz = gzopen(path, "wb");
    gzwrite(gz, hdr, (unsigned)(352 + esize));
    gzwrite(gz, "\001\005", 2);
    gzclose(gz);
    umbra_labels *t = umbra_labels_load(path);
    check_two(t, "NIfTI extension");
    umbra_labels_free(t);

    hdr[348] = 0;             /* no extension */
    umbra_labels *none = umbra_labels_load(write_file("plain.nii", hdr, 352));
    CHECK(!none && strstr(umbra_error(), "plain.nii") && strstr(umbra_error(), "extension"), "%s", umbra_error());
}

static void errors(void)
{
    struct { const char *name, *text, *says; } bad[] = {
        {"dup.ctbl", "1 a 1 2 3 255\n1 b 4 5 6 255\n", "twice"},
        {"range.ctbl", "1 a 300 2 3 255\n", "outside [0,1]"},
        {"neg.json", "{\"-1\": [1, 0, 0, 1]}", "outside 0..65535"},
        {"short.json", "{\"1\": [1, 0]}", "not label"},
        {"junk.txt", "hello world\n", "line 1"},
        {"empty.ctbl", "# nothing\n", "no labels"},
        {"bad.json", "{\"1\": ", "JSON"},
        {"bad.xml", "<LabelTable><Label Key=\"1\"", "XML"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        umbra_labels *t = umbra_labels_load(write_file(bad[i].name, bad[i].text, strlen(bad[i].text)));
        CHECK(!t && strstr(umbra_error(), bad[i].name) && strstr(umbra_error(), bad[i].says),
              "%s: %s", bad[i].name, t ? "accepted" : umbra_error());
        umbra_labels_free(t);
    }
    char missing[300];
    snprintf(missing, sizeof missing, "%s/missing.ctbl", dir);
    CHECK(!umbra_labels_load(missing) && strstr(umbra_error(), "missing.ctbl"), "%s", umbra_error());
    CHECK(!umbra_labels_load(dir), "a folder: %s", umbra_error());
}

static void totalseg(void)
{
    const char *path = UMBRA_SHARED_DATA "/totalseg_example/example_seg.nii.gz";
    FILE *f = fopen(path, "rb");
    if (!f) { printf("skipped: no %s\n", path); return; }
    fclose(f);
    umbra_labels *t = umbra_labels_load(path);
    CHECK(t && t->count >= 42, "totalseg: %s", t ? "too few labels" : umbra_error());
    if (t) {
        const umbra_label *spleen = umbra_labels_find(t, 1), *kr = umbra_labels_find(t, 2);
        CHECK(spleen && !strcmp(spleen->name, "spleen") && spleen->rgba[1] == 1 && spleen->rgba[0] == 0, "label 1");
        CHECK(kr && !strcmp(kr->name, "kidney_right") && kr->rgba[2] == 1, "label 2");
        /* every label the segmentation uses has an entry */
        umbra_load_options lo;
        umbra_load_options_default(&lo);
        lo.quiet = 1;
        umbra_volume *seg = umbra_volume_load(path, &lo);
        CHECK(seg != NULL, "%s", umbra_error());
        int missing = 0;
        for (int64_t i = 0; seg && i < umbra_volume_count(seg); i++) {
            int v = ((const uint8_t *)seg->data)[i];
            if (v && !umbra_labels_find(t, v)) missing++;
        }
        CHECK(missing == 0, "%d voxels have a label the table lacks", missing);
        printf("totalseg: %d labels, 1 = %s\n", t->count, spleen ? spleen->name : "?");
        umbra_volume_free(seg);
    }
    umbra_labels_free(t);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/umbra-labels-XXXXXX");
    if (!mkdtemp(dir)) return 1;
    text_formats();
    nifti_extension();
    errors();
    totalseg();
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd)) return 1;
    return check_finish("test_labels");
}
