/* tf.c -- _umbra.TF: a transfer function from points, a preset or a file. */
#include "pyumbra.h"

static PyObject *wrap_tf(umbra_tf *tf)
{
    if (!tf) return pyumbra_raise();
    pyumbra_tf *t = PyObject_New(pyumbra_tf, &pyumbra_tf_type);
    if (!t) { umbra_tf_free(tf); return NULL; }
    t->tf = tf;
    return (PyObject *)t;
}

/* Points of n numbers each from a list of tuples; NULL with an exception. */
static double *points(PyObject *list, int n, Py_ssize_t *count, const char *what)
{
    PyObject *fast = PySequence_Fast(list, what);
    if (!fast) return NULL;
    Py_ssize_t k = PySequence_Fast_GET_SIZE(fast);
    if (k > 100000) { Py_DECREF(fast); PyErr_Format(PyExc_ValueError, "too many %s", what); return NULL; }
    double *out = PyMem_Malloc((size_t)(k ? k : 1) * (size_t)n * sizeof *out);
    if (!out) { Py_DECREF(fast); PyErr_NoMemory(); return NULL; }
    for (Py_ssize_t i = 0; i < k; i++)
        if (pyumbra_doubles(PySequence_Fast_GET_ITEM(fast, i), out + i * n, n, what)) {
            PyMem_Free(out);
            Py_DECREF(fast);
            return NULL;
        }
    Py_DECREF(fast);
    *count = k;
    return out;
}

/* _umbra.tf_points(colors, opacities): colors [(x, r, g, b)], opacities
 * [(x, a, midpoint, sharpness)]. */
PyObject *pyumbra_tf_points(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *cl, *ol;
    if (!PyArg_ParseTuple(args, "OO", &cl, &ol)) return NULL;
    Py_ssize_t nc, no;
    double *c = points(cl, 4, &nc, "colour points (x, r, g, b)");
    if (!c) return NULL;
    double *o = points(ol, 4, &no, "opacity points (x, a, midpoint, sharpness)");
    if (!o) { PyMem_Free(c); return NULL; }
    umbra_tf_color_point *cp = PyMem_Malloc((size_t)(nc ? nc : 1) * sizeof *cp);
    umbra_tf_opacity_point *op = PyMem_Malloc((size_t)(no ? no : 1) * sizeof *op);
    PyObject *result = NULL;
    if (!cp || !op) {
        PyErr_NoMemory();
    } else {
        for (Py_ssize_t i = 0; i < nc; i++) cp[i] = (umbra_tf_color_point){c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]};
        for (Py_ssize_t i = 0; i < no; i++) op[i] = (umbra_tf_opacity_point){o[4 * i], o[4 * i + 1], o[4 * i + 2], o[4 * i + 3]};
        result = wrap_tf(umbra_tf_new(cp, (int)nc, op, (int)no));
    }
    PyMem_Free(cp);
    PyMem_Free(op);
    PyMem_Free(c);
    PyMem_Free(o);
    return result;
}

/* _umbra.tf_named(name, volume or None): a preset (data-relative ones
 * need the volume) or a file, as --tf takes them. */
PyObject *pyumbra_tf_named(PyObject *self, PyObject *args)
{
    (void)self;
    const char *name;
    PyObject *vobj;
    if (!PyArg_ParseTuple(args, "sO", &name, &vobj)) return NULL;
    const umbra_volume *vol = NULL;
    if (vobj != Py_None) {
        if (!PyObject_TypeCheck(vobj, &pyumbra_volume_type)) return PyErr_Format(PyExc_TypeError, "not a volume");
        vol = ((pyumbra_volume *)vobj)->vol;
    }
    umbra_tf *tf;
    Py_BEGIN_ALLOW_THREADS
    tf = umbra_tf_from_arg(name, vol);
    Py_END_ALLOW_THREADS
    return wrap_tf(tf);
}

PyObject *pyumbra_presets(PyObject *self, PyObject *noargs)
{
    (void)self;
    (void)noargs;
    PyObject *list = PyList_New(0);
    for (int i = 0; list && umbra_tf_preset_name(i); i++) {
        PyObject *t = Py_BuildValue("(ss)", umbra_tf_preset_name(i), umbra_tf_preset_description(i));
        if (!t || PyList_Append(list, t)) { Py_XDECREF(t); Py_DECREF(list); return NULL; }
        Py_DECREF(t);
    }
    return list;
}

static void tf_dealloc(pyumbra_tf *t)
{
    umbra_tf_free(t->tf);
    PyObject_Free(t);
}

