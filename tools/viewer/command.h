/* command.h -- what umbra view writes beside a screenshot (command.c). */
#ifndef UM_VIEWER_COMMAND_H
#define UM_VIEWER_COMMAND_H

#include "view.h"

/* x as the shortest of %.15g, %.16g, %.17g that strtod reads back as x
 * (0.2, not 0.20000000000000001), in buf; returns buf. */
enum { UM_SHORTEST_LEN = 32 };
const char *um_viewer_shortest(char buf[UM_SHORTEST_LEN], double x);

/* umbra render with every option that makes this view's full frame (o,
 * the TF argument tfarg, "" for none) into out, its words quoted for a POSIX shell;
 * NULL when out of memory. The caller frees it. */
char *um_viewer_render_command(const um_viewer_args *va, const umbra_render_options *o, const char *tfarg,
                               const char *out);
/* ParaView colour-map JSON of a TF (exact: %.17g) into a new file at path
 * (never over an existing one); 0 or -1 (errno set). */
int um_viewer_write_tf_json(const umbra_tf *tf, const char *path);

#endif
