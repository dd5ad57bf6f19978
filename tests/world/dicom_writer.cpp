// dicom_writer.cpp -- test_world's DICOM phantom: a uint16 volume (x
// fastest, a raw file) written through GDCM as an MR series, one file a
// slice, each placed by ImagePositionPatient and ImageOrientationPatient.
//   world_dicom_writer RAW OUTDIR NX NY NZ SX SY SZ OX OY OZ RX RY RZ CX CY CZ
// (O: voxel 0's position, R and C: the row and column directions, in LPS;
// the slices step along R x C).
#include <gdcmAttribute.h>
#include <gdcmImage.h>
#include <gdcmImageWriter.h>
#include <gdcmTrace.h>
#include <gdcmUIDGenerator.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char **argv)
{
    if (argc != 18) {
        std::fprintf(stderr, "usage: world_dicom_writer RAW OUTDIR NX NY NZ SX SY SZ OX OY OZ RX RY RZ CX CY CZ\n");
        return 2;
    }
    const int nx = std::atoi(argv[3]), ny = std::atoi(argv[4]), nz = std::atoi(argv[5]);
    double v[12];
    for (int i = 0; i < 12; i++) v[i] = std::atof(argv[6 + i]);
    const double *sp = v, *org = v + 3, *row = v + 6, *col = v + 9;
    const double nrm[3] = {row[1] * col[2] - row[2] * col[1], row[2] * col[0] - row[0] * col[2],
                           row[0] * col[1] - row[1] * col[0]};
    std::vector<unsigned short> buf((size_t)nx * ny * nz);
    std::FILE *f = std::fopen(argv[1], "rb");
    if (!f || std::fread(buf.data(), 2, buf.size(), f) != buf.size()) {
        std::fprintf(stderr, "world_dicom_writer: cannot read %s\n", argv[1]);
        return 1;
    }
    std::fclose(f);
    gdcm::Trace::WarningOff();
    gdcm::UIDGenerator uid;
    const std::string study = uid.Generate(), series = uid.Generate(), frame = uid.Generate();
    for (int k = 0; k < nz; k++) {
        gdcm::SmartPointer<gdcm::Image> im = new gdcm::Image;
        im->SetNumberOfDimensions(2);
        im->SetDimension(0, nx);
        im->SetDimension(1, ny);
        im->SetPixelFormat(gdcm::PixelFormat::UINT16);
        im->SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
        double o[3], dc[6] = {row[0], row[1], row[2], col[0], col[1], col[2]};
        for (int a = 0; a < 3; a++) o[a] = org[a] + k * sp[2] * nrm[a];
        im->SetOrigin(o);
        im->SetOrigin(2, o[2]);           // (a 2D image's SetOrigin keeps x and y only)
        im->SetDirectionCosines(dc);
        im->SetSpacing(0, sp[0]);
        im->SetSpacing(1, sp[1]);
        im->SetSpacing(2, sp[2]);
        gdcm::DataElement pixels(gdcm::Tag(0x7fe0, 0x0010));
        pixels.SetByteValue(reinterpret_cast<const char *>(&buf[(size_t)k * nx * ny]), (uint32_t)(2 * nx * ny));
        im->SetDataElement(pixels);
        gdcm::ImageWriter w;
        w.SetImage(*im);
        gdcm::DataSet &ds = w.GetFile().GetDataSet();
        gdcm::Attribute<0x0008, 0x0016> sop_class = {"1.2.840.10008.5.1.4.1.1.4"};   // MR Image Storage
        gdcm::Attribute<0x0008, 0x0018> sop = {uid.Generate()};
        gdcm::Attribute<0x0008, 0x0060> modality = {"MR"};
        gdcm::Attribute<0x0020, 0x000d> study_uid = {study.c_str()};
        gdcm::Attribute<0x0020, 0x000e> series_uid = {series.c_str()};
        gdcm::Attribute<0x0020, 0x0052> frame_uid = {frame.c_str()};
        gdcm::Attribute<0x0020, 0x0013> number = {k + 1};
        gdcm::Attribute<0x0018, 0x0050> thickness = {sp[2]};
        ds.Replace(sop_class.GetAsDataElement());
        ds.Replace(sop.GetAsDataElement());
        ds.Replace(modality.GetAsDataElement());
        ds.Replace(study_uid.GetAsDataElement());
        ds.Replace(series_uid.GetAsDataElement());
        ds.Replace(frame_uid.GetAsDataElement());
        ds.Replace(number.GetAsDataElement());
        ds.Replace(thickness.GetAsDataElement());
        char name[4096];
        std::snprintf(name, sizeof name, "%s/slice%03d.dcm", argv[2], k);
        w.SetFileName(name);
        if (!w.Write()) {
            std::fprintf(stderr, "world_dicom_writer: cannot write %s\n", name);
            return 1;
        }
    }
    return 0;
}