static PyObject *tf_get(pyumbra_tf *t, void *what)
{
    const umbra_tf *tf = t->tf;
    if (*(const char *)what == 'n') return PyUnicode_FromString(tf->name);
    if (*(const char *)what == 'h') return PyBool_FromLong(tf->hounsfield);
    if (*(const char *)what == 'c') {
        PyObject *l = PyList_New(tf->ncolor);
        for (int i = 0; l && i < tf->ncolor; i++) {
            const umbra_tf_color_point *p = &tf->color[i];
            PyObject *o = Py_BuildValue("(dddd)", p->x, p->r, p->g, p->b);
            if (!o) { Py_DECREF(l); return NULL; }
            PyList_SET_ITEM(l, i, o);
        }
        return l;
    }
    PyObject *l = PyList_New(tf->nopacity);
    for (int i = 0; l && i < tf->nopacity; i++) {
        const umbra_tf_opacity_point *p = &tf->opacity[i];
        PyObject *o = Py_BuildValue("(dddd)", p->x, p->a, p->midpoint, p->sharpness);
        if (!o) { Py_DECREF(l); return NULL; }
        PyList_SET_ITEM(l, i, o);
    }
    return l;
}

static PyObject *tf_eval(pyumbra_tf *t, PyObject *args)
{
    double s, rgb[3], a;
    if (!PyArg_ParseTuple(args, "d", &s)) return NULL;
    umbra_tf_eval(t->tf, s, rgb, &a);
    return Py_BuildValue("(dddd)", rgb[0], rgb[1], rgb[2], a);
}

static PyObject *tf_check(pyumbra_tf *t, PyObject *args)
{
    PyObject *vobj;
    if (!PyArg_ParseTuple(args, "O!", &pyumbra_volume_type, &vobj)) return NULL;
    char msg[512];
    if (!umbra_tf_check(t->tf, ((pyumbra_volume *)vobj)->vol, msg, sizeof msg)) Py_RETURN_NONE;
    return PyUnicode_FromString(msg);
}

/* tf.set_gradient_opacity([(g, a), ...]): the gradient opacity (an empty
 * list removes it). */
static PyObject *tf_set_gradient(pyumbra_tf *t, PyObject *args)
{
    PyObject *gl;
    if (!PyArg_ParseTuple(args, "O", &gl)) return NULL;
    Py_ssize_t n;
    double *g = points(gl, 2, &n, "gradient-opacity points (g, a)");
    if (!g) return NULL;
    if (n > 1000000) { PyMem_Free(g); return PyErr_Format(PyExc_ValueError, "too many gradient-opacity points"); }
    umbra_tf_gradient_point *gp = PyMem_Malloc((size_t)(n ? n : 1) * sizeof *gp);
    if (!gp) { PyMem_Free(g); return PyErr_NoMemory(); }
    for (Py_ssize_t i = 0; i < n; i++) gp[i] = (umbra_tf_gradient_point){g[2 * i], g[2 * i + 1]};
    int rc = umbra_tf_set_gradient_opacity(t->tf, gp, (int)n);
    PyMem_Free(gp);
    PyMem_Free(g);
    if (rc) return pyumbra_raise();
    t->tf->ignored_gradient = 0;
    Py_RETURN_NONE;
}

static PyObject *tf_get_gradient(pyumbra_tf *t, void *what)
{
    (void)what;
    const umbra_tf *tf = t->tf;
    PyObject *l = PyList_New(tf->ngradient);
    for (int i = 0; l && i < tf->ngradient; i++) {
        PyObject *o = Py_BuildValue("(dd)", tf->gradient[i].g, tf->gradient[i].a);
        if (!o) { Py_DECREF(l); return NULL; }
        PyList_SET_ITEM(l, i, o);
    }
    return l;
}

static PyGetSetDef tf_getset[] = {
    {"gradient_opacity", (getter)tf_get_gradient, NULL, "[(gradient magnitude, opacity multiplier)]", NULL},
    {"name", (getter)tf_get, NULL, "the preset's or file's name", "n"},
    {"hounsfield", (getter)tf_get, NULL, "True for presets in Hounsfield units", "h"},
    {"colors", (getter)tf_get, NULL, "[(x, r, g, b)]", "c"},
    {"opacities", (getter)tf_get, NULL, "[(x, a, midpoint, sharpness)]", "o"},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef tf_methods[] = {
    {"eval", (PyCFunction)tf_eval, METH_VARARGS, "(r, g, b, opacity) at a data value"},
    {"check", (PyCFunction)tf_check, METH_VARARGS, "a warning when the TF cannot show the volume, else None"},
    {"set_gradient_opacity", (PyCFunction)tf_set_gradient, METH_VARARGS, "set the gradient opacity [(g, a)]"},
    {NULL, NULL, 0, NULL},
};

PyTypeObject pyumbra_tf_type = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "umbra._umbra.TF",
    .tp_basicsize = sizeof(pyumbra_tf),
    .tp_dealloc = (destructor)tf_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "an umbra transfer function (use umbra.TransferFunction)",
    .tp_getset = tf_getset,
    .tp_methods = tf_methods,
};
