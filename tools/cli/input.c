/* input.c -- loading the INPUT of a command (input.h). */
#include "input.h"
#include "fail.h"

umbra_volume *um_cli_load_input(const um_cli *c)
{
    umbra_volume *vol = umbra_volume_load(c->input, &c->load);
    if (!vol) um_cli_fail("%s", umbra_error());
    return vol;
}
