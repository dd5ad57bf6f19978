/* vec3.h -- small double-precision 3-vector helpers. */
#ifndef UMBRA_BASE_VEC3_H
#define UMBRA_BASE_VEC3_H

#include <math.h>

#define UM_PI 3.14159265358979323846

static inline double v3_dot(const double a[3], const double b[3])
{ return a[0]*b[0] + a[1]*b[1] + a[2]*b[2]; }
static inline void v3_cross(const double a[3], const double b[3], double o[3])
{ double t[3] = { a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0] };
  o[0] = t[0]; o[1] = t[1]; o[2] = t[2]; }
/* Scale a to unit length (a zero vector stays zero); returns the old length. */
static inline double v3_normalize(double a[3])
{
    double n = sqrt(v3_dot(a, a));
    if (n > 0) { a[0] /= n; a[1] /= n; a[2] /= n; }
    return n;
}

#endif
