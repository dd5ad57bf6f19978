/* render.c -- _umbra.Renderer (an umbra_renderer, its caches kept between
 * frames) and _umbra.Image (a rendered frame, exported through the buffer
 * protocol as a (height, width, 4) float32 array, linear premultiplied
 * RGBA, top row first). Render options are the command line's: the
 * Python layer turns keyword arguments into "--name value" strings and
 * the CLI's own parser checks them, so both take the same options with
 * the same messages. */
#include "pyumbra.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/fail.h"
#include "cli/options.h"
#include "cli/rgba.h"

typedef struct {
    PyObject_HEAD
    umbra_image *img;
    double background[3];
    int alpha;
    Py_ssize_t geo[6];          /* the exported buffer's shape and strides */
} pyumbra_image;

typedef struct {
    PyObject_HEAD
    umbra_renderer *r;
    int busy;                   /* a render runs (the GIL is released meanwhile) */
    /* The last label table loaded, kept while its file is the same (path,
     * size and modification time): a table given by a NIfTI or .seg.nrrd
     * file is its header, read by reading the file, at every frame. */
    char *table_path;
    umbra_labels *table;
    struct stat table_stat;
} pyumbra_renderer;

/* ------------------------------------------------------------------ Image */

static void image_dealloc(pyumbra_image *im)
{
    umbra_image_free(im->img);
    PyObject_Free(im);
}

static int image_getbuffer(pyumbra_image *im, Py_buffer *view, int flags)
{
    (void)flags;
    const Py_ssize_t w = im->img->width, h = im->img->height, f = sizeof(float);
    im->geo[0] = h; im->geo[1] = w; im->geo[2] = 4;
    im->geo[3] = w * 4 * f; im->geo[4] = 4 * f; im->geo[5] = f;
    view->buf = im->img->rgba;
    view->obj = (PyObject *)im;
    Py_INCREF(im);
    view->len = h * w * 4 * f;
    view->itemsize = f;
    view->readonly = 0;
    view->ndim = 3;
    view->format = (flags & PyBUF_FORMAT) ? "f" : NULL;
    view->shape = im->geo;
    view->strides = im->geo + 3;
    view->suboffsets = NULL;
    view->internal = NULL;
    return 0;
}

static PyBufferProcs image_buffer = {(getbufferproc)image_getbuffer, NULL};

static PyObject *image_save(pyumbra_image *im, PyObject *args)
{
    const char *path;
    if (!PyArg_ParseTuple(args, "s", &path)) return NULL;
    int rc;
    Py_BEGIN_ALLOW_THREADS
    rc = umbra_image_write(im->img, path, im->background, im->alpha);
    Py_END_ALLOW_THREADS
    if (rc) return pyumbra_raise();
    Py_RETURN_NONE;
}

/* to_bytes(alpha) -> bytes, 8-bit sRGB as the PNG writer makes them. */
static PyObject *image_to_bytes(pyumbra_image *im, PyObject *args)
{
    int alpha;
    if (!PyArg_ParseTuple(args, "p", &alpha)) return NULL;
    const Py_ssize_t n = (Py_ssize_t)im->img->width * im->img->height * (alpha ? 4 : 3);
    PyObject *b = PyBytes_FromStringAndSize(NULL, n);
    if (!b) return NULL;
    if (umbra_image_to_bytes(im->img, im->background, alpha, (unsigned char *)PyBytes_AS_STRING(b))) {
        Py_DECREF(b);
        return pyumbra_raise();
    }
    return b;
}

static PyObject *image_get(pyumbra_image *im, void *what)
{
    if (*(const char *)what == 'b') return Py_BuildValue("(ddd)", im->background[0], im->background[1], im->background[2]);
    return PyBool_FromLong(im->alpha);
}

