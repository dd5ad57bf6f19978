/* numbers.h -- the option values' parsers (numbers.c). Each returns 0, or
 * 1 after printing the error (um_cli_fail) that names the option. */
#ifndef UM_CLI_NUMBERS_H
#define UM_CLI_NUMBERS_H

#include "umbra.h"

/* One finite number, the whole of s. */
int um_cli_parse_number(const char *opt, const char *s, double *out);
/* Exactly n comma-separated numbers, each within [lo, hi] (or any). */
int um_cli_parse_list_in(const char *opt, const char *s, double *out, int n, double lo, double hi);
int um_cli_parse_list(const char *opt, const char *s, double *out, int n);
/* A whole number from lo to hi. */
int um_cli_parse_int(const char *opt, const char *s, int lo, int hi, int *out);
/* --size WxH, each side from 1 to 32768. */
int um_cli_parse_size(const char *s, int *w, int *h);
/* --raw NX,NY,NZ,TYPE[,little|big] into lo. */
int um_cli_parse_raw(const char *s, umbra_load_options *lo);

#endif
