/* module.c -- the _umbra extension module: umbra's C library for the
 * Python package umbra (python/umbra/__init__.py). */
#include "pyumbra.h"

#include "cli/scene.h"

PyObject *pyumbra_error;

PyObject *pyumbra_raise(void)
{
    PyErr_SetString(pyumbra_error, umbra_error());
    return NULL;
}

static PyObject *version(PyObject *self, PyObject *noargs)
{
    (void)self;
    (void)noargs;
    return PyUnicode_FromString(umbra_version());
}

static PyObject *option_is_flag(PyObject *self, PyObject *args)
{
    (void)self;
    const char *opt;
    if (!PyArg_ParseTuple(args, "s", &opt)) return NULL;
    return PyBool_FromLong(um_scene_option_is_flag(opt));
}

static PyMethodDef module_functions[] = {
    {"load", pyumbra_load, METH_VARARGS, "load(path, argv) -> Volume"},
    {"load_rgba", pyumbra_load_rgba, METH_VARARGS, "load_rgba(path, argv) -> (opacity, red, green, blue, count)"},
    {"wrap", pyumbra_wrap, METH_VARARGS, "wrap(buffer, order, spacing, origin, direction) -> Volume"},
    {"tf_points", pyumbra_tf_points, METH_VARARGS, "tf_points(colors, opacities) -> TF"},
    {"tf_named", pyumbra_tf_named, METH_VARARGS, "tf_named(preset or path, volume or None) -> TF"},
    {"presets", pyumbra_presets, METH_NOARGS, "[(name, description)]"},
    {"option_is_flag", option_is_flag, METH_VARARGS, "True when --NAME takes no value"},
    {"version", version, METH_NOARGS, "the library's version"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_umbra", "umbra's C library (use the umbra package)", -1, module_functions,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__umbra(void)
{
    PyTypeObject *types[] = {&pyumbra_volume_type, &pyumbra_tf_type, &pyumbra_image_type, &pyumbra_renderer_type};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (PyType_Ready(types[i])) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    pyumbra_error = PyErr_NewExceptionWithDoc("umbra.Error", "a failure of umbra, with its one-sentence message",
                                              NULL, NULL);
    if (!pyumbra_error || PyModule_AddObjectRef(m, "Error", pyumbra_error) ||
        PyModule_AddObjectRef(m, "Renderer", (PyObject *)&pyumbra_renderer_type) ||
        PyModule_AddStringConstant(m, "UMBRA_VERSION", UMBRA_VERSION)) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
