/* tf_load.c -- a transfer function by name or path: a preset, a 3D Slicer
 * file, or ParaView colour-map JSON. */
#include "tf.h"
#include "base/files.h"
#include "umbra.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

umbra_tf *umbra_tf_load(const char *path)
{
    if (um_tf_is_slicer_path(path)) return um_tf_load_slicer(path);
    char *data;
    size_t len;
    if (um_read_file(path, 64u << 20, &data, &len)) return NULL;
    umbra_tf *tf = umbra_tf_parse(data, len, path);
    free(data);
    return tf;
}

umbra_tf *umbra_tf_from_arg(const char *arg, const umbra_volume *vol)
{
    umbra_tf *tf = umbra_tf_preset(arg, vol);
    if (tf) return tf;
    /* file.xml#Name picks one of a Slicer presets file's properties. */
    if (access(arg, F_OK) != 0 && !(strchr(arg, '#') && um_tf_is_slicer_path(arg))) {
        /* No preset has a '.' or '/' in its name: such an argument is a
         * file's path, and the message says why it cannot be read. */
        if (strchr(arg, '/') || strchr(arg, '.'))
            umbra_error_set("cannot open the transfer-function file '%s': %s", arg, strerror(errno));
        else
            umbra_error_set("'%s' is neither a transfer-function preset (see 'umbra presets') nor a file", arg);
        return NULL;
    }
    return umbra_tf_load(arg);
}
