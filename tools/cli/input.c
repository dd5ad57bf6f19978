/* input.c -- loading the INPUT of a command, checking its output (input.h). */
#include "input.h"
#include "fail.h"
#include "base/atomic.h"

#include <stdio.h>
#include <string.h>
#include <strings.h>

umbra_volume *um_cli_load_input(const um_cli *c)
{
    umbra_volume *vol = umbra_volume_load(c->input, &c->load);
    if (!vol) um_cli_fail("%s", umbra_error());
    return vol;
}

int um_cli_check_output(const char *path, const char *const exts[])
{
    /* What the path is first (a device, a folder, a missing folder says
     * more than its name), then its extension. */
    if (um_atomic_check(path)) return um_cli_fail("%s", umbra_error());
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    int known = 0;
    if (dot && (!slash || dot > slash))
        for (int i = 0; exts[i]; i++) known |= !strcasecmp(dot, exts[i]);
    if (!known) {
        char list[128] = "";
        size_t n = 0;
        for (int i = 0; exts[i] && n < sizeof list; i++)
            n += (size_t)snprintf(list + n, sizeof list - n, "%s%s", i == 0 ? "" : exts[i + 1] ? ", " : " or ", exts[i]);
        return um_cli_fail("'%s': the output must end in %s", path, list);
    }
    return 0;
}
