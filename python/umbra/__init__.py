"""umbra: a volume renderer with volumetric shadows, for numpy users.

    import umbra
    vol = umbra.load("head.nrrd")                 # every format umbra reads
    img = umbra.render(vol, tf="ct-bone", shadows="halfangle", view=(30, 20))
    img.save("head.png")                          # or show it: a Jupyter cell displays img

    vol = umbra.Volume(array, spacing=(0.5, 0.5, 1.0))   # a numpy array, not copied

Arrays: umbra's x is the fastest-varying axis in memory. A C-ordered array
is indexed [z, y, x] (as tifffile, SimpleITK's GetArrayFromImage and
umbra.load's .array give them); a Fortran-ordered one [x, y, z] (as
nibabel's). Spacing, origin and dims are always (x, y, z).

Render options are the command line's (umbra --help), named with
underscores: light_elevation=30, two_sided=True, jitter=False,
size=(800, 600), view=(30, 20) or view="anterior". Every failure raises
umbra.Error with umbra's message.
"""

import os
import tempfile

import numpy as np

# umbra decodes DICOM in a child process, the reader program installed
# beside this file (unless the caller's environment names another).
_reader = os.path.join(os.path.dirname(os.path.abspath(__file__)), "umbra_dicom_reader")
if os.access(_reader, os.X_OK):
    os.environ.setdefault("UMBRA_DICOM_READER", _reader)

from . import _umbra  # noqa: E402

Error = _umbra.Error
__version__ = _umbra.version()

__all__ = ["Error", "Volume", "ColorVolume", "TransferFunction", "Image", "Renderer", "load", "load_rgba", "render",
           "presets"]


def _format_value(name, value):
    if isinstance(value, bool):
        return "on" if value else "off"
    if name == "size" and isinstance(value, (tuple, list)):
        return "%dx%d" % (int(value[0]), int(value[1]))
    if isinstance(value, (tuple, list, np.ndarray)):
        return ",".join(_format_value(name, v) for v in value)
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)


def _argv(options):
    """Keyword options as command-line words: light_elevation=30 -> --light-elevation 30."""
    argv = []
    for name, value in options.items():
        if value is None:
            continue
        opt = "--" + name.replace("_", "-")
        if _umbra.option_is_flag(opt):
            if not isinstance(value, bool):
                raise TypeError("%s is a flag: give True or False" % name)
            if value:
                argv.append(opt)
            continue
        if name == "clip" and len(value) and isinstance(value[0], (tuple, list, np.ndarray)):
            # repeatable: clip=[(1, 0, 0, 5), (0, 1, 0, 3)] -> --clip 1,0,0,5 --clip 0,1,0,3
            for plane in value:
                argv += [opt, _format_value(name, plane)]
            continue
        argv += [opt, _format_value(name, value)]
    return argv


_TYPES = [np.dtype(t) for t in (np.uint8, np.int8, np.uint16, np.int16, np.uint32, np.int32,
                                  np.float32, np.float64)]


