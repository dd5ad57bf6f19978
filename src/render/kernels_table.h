/* kernels_table.h -- every vector kernel at the width SIMD_WIDTH, in the
 * table a frame runs (included once per width, by kernels_avx2.c and
 * kernels_avx512.c, which name it SIMD_TABLE). */
#include "render/lightvol/sweep_simd.h"
#include "render/ray/march_simd.h"
#include "render/ray/project_simd.h"
#include "render/simd/walk.h"
#include "render/slice/slice_simd.h"

static const um_simd SIMD_TABLE = {SIMD_NAME, W,         reads_type, march,     batch_classify, batch_shade,
                                      eye_row,   light_row, walk_runs,  sweep_row,
                                      line_values, line_extreme};