static PyGetSetDef image_getset[] = {
    {"background", (getter)image_get, NULL, "the background colour (linear) save() composites over", "b"},
    {"alpha", (getter)image_get, NULL, "True: save() writes PNG with alpha", "a"},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef image_methods[] = {
    {"save", (PyCFunction)image_save, METH_VARARGS, "write PNG (8-bit sRGB) or PFM (linear), by extension"},
    {"to_bytes", (PyCFunction)image_to_bytes, METH_VARARGS, "to_bytes(alpha): 8-bit sRGB RGB or RGBA rows"},
    {NULL, NULL, 0, NULL},
};

PyTypeObject pyumbra_image_type = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "umbra._umbra.Image",
    .tp_basicsize = sizeof(pyumbra_image),
    .tp_dealloc = (destructor)image_dealloc,
    .tp_as_buffer = &image_buffer,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "a rendered image (use umbra.Image)",
    .tp_getset = image_getset,
    .tp_methods = image_methods,
};

/* --------------------------------------------------------------- Renderer */

static PyObject *renderer_new(PyTypeObject *type, PyObject *args, PyObject *kw)
{
    (void)args;
    (void)kw;
    pyumbra_renderer *r = (pyumbra_renderer *)type->tp_alloc(type, 0);
    if (!r) return NULL;
    if (!(r->r = umbra_renderer_new())) { Py_DECREF(r); return pyumbra_raise(); }
    return (PyObject *)r;
}

static void renderer_dealloc(pyumbra_renderer *r)
{
    umbra_labels_free(r->table);
    free(r->table_path);
    umbra_renderer_free(r->r);
    Py_TYPE(r)->tp_free((PyObject *)r);
}

/* The label table of the file at path: the one kept if the file is the
 * same, else loaded (and kept). NULL with umbra's error set. */
static const umbra_labels *renderer_table(pyumbra_renderer *self, const char *path)
{
    struct stat st;
    const int seen = stat(path, &st) == 0;
    if (seen && self->table_path && !strcmp(self->table_path, path) && st.st_size == self->table_stat.st_size &&
        st.st_mtim.tv_sec == self->table_stat.st_mtim.tv_sec && st.st_mtim.tv_nsec == self->table_stat.st_mtim.tv_nsec)
        return self->table;
    umbra_labels *t = umbra_labels_load(path);
    if (!t) return NULL;
    umbra_labels_free(self->table);
    free(self->table_path);
    self->table = t;
    self->table_path = seen ? strdup(path) : NULL;     /* NULL: loaded again next time */
    if (seen) self->table_stat = st;
    return t;
}

static PyObject *stats_dict(const umbra_stats *s)
{
    return Py_BuildValue("{s:i,s:d,s:d,s:d,s:d,s:L,s:L,s:L,s:n,s:O,s:s}", "threads", s->threads,
                         "ms_setup", s->ms_setup, "ms_light", s->ms_light, "ms_render", s->ms_render,
                         "ms_total", s->ms_total, "rays", (long long)s->rays, "samples", (long long)s->samples,
                         "light_samples", (long long)s->light_samples, "light_bytes", (Py_ssize_t)s->light_bytes,
                         "light_cached", s->light_cached ? Py_True : Py_False, "simd", s->simd ? s->simd : "");
}

/* The colour of --rgba: three volumes, and the count of components (4:
 * with no tf the opacity is the alpha's, through the CLI's alpha TF). */
typedef struct {
    const umbra_volume *vol[3];
    int count;
} rgba_arg;

static PyObject *render_parsed(pyumbra_renderer *self, PyObject *vobj, PyObject *tobj, PyObject *lobj,
                               const char *table_path, int labels_only, const umbra_volume *const *chvol,
                               const umbra_tf *const *chtf, Py_ssize_t nch, const rgba_arg *rgba, um_cli *cp);

/* render(volume, tf or None, argv[, labels, table, labels_only, channels,
 * colour, count]) -> (Image, stats dict); channels: a list of up to 3
 * (Volume, TF) pairs drawn beside volume through tf; colour: a tuple of 3
 * Volumes (red, green, blue) drawn as --rgba draws them, volume giving
 * the opacity, count 3 or 4 as the file had. */