class Volume:
    """A 3D scalar field in its native type, with its place in the world.

    Volume(array, spacing=(1, 1, 1), origin=(0, 0, 0), direction=None)
    wraps a C- or Fortran-contiguous numpy array of uint8, int8, uint16,
    int16, uint32, int32, float32 or float64 without copying it; the array
    stays alive as long as the volume. After changing its values in place,
    call modified(). direction is the 3x3 index-to-world matrix of unit
    columns (default identity).
    """

    def __init__(self, array, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0), direction=None):
        a = np.asarray(array)
        if a.ndim != 3:
            raise ValueError("a volume is a 3-dimensional array, not %d-dimensional" % a.ndim)
        if a.dtype.newbyteorder("=") not in _TYPES or not a.dtype.isnative:
            raise TypeError("umbra volumes hold %s values in native byte order, not %s (convert with astype)"
                            % (", ".join(t.name for t in _TYPES), a.dtype.str if not a.dtype.isnative else a.dtype))
        if a.flags.c_contiguous:
            order = "C"
        elif a.flags.f_contiguous:
            order = "F"
        else:
            raise ValueError("the array is not contiguous (a slice with steps, or transposed twice): "
                             "np.ascontiguousarray(array) makes a copy umbra can read")
        d = np.eye(3) if direction is None else np.asarray(direction, dtype=float).reshape(3, 3)
        self._handle = _umbra.wrap(a, order, tuple(float(s) for s in spacing),
                                   tuple(float(o) for o in origin), tuple(d.ravel().tolist()))
        self._array = a

    @classmethod
    def _from_handle(cls, handle):
        v = cls.__new__(cls)
        v._handle = handle
        v._array = np.asarray(handle)      # a view: keeps the handle alive
        return v

    @property
    def array(self):
        """The voxels, not a copy: [z, y, x] for C order (and every loaded volume)."""
        return self._array

    @property
    def dims(self):
        return self._handle.dims

    @property
    def dtype(self):
        return self._array.dtype

    @property
    def spacing(self):
        return self._handle.spacing

    @property
    def origin(self):
        return self._handle.origin

    @property
    def direction(self):
        return np.array(self._handle.direction)

    @property
    def index_to_world(self):
        """4x4: world = M @ (i, j, k, 1)."""
        m = np.eye(4)
        m[:3, :3] = self.direction * np.array(self.spacing)
        m[:3, 3] = self.origin
        return m

    @property
    def space(self):
        """The patient space the world is in: "LPS" for files that name an
        anatomical space (converted at load), else None."""
        return self._handle.space

    @property
    def file_space(self):
        """The file's own name for its space (e.g. "RAS (NIfTI sform/qform)"), or None."""
        return self._handle.file_space

    @property
    def range(self):
        s = self._handle.stats
        return (s["min"], s["max"]) if s else None

    @property
    def stats(self):
        return self._handle.stats

    def modified(self):
        """The voxels changed in place: caches and statistics are rebuilt."""
        self._handle.modified()

    def sample(self, x, y, z):
        """The trilinear value at index coordinates, or None outside."""
        return self._handle.sample(x, y, z)

    def __repr__(self):
        return "umbra.Volume(dims=%s, type=%s, spacing=%s)" % (self.dims, self._handle.type, self.spacing)


def load(path, **options):
    """Load a volume in any format umbra reads.

    Options are the command line's input options: raw=(nx, ny, nz, "uint16"),
    spacing=(sx, sy, sz), origin=(x, y, z), array="name", quiet=True.
    """
    if "raw" in options and isinstance(options["raw"], (tuple, list)):
        options["raw"] = ",".join(str(v) for v in options["raw"])
    return Volume._from_handle(_umbra.load(os.fspath(path), _argv(options)))


class ColorVolume:
    """An RGB or RGBA volume drawn in its own colours (as umbra render
    --rgba draws it): umbra.load_rgba(path), or ColorVolume(red, green,
    blue, opacity) from Volumes on one grid.

    red, green, blue: the colour Volumes (uint8 as sRGB 0..255, float as
    linear 0..1). opacity: the Volume whose opacity the TF draws: with 4
    components the alpha in [0, 1] (drawn through a linear TF when render
    gets no tf), with 3 the colours' luminance (through tf's opacity,
    default "gray"). components: 3 or 4.
    """

    def __init__(self, red, green, blue, opacity, components=3):
        for v in (red, green, blue, opacity):
            if not isinstance(v, Volume):
                raise TypeError("a ColorVolume is made of umbra.Volume objects")
        if components not in (3, 4):
            raise ValueError("a colour volume has 3 (RGB) or 4 (RGBA) components, not %r" % (components,))
        self.red, self.green, self.blue, self.opacity = red, green, blue, opacity
        self.components = components

    @property
    def dims(self):
        return self.opacity.dims

    def __repr__(self):
        return "umbra.ColorVolume(dims=%s, components=%d, type=%s)" % (self.dims, self.components,
                                                                       self.red._handle.type)


