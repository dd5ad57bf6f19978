/* dicom_wire.h -- how the DICOM reader process answers (dicom.cpp writes,
 * dicom_spawn.c reads).
 *
 * GDCM is built with assertions on (Debian's build), and its parsers and
 * codecs abort, or worse, on some malformed files; and loading its
 * libraries builds its dictionaries at the start of every process that
 * links them (tens of milliseconds). So GDCM lives in a program of its own,
 * umbra_dicom_reader, which um_read_dicom runs for each series: a crash
 * there becomes an error message here, and only DICOM loads pay for GDCM.
 *
 * The reader is run as `umbra_dicom_reader PATH QUIET HAVE_SPACING` (the
 * two flags "0" or "1", umbra_load_options' fields) and answers on its
 * standard output in frames: a kind byte, a uint64 length, the bytes.
 * 'W' warning text (any number), then 'V' (a dicom_wire_header and the
 * voxels) or 'E' (the error message, which names the path). */
#ifndef UMBRA_DICOM_WIRE_H
#define UMBRA_DICOM_WIRE_H

#include <stdint.h>

typedef struct {
    int32_t type;
    int32_t pad;
    int64_t dims[3];
    double spacing[3], origin[3], directions[9];
} dicom_wire_header;

/* The text frames' longest: a longer one is not the reader's. */
enum { DICOM_WIRE_TEXT_MAX = 65536 };

#endif
