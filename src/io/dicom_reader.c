/* dicom_reader.c -- umbra_dicom_reader, the program that reads DICOM
 * series with GDCM for um_read_dicom (see dicom_wire.h): run as
 * `umbra_dicom_reader PATH QUIET HAVE_SPACING`, it answers on its
 * standard output. */
#include "io/io.h"
#include "umbra.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: umbra_dicom_reader PATH QUIET HAVE_SPACING\n"
                        "(umbra runs it to read DICOM series; see src/io/dicom_wire.h)\n");
        return 2;
    }
    umbra_load_options opt;
    umbra_load_options_default(&opt);
    opt.quiet = argv[2][0] == '1';
    opt.have_spacing = argv[3][0] == '1';
    /* The frames go to what is standard output now; whatever a library
     * prints there goes to /dev/null instead of into them. */
    int fd = dup(STDOUT_FILENO), devnull = open("/dev/null", O_WRONLY);
    if (fd < 0 || devnull < 0 || dup2(devnull, STDOUT_FILENO) < 0) {
        fprintf(stderr, "umbra_dicom_reader: cannot set up its output: %s\n", strerror(errno));
        return 1;
    }
    close(devnull);
    um_dicom_serve(fd, argv[1], &opt);
    return 0;
}
