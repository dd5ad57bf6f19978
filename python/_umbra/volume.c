/* volume.c -- _umbra.Volume: an umbra_volume loaded by umbra or wrapped
 * around the caller's buffer (no copy), exporting its voxels through the
 * buffer protocol as a C-ordered (nz, ny, nx) array: numpy.asarray of it
 * is a view that keeps the volume alive. */
#include "pyumbra.h"

#include <string.h>

#include "cli/fail.h"
#include "cli/options.h"
#include "cli/rgba.h"

/* Buffer-protocol format characters of umbra's types, native order. */
static const char *const type_formats[UMBRA_TYPE_COUNT] = {"B", "b", "H", "h", "I", "i", "f", "d"};

static int type_of_format(const char *fmt, Py_ssize_t itemsize, umbra_type *type)
{
    if (!fmt) fmt = "B";
    if (*fmt == '@' || *fmt == '=' || *fmt == '<') fmt++;   /* native order on the machines umbra runs on */
    else if (*fmt == '>' || *fmt == '!') return -1;
    if (strlen(fmt) != 1) return -1;
    /* Integers by size, as numpy names them per platform ('l' is int64 here). */
    const char *ints = "bhilq", *uints = "BHILQ";
    if (strchr(ints, *fmt) && *fmt) {
        if (itemsize == 1) *type = UMBRA_INT8;
        else if (itemsize == 2) *type = UMBRA_INT16;
        else if (itemsize == 4) *type = UMBRA_INT32;
        else return -1;
        return 0;
    }
    if (strchr(uints, *fmt) && *fmt) {
        if (itemsize == 1) *type = UMBRA_UINT8;
        else if (itemsize == 2) *type = UMBRA_UINT16;
        else if (itemsize == 4) *type = UMBRA_UINT32;
        else return -1;
        return 0;
    }
    if (*fmt == 'f' && itemsize == 4) { *type = UMBRA_FLOAT32; return 0; }
    if (*fmt == 'd' && itemsize == 8) { *type = UMBRA_FLOAT64; return 0; }
    return -1;
}

int pyumbra_doubles(PyObject *seq, double *out, int n, const char *what)
{
    PyObject *fast = PySequence_Fast(seq, what);
    if (!fast) return -1;
    if (PySequence_Fast_GET_SIZE(fast) != n) {
        PyErr_Format(PyExc_ValueError, "%s must have %d numbers", what, n);
        Py_DECREF(fast);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(fast, i));
        if (out[i] == -1 && PyErr_Occurred()) { Py_DECREF(fast); return -1; }
    }
    Py_DECREF(fast);
    return 0;
}

static pyumbra_volume *new_volume(void)
{
    pyumbra_volume *v = PyObject_New(pyumbra_volume, &pyumbra_volume_type);
    if (!v) return NULL;
    v->vol = NULL;
    memset(&v->view, 0, sizeof v->view);
    return v;
}

/* The (path, argv) of load and load_rgba: argv the input options as the
 * command line spells them (--raw, --spacing, --origin, --array,
 * --component, --quiet), parsed by the CLI's own parser into c. 0, or -1
 * with the Python error set and c freed. */
static int parse_load_args(PyObject *args, const char **path, um_cli *c)
{
    PyObject *list;
    if (!PyArg_ParseTuple(args, "sO!", path, &PyList_Type, &list)) return -1;
    Py_ssize_t n = PyList_GET_SIZE(list);
    if (n > 64) {
        PyErr_Format(PyExc_ValueError, "too many load options");
        return -1;
    }
    char *argv[66];
    argv[0] = "load";
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *o = PyList_GET_ITEM(list, i);
        if (!PyUnicode_Check(o)) {
            PyErr_Format(PyExc_TypeError, "load options must be strings");
            return -1;
        }
        if (!(argv[i + 1] = (char *)PyUnicode_AsUTF8(o))) return -1;
    }
    um_cli_init(c);
    char msg[1024];
    um_cli_capture(msg, sizeof msg);
    int bad = um_cli_parse(c, (int)n + 1, argv, 1) || c->positional_count;
    um_cli_capture(NULL, 0);
    if (bad) {
        PyErr_SetString(pyumbra_error, c->positional_count ? "unexpected load argument" : msg);
        um_cli_free(c);
        return -1;
    }
    return 0;
}

