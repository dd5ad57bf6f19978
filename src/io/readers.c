/* readers.c -- the table of readers that umbra_volume_load walks: a
 * format's file name endings, how its first bytes look (for files named
 * otherwise), and its reader. Adding a format is one reader file and one
 * row here. */
#include "io/io.h"

#include <string.h>

static int tiff_magic(const unsigned char *b, size_t n)
{
    return n >= 4 && (!memcmp(b, "II*\0", 4) || !memcmp(b, "MM\0*", 4));
}

static int vtk_magic(const unsigned char *b, size_t n)
{
    return n >= 14 && !memcmp(b, "# vtk DataFile", 14);
}

static int nifti_magic(const unsigned char *b, size_t n)
{
    return n >= 348 && (!memcmp(b + 344, "n+1\0", 4) || !memcmp(b + 4, "n+2\0", 4));
}

static int dicom_magic(const unsigned char *b, size_t n)
{
    return n >= 132 && !memcmp(b + 128, "DICM", 4);
}

#define ENDINGS(...) ((const char *const[]){__VA_ARGS__, NULL})

const um_reader um_readers[] = {
    {"NRRD", ENDINGS(".nrrd", ".nhdr"), NULL, um_read_nrrd},
    {"MetaImage", ENDINGS(".mhd", ".mha"), NULL, um_read_mhd},
    {"NIfTI", ENDINGS(".nii", ".nii.gz", ".hdr", ".hdr.gz", ".img", ".img.gz"), nifti_magic, um_read_nifti},
    {"VTK XML ImageData", ENDINGS(".vti"), NULL, um_read_vti},
    {"VTK legacy", ENDINGS(".vtk"), vtk_magic, um_read_vtk},
    {"TIFF", ENDINGS(".tif", ".tiff"), tiff_magic, um_read_tiff},
    {"Voreen VVD", ENDINGS(".vvd"), NULL, um_read_vvd},
    {"DAT raw header", ENDINGS(".dat"), NULL, um_read_dat},
    {"DICOM", ENDINGS(".dcm", ".dicom", ".ima"), dicom_magic, um_read_dicom},
    {NULL, NULL, NULL, NULL},
};

int um_is_dicom_magic(const unsigned char *head, size_t n) { return dicom_magic(head, n); }
