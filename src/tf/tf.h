/* tf.h -- the transfer-function modules' shared declarations: the core
 * (tf.c) is public; ParaView JSON (tf_paraview.c), 3D Slicer files
 * (tf_slicer.c, tf_slicer_presets.c) and the presets (tf_presets.c) are
 * reached through umbra_tf_load and umbra_tf_from_arg (tf_load.c). */
#ifndef UMBRA_TF_TF_H
#define UMBRA_TF_TF_H

#include "umbra.h"

/* A TF from Slicer's scalarOpacity, gradientOpacity (may be NULL) and
 * colorTransfer strings; 'what' names them in messages. */
umbra_tf *um_tf_slicer_strings(const char *scalar_opacity, const char *gradient_opacity,
                                  const char *color_transfer, const char *what);
/* The VolumeProperty of an XML text called name= name (NULL: the first). */
umbra_tf *um_tf_parse_slicer_xml(const char *text, size_t len, const char *what, const char *name);
/* For umbra_tf_load: 1 for .vp, .xml, .mrml and "file.xml#Name" paths. */
int um_tf_is_slicer_path(const char *path);
umbra_tf *um_tf_load_slicer(const char *path);
/* Slicer's presets (by umbra name, alias or Slicer name; NULL if none) and
 * their names and descriptions (NULL past the end). */
umbra_tf *um_tf_slicer_preset(const char *name);
const char *um_tf_slicer_preset_name(int i);
const char *um_tf_slicer_preset_description(int i);
/* One 2D-TF widget's opacity at value v and gradient magnitude g (tf2d.c),
 * for the renderer's table. */
double um_tf2d_widget_opacity(const umbra_tf2d_widget *w, double v, double g);

#endif