def load_rgba(path, **options):
    """A 3- or 4-component file (RGB or RGBA) as a ColorVolume, as
    umbra render --rgba loads it; options as load's."""
    if "raw" in options and isinstance(options["raw"], (tuple, list)):
        options["raw"] = ",".join(str(v) for v in options["raw"])
    opacity, r, g, b, count = _umbra.load_rgba(os.fspath(path), _argv(options))
    return ColorVolume(Volume._from_handle(r), Volume._from_handle(g), Volume._from_handle(b),
                       Volume._from_handle(opacity), count)


class TransferFunction:
    """Colour and opacity as functions of the data value.

    TransferFunction(points=[(value, r, g, b, a), ...]) (linear between
    points), or colors=[(value, r, g, b)] with opacities=[(value, a)] or
    [(value, a, midpoint, sharpness)] (ParaView's). TransferFunction.preset
    and .load give the presets and ParaView/Slicer files.
    gradient_opacity=[(g, a), ...]: the opacity multiplier a in [0, 1] at
    gradient magnitude g (data units per world unit), linear between.
    """

    def __init__(self, points=None, colors=None, opacities=None, gradient_opacity=None, _handle=None):
        if _handle is not None:
            self._handle = _handle
            return
        if points is not None:
            pts = [tuple(float(v) for v in p) for p in points]
            if any(len(p) != 5 for p in pts):
                raise ValueError("points are (value, r, g, b, a)")
            colors = [p[:4] for p in pts]
            opacities = [(p[0], p[4]) for p in pts]
        colors = [tuple(float(v) for v in c) for c in (colors or [])]
        ops = []
        for o in opacities or []:
            o = tuple(float(v) for v in o)
            ops.append(o + (0.5, 0.0) if len(o) == 2 else o)
        self._handle = _umbra.tf_points(colors, ops)
        if gradient_opacity is not None:
            self.gradient_opacity = gradient_opacity

    @classmethod
    def preset(cls, name, volume=None):
        """A preset by name (umbra.presets()); data-relative ones ("gray") need the volume."""
        return cls(_handle=_umbra.tf_named(name, volume._handle if volume is not None else None))

    @classmethod
    def load(cls, path):
        """A ParaView colour-map JSON, 3D Slicer .vp or presets.xml(#NAME) file."""
        return cls(_handle=_umbra.tf_named(os.fspath(path), None))

    @property
    def name(self):
        return self._handle.name

    @property
    def colors(self):
        return self._handle.colors

    @property
    def opacities(self):
        return self._handle.opacities

    @property
    def gradient_opacity(self):
        """[(gradient magnitude, opacity multiplier)]; [] when there is none."""
        return self._handle.gradient_opacity

    @gradient_opacity.setter
    def gradient_opacity(self, points):
        self._handle.set_gradient_opacity([tuple(float(v) for v in p) for p in (points or [])])

    def __call__(self, value):
        """(r, g, b, opacity) at a data value."""
        return self._handle.eval(float(value))

    def check(self, volume):
        """A warning when this TF cannot show the volume (HU preset on non-HU data, ...), else None."""
        return self._handle.check(volume._handle)


class Image:
    """A rendered frame. array: (height, width, 4) float32, linear,
    premultiplied RGBA, top row first (not a copy)."""

    def __init__(self, handle, stats):
        self._handle = handle
        self.array = np.asarray(handle)
        self.stats = stats

    @property
    def width(self):
        return self.array.shape[1]

    @property
    def height(self):
        return self.array.shape[0]

    def to_uint8(self, alpha=None):
        """8-bit sRGB as the PNG writer makes it: (h, w, 3) over the
        background, or (h, w, 4) straight alpha."""
        alpha = self._handle.alpha if alpha is None else alpha
        b = self._handle.to_bytes(bool(alpha))
        return np.frombuffer(b, dtype=np.uint8).reshape(self.height, self.width, 4 if alpha else 3)

    def save(self, path):
        """Write .png (8-bit sRGB) or .pfm (linear float), whole or not at all."""
        self._handle.save(os.fspath(path))

    def _repr_png_(self):
        with tempfile.TemporaryDirectory(prefix="umbra-") as d:
            p = os.path.join(d, "image.png")
            self._handle.save(p)
            with open(p, "rb") as f:
                return f.read()

    def __repr__(self):
        return "umbra.Image(%dx%d)" % (self.width, self.height)