static PyObject *renderer_render(pyumbra_renderer *self, PyObject *args)
{
    PyObject *vobj, *tobj, *list, *lobj = Py_None, *chobj = Py_None, *colobj = Py_None;
    const char *table_path = NULL;
    int labels_only = 0;
    rgba_arg rgba = {{NULL, NULL, NULL}, 0};
    if (!PyArg_ParseTuple(args, "O!OO!|OzpOOi", &pyumbra_volume_type, &vobj, &tobj, &PyList_Type, &list, &lobj,
                          &table_path, &labels_only, &chobj, &colobj, &rgba.count))
        return NULL;
    if (colobj != Py_None) {
        if (!PyTuple_Check(colobj) || PyTuple_GET_SIZE(colobj) != 3)
            return PyErr_Format(PyExc_TypeError, "rgba colours must be three Volumes (red, green, blue)");
        for (int k = 0; k < 3; k++) {
            PyObject *o = PyTuple_GET_ITEM(colobj, k);
            if (!PyObject_TypeCheck(o, &pyumbra_volume_type))
                return PyErr_Format(PyExc_TypeError, "rgba colours must be three Volumes (red, green, blue)");
            rgba.vol[k] = ((pyumbra_volume *)o)->vol;
        }
    }
    const umbra_volume *chvol[4] = {NULL};
    const umbra_tf *chtf[4] = {NULL};
    Py_ssize_t nch = 0;
    if (chobj != Py_None) {
        if (!PyList_Check(chobj)) return PyErr_Format(PyExc_TypeError, "channels must be a list of (Volume, tf) pairs");
        nch = PyList_GET_SIZE(chobj);
        if (nch > 3)
            return PyErr_Format(pyumbra_error, "at most 4 channels: the volume and 3 more, not %zd more", nch);
        for (Py_ssize_t k = 0; k < nch; k++) {
            PyObject *p = PyList_GET_ITEM(chobj, k);
            if (!PyTuple_Check(p) || PyTuple_GET_SIZE(p) != 2 ||
                !PyObject_TypeCheck(PyTuple_GET_ITEM(p, 0), &pyumbra_volume_type) ||
                !PyObject_TypeCheck(PyTuple_GET_ITEM(p, 1), &pyumbra_tf_type))
                return PyErr_Format(PyExc_TypeError, "channel %zd must be a (Volume, TransferFunction) pair", k + 1);
            chvol[k + 1] = ((pyumbra_volume *)PyTuple_GET_ITEM(p, 0))->vol;
            chtf[k + 1] = ((pyumbra_tf *)PyTuple_GET_ITEM(p, 1))->tf;
        }
    }
    if (lobj != Py_None && !PyObject_TypeCheck(lobj, &pyumbra_volume_type))
        return PyErr_Format(PyExc_TypeError, "labels must be an umbra.Volume or None");
    if (tobj != Py_None && !PyObject_TypeCheck(tobj, &pyumbra_tf_type))
        return PyErr_Format(PyExc_TypeError, "tf must be a TransferFunction, a name or None");
    Py_ssize_t n = PyList_GET_SIZE(list);
    if (n > 256) return PyErr_Format(PyExc_ValueError, "too many render options");
    char *argv[258];
    argv[0] = "render";
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *o = PyList_GET_ITEM(list, i);
        if (!PyUnicode_Check(o)) return PyErr_Format(PyExc_TypeError, "render options must be strings");
        if (!(argv[i + 1] = (char *)PyUnicode_AsUTF8(o))) return NULL;
    }
    um_cli c;
    um_cli_init(&c);
    char msg[1024];
    um_cli_capture(msg, sizeof msg);
    int bad = um_cli_parse(&c, (int)n + 1, argv, 1);
    um_cli_capture(NULL, 0);
    if (bad) { um_cli_free(&c); PyErr_SetString(pyumbra_error, msg); return NULL; }
    PyObject *out = render_parsed(self, vobj, tobj, lobj, table_path, labels_only, chvol, chtf, nch, &rgba, &c);
    um_cli_free(&c);                  /* the 2D TF of tf2d= */
    return out;
}

