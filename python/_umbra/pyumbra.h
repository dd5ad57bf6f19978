/* pyumbra.h -- the parts of the _umbra extension module (module.c):
 * volumes (volume.c), transfer functions (tf.c), images and renderers
 * (render.c). Python's umbra package (python/umbra/__init__.py) wraps
 * them in the documented classes. */
#ifndef PYUMBRA_H
#define PYUMBRA_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "umbra.h"

/* umbra.Error: every failure of the library, with its message. */
extern PyObject *pyumbra_error;
/* Raise umbra.Error with umbra_error()'s message; returns NULL. */
PyObject *pyumbra_raise(void);

typedef struct {
    PyObject_HEAD
    umbra_volume *vol;
    Py_buffer view;             /* the caller's array (wrap), else view.obj NULL */
} pyumbra_volume;

typedef struct {
    PyObject_HEAD
    umbra_tf *tf;
} pyumbra_tf;

extern PyTypeObject pyumbra_volume_type, pyumbra_tf_type, pyumbra_image_type, pyumbra_renderer_type;

PyObject *pyumbra_load(PyObject *self, PyObject *args);
PyObject *pyumbra_load_rgba(PyObject *self, PyObject *args);
PyObject *pyumbra_wrap(PyObject *self, PyObject *args);
PyObject *pyumbra_tf_points(PyObject *self, PyObject *args);
PyObject *pyumbra_tf_named(PyObject *self, PyObject *args);
PyObject *pyumbra_presets(PyObject *self, PyObject *noargs);

/* A Python sequence of n floats into out; 0, or -1 with an exception. */
int pyumbra_doubles(PyObject *seq, double *out, int n, const char *what);

#endif