/* _umbra.load(path, argv) */
PyObject *pyumbra_load(PyObject *self, PyObject *args)
{
    (void)self;
    const char *path;
    um_cli c;
    if (parse_load_args(args, &path, &c)) return NULL;
    pyumbra_volume *v = new_volume();
    if (!v) { um_cli_free(&c); return NULL; }
    Py_BEGIN_ALLOW_THREADS
    v->vol = umbra_volume_load(path, &c.load);
    Py_END_ALLOW_THREADS
    um_cli_free(&c);
    if (!v->vol) { Py_DECREF(v); return pyumbra_raise(); }
    return (PyObject *)v;
}

/* _umbra.load_rgba(path, argv) -> (opacity, red, green, blue, count): a
 * 3- or 4-component file as `umbra render --rgba` loads it (tools/cli's
 * um_cli_load_rgba): the colour volumes, and the volume whose opacity is
 * drawn (the alpha in [0,1], or the colours' luminance). */
PyObject *pyumbra_load_rgba(PyObject *self, PyObject *args)
{
    (void)self;
    const char *path;
    um_cli c;
    if (parse_load_args(args, &path, &c)) return NULL;
    c.input = path;
    pyumbra_volume *v[4];
    for (int k = 0; k < 4; k++)
        if (!(v[k] = new_volume())) {
            for (int j = 0; j < k; j++) Py_DECREF(v[j]);
            um_cli_free(&c);
            return NULL;
        }
    um_cli_channels ch;
    umbra_volume *op;
    char msg[1024];
    /* With the GIL held: the CLI's message capture is one buffer. */
    um_cli_capture(msg, sizeof msg);
    op = um_cli_load_rgba(&c, &ch);
    um_cli_capture(NULL, 0);
    const int count = c.rgba;
    um_cli_free(&c);
    if (!op) {
        um_cli_channels_free(&ch);
        for (int k = 0; k < 4; k++) Py_DECREF(v[k]);
        PyErr_SetString(pyumbra_error, msg);
        return NULL;
    }
    v[0]->vol = op;
    for (int k = 1; k < 4; k++) {
        v[k]->vol = ch.vol[k];
        ch.vol[k] = NULL;
    }
    um_cli_channels_free(&ch);
    return Py_BuildValue("(NNNNi)", (PyObject *)v[0], (PyObject *)v[1], (PyObject *)v[2], (PyObject *)v[3], count);
}

/* _umbra.wrap(buffer, order, spacing, origin, directions): order "C"
 * (shape nz,ny,nx) or "F" (shape nx,ny,nz); both keep x fastest, so
 * umbra reads the caller's memory as it is. */