/* renderer_render once the options are parsed into c. */
static PyObject *render_parsed(pyumbra_renderer *self, PyObject *vobj, PyObject *tobj, PyObject *lobj,
                               const char *table_path, int labels_only, const umbra_volume *const *chvol,
                               const umbra_tf *const *chtf, Py_ssize_t nch, const rgba_arg *rgba, um_cli *cp)
{
    um_cli c = *cp;
    if (c.positional_count) return PyErr_Format(pyumbra_error, "unexpected render argument '%s'", c.positional[0]);
    if (c.rgba) return PyErr_Format(pyumbra_error, "rgba: give render a colour volume (umbra.load_rgba(path))");
    for (int k = 0; k < 3; k++) c.ro.color[k] = rgba->vol[k];
    if (c.nchannels) return PyErr_Format(pyumbra_error, "channel: give channels=[(Volume, tf), ...] to render");
    if (nch) {
        c.ro.nchannels = (int)nch + 1;
        for (int k = 1; k <= nch; k++) {
            c.ro.channel[k] = chvol[k];
            c.ro.channel_tf[k] = chtf[k];
        }
    }
    if (self->busy)
        return PyErr_Format(pyumbra_error, "this Renderer is rendering in another thread: use one Renderer per thread");

    const umbra_volume *vol = ((pyumbra_volume *)vobj)->vol;
    /* The label map (a Volume) and its table (a file; without one the
     * palette), as --labels and --label-table give them. */
    const umbra_labels *table = NULL;
    if (lobj != Py_None) {
        if (table_path && !(table = renderer_table(self, table_path))) return pyumbra_raise();
        c.ro.labels = ((pyumbra_volume *)lobj)->vol;
        c.ro.label_table = table;
        c.ro.labels_only = labels_only;
    } else if (table_path) {
        return PyErr_Format(pyumbra_error, "label_table colours a label map: give labels=Volume");
    }
    umbra_tf *own = NULL;
    const umbra_tf *tf = tobj != Py_None ? ((pyumbra_tf *)tobj)->tf : NULL;
    /* A colour volume with an alpha and no tf: the alpha is the opacity
     * (as umbra render --rgba draws it). */
    if (!tf && rgba->vol[0] && rgba->count == 4 && !c.tf) {
        if (!(tf = own = um_cli_rgba_alpha_tf())) return pyumbra_raise();
    }
    if (!tf && !(tf = own = umbra_tf_from_arg(c.tf ? c.tf : "gray", vol))) return pyumbra_raise();
    pyumbra_image *im = PyObject_New(pyumbra_image, &pyumbra_image_type);
    if (!im) { umbra_tf_free(own); return NULL; }
    if (!(im->img = umbra_image_new(c.ro.width, c.ro.height))) {
        Py_DECREF(im);
        umbra_tf_free(own);
        return pyumbra_raise();
    }
    memcpy(im->background, c.background, sizeof im->background);
    im->alpha = c.alpha;

    umbra_stats st;
    int rc;
    self->busy = 1;
    /* The volume, TF and image stay alive: this call holds references to
     * their Python objects until it returns. */
    Py_BEGIN_ALLOW_THREADS
    rc = umbra_renderer_set_debug(self->r, &c.debug);
    if (!rc) rc = umbra_render(self->r, vol, tf, &c.ro, im->img, &st);
    Py_END_ALLOW_THREADS
    self->busy = 0;
    umbra_tf_free(own);
    if (rc) { Py_DECREF(im); return pyumbra_raise(); }
    PyObject *sd = stats_dict(&st);
    if (!sd) { Py_DECREF(im); return NULL; }
    PyObject *out = Py_BuildValue("(NN)", (PyObject *)im, sd);
    return out;
}

static PyObject *renderer_busy(pyumbra_renderer *self, void *unused)
{
    (void)unused;
    return PyBool_FromLong(self->busy);
}

static PyGetSetDef renderer_getset[] = {
    {"busy", (getter)renderer_busy, NULL, "True while a render runs", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef renderer_methods[] = {
    {"render", (PyCFunction)renderer_render, METH_VARARGS, "render(volume, tf, argv[, labels, label_table, labels_only]) -> (image, stats)"},
    {NULL, NULL, 0, NULL},
};

PyTypeObject pyumbra_renderer_type = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "umbra._umbra.Renderer",
    .tp_basicsize = sizeof(pyumbra_renderer),
    .tp_dealloc = (destructor)renderer_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "an umbra renderer (use umbra.Renderer)",
    .tp_new = renderer_new,
    .tp_methods = renderer_methods,
    .tp_getset = renderer_getset,
};
