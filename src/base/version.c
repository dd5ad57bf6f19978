/* version.c -- the library's version, as compiled (umbra.h's macros at the
 * time the library was built, which a program's copy of the header may
 * not match). */
#include "umbra.h"

const char *umbra_version(void) { return UMBRA_VERSION; }

int umbra_version_number(void) { return UMBRA_VERSION_NUMBER; }