PyObject *pyumbra_wrap(PyObject *self, PyObject *args)
{
    (void)self;
    PyObject *obj, *sp, *org, *dir;
    const char *order;
    if (!PyArg_ParseTuple(args, "OsOOO", &obj, &order, &sp, &org, &dir)) return NULL;
    double spacing[3], origin[3], directions[3][3], flat[9];
    if (pyumbra_doubles(sp, spacing, 3, "spacing") || pyumbra_doubles(org, origin, 3, "origin") ||
        pyumbra_doubles(dir, flat, 9, "direction"))
        return NULL;
    for (int r = 0; r < 3; r++)
        for (int col = 0; col < 3; col++) directions[r][col] = flat[3 * r + col];
    int fortran = !strcmp(order, "F");
    if (!fortran && strcmp(order, "C")) return PyErr_Format(PyExc_ValueError, "order must be 'C' or 'F'");

    pyumbra_volume *v = new_volume();
    if (!v) return NULL;
    if (PyObject_GetBuffer(obj, &v->view, (fortran ? PyBUF_F_CONTIGUOUS : PyBUF_C_CONTIGUOUS) | PyBUF_FORMAT)) {
        memset(&v->view, 0, sizeof v->view);
        Py_DECREF(v);
        return NULL;
    }
    umbra_type type;
    if (v->view.ndim != 3) {
        PyErr_Format(PyExc_ValueError, "a volume is a 3-dimensional array, not %d-dimensional", v->view.ndim);
    } else if (type_of_format(v->view.format, v->view.itemsize, &type)) {
        PyErr_Format(PyExc_TypeError, "umbra volumes hold uint8, int8, uint16, int16, uint32, int32, float32 or "
                     "float64 values in native byte order, not '%s' (convert with astype)", v->view.format);
    } else {
        int64_t dims[3];
        for (int a = 0; a < 3; a++) dims[a] = v->view.shape[fortran ? a : 2 - a];
        Py_BEGIN_ALLOW_THREADS   /* the statistics take a pass over the data */
        v->vol = umbra_volume_wrap(v->view.buf, type, dims, UMBRA_ORDER_X_FASTEST, spacing, origin,
                                   (const double(*)[3])directions, NULL, NULL);
        Py_END_ALLOW_THREADS
        if (v->vol) return (PyObject *)v;
        pyumbra_raise();
    }
    Py_DECREF(v);
    return NULL;
}

static void volume_dealloc(pyumbra_volume *v)
{
    umbra_volume_free(v->vol);
    if (v->view.obj) PyBuffer_Release(&v->view);
    PyObject_Free(v);
}

static int volume_getbuffer(pyumbra_volume *v, Py_buffer *view, int flags)
{
    const umbra_volume *vol = v->vol;
    /* shape and strides live in the Py_buffer's internal slot: 6 values. */
    Py_ssize_t *geo = PyMem_Malloc(6 * sizeof *geo);
    if (!geo) { PyErr_NoMemory(); return -1; }
    const Py_ssize_t item = (Py_ssize_t)umbra_type_size(vol->type);
    for (int a = 0; a < 3; a++) geo[a] = (Py_ssize_t)vol->dims[2 - a];
    geo[5] = item;
    geo[4] = item * geo[2];
    geo[3] = geo[4] * geo[1];
    view->buf = vol->data;
    view->obj = (PyObject *)v;
    Py_INCREF(v);
    view->len = (Py_ssize_t)umbra_volume_bytes(vol);
    view->itemsize = item;
    view->readonly = v->view.obj ? v->view.readonly : 0;
    if ((flags & PyBUF_WRITABLE) && view->readonly) {
        Py_DECREF(v);
        view->obj = NULL;
        PyMem_Free(geo);
        PyErr_SetString(PyExc_BufferError, "the volume wraps a read-only array");
        return -1;
    }
    view->ndim = 3;
    view->format = (flags & PyBUF_FORMAT) ? (char *)type_formats[vol->type] : NULL;
    view->shape = geo;
    view->strides = geo + 3;
    view->suboffsets = NULL;
    view->internal = geo;
    return 0;
}

static void volume_releasebuffer(pyumbra_volume *v, Py_buffer *view)
{
    (void)v;
    PyMem_Free(view->internal);
}

static PyBufferProcs volume_buffer = {(getbufferproc)volume_getbuffer, (releasebufferproc)volume_releasebuffer};

static PyObject *triple(const double *d) { return Py_BuildValue("(ddd)", d[0], d[1], d[2]); }

