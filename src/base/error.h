/* error.h -- the thread's error message (umbra_error_set and umbra_error
 * are public, include/umbra.h); internal additions. */
#ifndef UMBRA_BASE_ERROR_H
#define UMBRA_BASE_ERROR_H

#include "umbra.h"

/* Put "prefix: " in front of the current error message. */
void um_error_prefix(const char *prefix);

#endif
