/* nrrd.c -- placeholder until the reader lands. */
#include "io.h"
umbra_volume *umbra_read_nrrd(const char *path, const umbra_load_options *opt)
{
    (void)opt;
    umbra_error_set("'%s': this reader is not written yet", path);
    return NULL;
}