static PyObject *volume_get(pyumbra_volume *v, void *what)
{
    const umbra_volume *vol = v->vol;
    const char *w = what;
    if (!strcmp(w, "dims")) return Py_BuildValue("(LLL)", (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2]);
    if (!strcmp(w, "type")) return PyUnicode_FromString(umbra_type_name(vol->type));
    if (!strcmp(w, "spacing")) return triple(vol->spacing);
    if (!strcmp(w, "origin")) return triple(vol->origin);
    if (!strcmp(w, "direction"))
        return Py_BuildValue("((ddd)(ddd)(ddd))", vol->directions[0][0], vol->directions[0][1], vol->directions[0][2],
                             vol->directions[1][0], vol->directions[1][1], vol->directions[1][2],
                             vol->directions[2][0], vol->directions[2][1], vol->directions[2][2]);
    if (!strcmp(w, "stats")) {
        if (!vol->have_stats) Py_RETURN_NONE;
        return Py_BuildValue("{s:d,s:d,s:d,s:d,s:d}", "min", vol->min, "max", vol->max, "mean", vol->mean,
                             "p01", vol->p01, "p99", vol->p99);
    }
    if (!strcmp(w, "space")) {
        if (vol->space == UMBRA_SPACE_NONE) Py_RETURN_NONE;
        return PyUnicode_FromString(umbra_space_name(vol->space));
    }
    if (!strcmp(w, "file_space")) {
        if (!vol->file_space[0]) Py_RETURN_NONE;
        return PyUnicode_FromString(vol->file_space);
    }
    if (!strcmp(w, "generation")) return PyLong_FromUnsignedLongLong(vol->generation);
    Py_RETURN_NONE;
}

static PyObject *volume_modified(pyumbra_volume *v, PyObject *noargs)
{
    (void)noargs;
    int rc;
    Py_BEGIN_ALLOW_THREADS
    rc = umbra_volume_modified(v->vol);
    Py_END_ALLOW_THREADS
    if (rc) return pyumbra_raise();
    Py_RETURN_NONE;
}

static PyObject *volume_sample(pyumbra_volume *v, PyObject *args)
{
    double x, y, z, value;
    if (!PyArg_ParseTuple(args, "ddd", &x, &y, &z)) return NULL;
    if (!umbra_volume_sample(v->vol, x, y, z, &value)) Py_RETURN_NONE;
    return PyFloat_FromDouble(value);
}

static PyGetSetDef volume_getset[] = {
    {"dims", (getter)volume_get, NULL, "(nx, ny, nz)", "dims"},
    {"type", (getter)volume_get, NULL, "the voxel type's name", "type"},
    {"spacing", (getter)volume_get, NULL, "(sx, sy, sz), world units", "spacing"},
    {"origin", (getter)volume_get, NULL, "world position of voxel (0,0,0)", "origin"},
    {"direction", (getter)volume_get, NULL, "index-to-world unit columns, rows of a 3x3", "direction"},
    {"stats", (getter)volume_get, NULL, "min, max, mean, p01, p99 (or None)", "stats"},
    {"space", (getter)volume_get, NULL, "the patient space of the world (\"LPS\") or None", "space"},
    {"file_space", (getter)volume_get, NULL, "the file's own name for its space, or None", "file_space"},
    {"generation", (getter)volume_get, NULL, "the caches' key, new after modified()", "generation"},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef volume_methods[] = {
    {"modified", (PyCFunction)volume_modified, METH_NOARGS, "the voxels changed in place: rebuild caches and statistics"},
    {"sample", (PyCFunction)volume_sample, METH_VARARGS, "trilinear value at index coordinates, or None outside"},
    {NULL, NULL, 0, NULL},
};

PyTypeObject pyumbra_volume_type = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "umbra._umbra.Volume",
    .tp_basicsize = sizeof(pyumbra_volume),
    .tp_dealloc = (destructor)volume_dealloc,
    .tp_as_buffer = &volume_buffer,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "an umbra volume (use umbra.Volume or umbra.load)",
    .tp_getset = volume_getset,
    .tp_methods = volume_methods,
};