def _tf_arg(tf, volume):
    if tf is None or isinstance(tf, TransferFunction):
        return tf
    return TransferFunction(_handle=_umbra.tf_named(os.fspath(tf), volume._handle))


class Renderer:
    """Renders frames, keeping its caches (empty-space cells, the light
    grid) between them: orbiting a camera reuses them. Rendering releases
    the GIL; one render at a time per Renderer (use one per thread)."""

    def __init__(self):
        self._handle = _umbra.Renderer()

    def render(self, volume, tf=None, labels=None, label_table=None, channels=None, rgba=None, **options):
        """An Image of volume through tf (a TransferFunction, a preset name
        or a file; default "gray"), with the command line's render options.
        labels: a Volume of integer labels on volume's grid, overlaid (as
        --labels); label_table: a label table file (as --label-table;
        default the fixed palette; the Renderer keeps it while the file
        stays the same); tf="labels": volume itself is the label
        map, drawn alone (as --tf labels). channels: up to 3 more
        (Volume, tf) pairs on volume's grid, each drawn through its own tf
        beside volume through tf, in one pass (as --channel: independent
        media whose extinctions add and colours mix by extinction).
        volume may be a ColorVolume (umbra.load_rgba), drawn in its own
        colours as --rgba draws it; rgba=True with a file name loads it so;
        rgba=(red, green, blue) Volumes colour volume, whose opacity tf
        draws."""
        colour, count = None, 0
        if rgba is True and isinstance(volume, (str, os.PathLike)):
            volume = load_rgba(volume)
        if isinstance(volume, ColorVolume):
            if rgba not in (None, True):
                raise Error("rgba: the ColorVolume holds the colours already")
            colour, count, volume = (volume.red, volume.green, volume.blue), volume.components, volume.opacity
        elif rgba is True:
            raise Error("rgba=True draws a colour volume: give umbra.load_rgba(path) or the file's name")
        elif rgba is not None and rgba is not False:
            if not (isinstance(rgba, (tuple, list)) and len(rgba) == 3 and all(isinstance(v, Volume) for v in rgba)):
                raise TypeError("rgba must be True or three Volumes (red, green, blue)")
            colour, count = tuple(rgba), 3
        if not isinstance(volume, Volume):
            raise TypeError("render takes an umbra.Volume (umbra.load or umbra.Volume(array)) or a ColorVolume")
        if colour is not None and (labels is not None or (isinstance(tf, str) and tf == "labels")):
            raise Error("rgba draws colours, not a label map: drop labels or tf='labels'")
        if labels is not None and not isinstance(labels, Volume):
            raise TypeError("labels must be an umbra.Volume")
        only = isinstance(tf, str) and tf == "labels"
        if only:
            if labels is not None:
                raise Error("tf='labels' draws the volume as the label map and labels= overlays another: give one")
            labels, tf = volume, None
        t = _tf_arg(tf, volume)
        table = os.fspath(label_table) if label_table is not None else None
        extra = None
        if channels is not None:
            extra = []
            for pair in channels:
                if not (isinstance(pair, (tuple, list)) and len(pair) == 2 and isinstance(pair[0], Volume)):
                    raise TypeError("channels must be a list of (Volume, tf) pairs")
                ct = _tf_arg(pair[1] if pair[1] is not None else "gray", pair[0])
                extra.append((pair[0]._handle, ct._handle))
        handle, stats = self._handle.render(volume._handle, t._handle if t else None, _argv(options),
                                            labels._handle if labels is not None else None, table, only, extra,
                                            tuple(v._handle for v in colour) if colour else None, count)
        return Image(handle, stats)


def render(volume, tf=None, labels=None, label_table=None, channels=None, rgba=None, **options):
    """One frame with a new Renderer: see Renderer.render."""
    return Renderer().render(volume, tf, labels=labels, label_table=label_table, channels=channels, rgba=rgba,
                             **options)


def presets():
    """[(name, description)] of the transfer-function presets."""
    return _umbra.presets()
