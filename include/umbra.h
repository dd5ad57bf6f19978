/*
 * umbra.h -- the whole public API of libumbra, a volume renderer with
 * volumetric shadows.
 *
 * The optical model, the conventions and the command-line contract are in
 * DESIGN.md (kept beside the project as ../shared/DESIGN.md). In short:
 *
 *   - a volume is a 3D grid of scalars, x fastest, kept in its native type;
 *     voxel (i,j,k) sits at world position origin + D (i*sx, j*sy, k*sz),
 *     D the axes' directions (patient data in LPS, see umbra_space);
 *   - it is sampled with exact trilinear interpolation; outside [0,n-1] on
 *     any axis there is nothing;
 *   - a transfer function maps a value to colour and to the opacity of a
 *     segment of reference length d_ref; samples at spacing d use
 *     a = 1 - (1 - a_ref)^(d / d_ref);
 *   - samples are shaded by one directional light, whose light may be
 *     attenuated on its way in (shadows), and composited front to back.
 *
 * Errors: every function that can fail returns NULL or non-zero, leaves its
 * outputs untouched, and records one sentence that umbra_error() returns
 * (per thread). The function that detects the problem writes the message;
 * callers only pass the failure on.
 *
 * Sizes: every voxel count and byte size is int64_t or size_t.
 *
 * Ownership: an object a function returns (volume, TF, image, renderer)
 * belongs to the caller, who frees it with its _free function (each
 * accepts NULL). umbra_volume_free frees vol->data too when the volume
 * owns it (umbra_volume_new, _load, umbra_demo_cloud: malloc'ed memory);
 * a volume made by umbra_volume_wrap borrows the caller's memory and
 * frees it only through the caller's release function. Functions never keep a pointer to
 * their arguments past their return: umbra_render reads the volume, TF and
 * options only while it runs (the renderer's caches are copies, matched
 * again by the keys below), and umbra_tf_new copies its points. Strings
 * the library returns (names, umbra_error, umbra_version) are its own and
 * stay valid: the names forever, umbra_error's until the thread's next
 * failure.
 *
 * Threads: the library keeps no global state that changes, except the
 * per-thread error message, a lock serialising the Teem (NRRD) calls and
 * the atomic counter of volume generations (see Caches),
 * so any function may be called from any thread, and two threads may call
 * umbra at once with these rules:
 *   - an object being changed (a volume by umbra_volume_set, _stats or
 *     _modified, or by the caller writing its voxels; a renderer by
 *     umbra_render or _set_debug, an image by umbra_render) is used by
 *     that one thread until the change is done;
 *   - a renderer is not thread-safe: one umbra_render at a time per
 *     renderer. Distinct renderers may render at once, each into its own
 *     image, from the same volumes and TFs: rendering only reads those;
 *   - objects only read (volumes, TFs, options, images being written to a
 *     file) may be read by any number of threads at once.
 * umbra_render itself runs opt->threads worker threads (its renderer's
 * pool) and joins them before it returns; the progress callback is called
 * from the thread that called umbra_render.
 *
 * Caches: a renderer keeps, between frames, the empty-space cells of the
 * last volume (keyed on vol->data, vol->generation, the type and dims) and
 * lightvolume's light grid (keyed on vol->data, vol->generation, dims,
 * spacing, the grid size, the light direction, the step and the TF as
 * classified for the frame). Neither key reads the voxel values: after
 * changing voxels in place, call umbra_volume_modified, which gives the
 * volume a new generation (and new statistics), so every cache built from
 * the old values is rebuilt on the next render. Generations come from one
 * counter for the whole process, so a volume freed and another made at
 * the same address never match either. Statistics live in the volume (have_stats)
 * and are recomputed by umbra_volume_stats and umbra_volume_modified.
 */
#ifndef UMBRA_H
#define UMBRA_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ----------------------------------------------------------------- version */

/* The version of this header; umbra_version() and umbra_version_number()
 * give the library's, which differ when a program runs against another
 * build than it was compiled with. The major number changes when a
 * program compiled against an older header may break (the SONAME is
 * libumbra.so.MAJOR). CMakeLists.txt checks these against project(). */
#define UMBRA_VERSION_MAJOR 0
#define UMBRA_VERSION_MINOR 1
#define UMBRA_VERSION_PATCH 0
#define UMBRA_VERSION "0.1.0"
/* MAJOR * 10000 + MINOR * 100 + PATCH, for #if. */
#define UMBRA_VERSION_NUMBER \
    (UMBRA_VERSION_MAJOR * 10000 + UMBRA_VERSION_MINOR * 100 + UMBRA_VERSION_PATCH)

/* Every public function is marked UMBRA_API: libumbra.so is compiled with
 * hidden visibility and exports only these. */
#if defined(__GNUC__) && __GNUC__ >= 4
#define UMBRA_API __attribute__((visibility("default")))
#else
#define UMBRA_API
#endif

/* The library's version, "MAJOR.MINOR.PATCH". */
UMBRA_API const char *umbra_version(void);
/* The library's UMBRA_VERSION_NUMBER. */
UMBRA_API int umbra_version_number(void);

/* ------------------------------------------------------------------ errors */

/* The message of the last failure in the calling thread ("" if none). */
UMBRA_API const char *umbra_error(void);

/* Record a failure message (printf-style); returns -1 for convenience.
 * Meant for the library's own modules and for readers added from outside. */
UMBRA_API int umbra_error_set(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* ----------------------------------------------------------------- volumes */

typedef enum {
    UMBRA_UINT8, UMBRA_INT8, UMBRA_UINT16, UMBRA_INT16,
    UMBRA_UINT32, UMBRA_INT32, UMBRA_FLOAT32, UMBRA_FLOAT64,
    UMBRA_TYPE_COUNT
} umbra_type;

/* Bytes per value of a type (0 for an invalid type). */
UMBRA_API size_t umbra_type_size(umbra_type type);
/* "uint8", "int16", "float32", ... */
UMBRA_API const char *umbra_type_name(umbra_type type);
/* Parse a type name (also accepts uchar, short, float, double, ...).
 * Returns 0 and sets *type, or -1. */
UMBRA_API int umbra_type_parse(const char *name, umbra_type *type);

/* The world a volume's matrix is in (DESIGN 6). Patient data is kept in
 * one convention, LPS (DICOM's and ITK's: +x towards the patient's left,
 * +y posterior, +z superior): a file in another anatomical space (NIfTI's
 * RAS, NRRD's right-anterior-superior, left-anterior-superior) has its
 * matrix and origin converted when it is loaded. NONE: the file names no
 * anatomical space (raw, TIFF, VTK, VTI, Voreen, a NRRD without "space:"
 * or in scanner-xyz or 3D-right-handed, a MetaImage without
 * AnatomicalOrientation); its matrix is the world as it stands. */
typedef enum { UMBRA_SPACE_NONE, UMBRA_SPACE_LPS } umbra_space;
/* "none", "LPS". */
UMBRA_API const char *umbra_space_name(umbra_space s);

typedef struct umbra_volume {
    umbra_type type;
    int64_t dims[3];        /* nx, ny, nz, each >= 1 */
    double spacing[3];      /* world units between voxel centres, > 0 */
    double origin[3];       /* world position of voxel (0,0,0) */
    /* Index-to-world axis directions (unit columns); identity when the
     * file states none. Voxel (i,j,k) lies at world position
     * origin + directions * (i*sx, j*sy, k*sz), which is where the
     * renderer draws it (umbra_render_options.index_space: at
     * origin + (i*sx, j*sy, k*sz)). The columns should be orthonormal; the
     * renderer takes the nearest orthonormal matrix of sheared ones. */
    double directions[3][3];
    /* The world of origin and directions: LPS (converted at loading from
     * the file's space) or NONE. file_space is the file's own name for its
     * space ("right-anterior-superior", "RAS (NIfTI sform)", ...; "" when
     * it names none), which umbra info reports. */
    umbra_space space;
    char file_space[48];
    void *data;             /* nx*ny*nz values, x fastest, native type */

    /* Statistics, filled by umbra_volume_stats(). */
    int have_stats;
    double min, max, mean;
    double p01, p99;        /* 1st and 99th percentile */
    /* The foreground: the voxels above the background, the large histogram
     * peak at the range's low end (air, an angiogram's zeros, an MRI's dark
     * noise; docs/NOTES.md). background is the highest value counted as
     * background (below min when there is none); fg_lo, fg_hi the 1st and
     * 99th percentile of the voxels above it (the default "gray" ramp). */
    double background, fg_lo, fg_hi;

    /* Set by the library; read them, do not write them. */
    uint64_t generation;    /* the caches' key with data: new per volume and
                               per umbra_volume_modified (0: never keyed) */
    int borrowed;           /* 1: data is the caller's (umbra_volume_wrap) */
    void (*release)(void *user, void *data);   /* borrowed: called by _free */
    void *release_user;
} umbra_volume;

/* The memory order umbra_volume_wrap accepts. */
enum {
    /* x fastest, then y, then z, no gaps: voxel (i,j,k) is value
     * i + nx*(j + ny*k). That is Fortran order of an (nx,ny,nz) array and
     * numpy's C order of a (nz,ny,nx) array. */
    UMBRA_ORDER_X_FASTEST = 0,
    /* z fastest (C order of an (nx,ny,nz) array): refused, see _wrap. */
    UMBRA_ORDER_Z_FASTEST = 1
};

/* A zero-filled volume of the given type and dims, spacing 1, origin 0.
 * Fails (NULL) when a dim is < 1, the byte count overflows, or it would
 * not fit in memory. */
UMBRA_API umbra_volume *umbra_volume_new(umbra_type type, const int64_t dims[3]);
UMBRA_API void umbra_volume_free(umbra_volume *vol);

/* A volume over the caller's voxels, without a copy: nx*ny*nz values of
 * type at data, in memory order 'order'. umbra reads voxels in place and
 * its samplers assume x fastest and contiguous, so the only order
 * accepted is UMBRA_ORDER_X_FASTEST; any other is refused with a message
 * (transpose into a new array first; strides are not taken: a
 * non-contiguous view has to be copied by the caller anyway). spacing,
 * origin and directions (index-to-world unit columns, as umbra_volume
 * keeps them) may each be NULL for 1, 0 and the identity. The statistics
 * are computed here, as umbra_volume_load does (one pass over the data).
 * The caller keeps ownership of data and keeps it alive and unmoved until
 * umbra_volume_free; umbra_volume_free calls release(user, data) if
 * release is not NULL, else leaves data alone. On failure (NULL, with a
 * message) release is not called: data is still the caller's alone.
 * After editing the voxels in place, call umbra_volume_modified. */
UMBRA_API umbra_volume *umbra_volume_wrap(void *data, umbra_type type, const int64_t dims[3], int order,
                                          const double spacing[3], const double origin[3],
                                          const double directions[3][3],
                                          void (*release)(void *user, void *data), void *user);

/* Tell umbra that vol's voxels changed in place (through vol->data or
 * umbra_volume_set): the volume gets a new generation, so every
 * renderer's caches built from the old values (empty-space cells, light
 * grid) are rebuilt on its next render, and the statistics are recomputed
 * now when the volume had them. Returns 0, or -1 with a message when the
 * statistics could not be computed (out of memory; have_stats is then 0;
 * the generation is new either way). */
UMBRA_API int umbra_volume_modified(umbra_volume *vol);

/* nx*ny*nz. */
UMBRA_API int64_t umbra_volume_count(const umbra_volume *vol);
/* Bytes of voxel data. */
UMBRA_API size_t umbra_volume_bytes(const umbra_volume *vol);
/* The value of voxel (i,j,k), converted to double; indices must be inside. */
UMBRA_API double umbra_volume_get(const umbra_volume *vol, int64_t i, int64_t j, int64_t k);
/* Set voxel (i,j,k) (value converted to the volume's type, rounded and
 * clamped for integer types). */
UMBRA_API void umbra_volume_set(umbra_volume *vol, int64_t i, int64_t j, int64_t k, double value);

/* Trilinearly interpolated value at index coordinates (x,y,z) (DESIGN 1).
 * Returns 1 and sets *value when the point is inside [0,n-1]^3, else 0. */
UMBRA_API int umbra_volume_sample(const umbra_volume *vol, double x, double y, double z,
                        double *value);
/* Gradient of the interpolated field at index coordinates, in data units per
 * world unit: central differences one voxel each way, positions clamped to
 * the volume (one-sided at the borders). */
UMBRA_API void umbra_volume_gradient(const umbra_volume *vol, double x, double y, double z,
                           double grad[3]);

/* Compute min, max, mean, the 1st/99th percentiles and the foreground's
 * (one pass plus a histogram). Returns 0, or -1 on failure. */
UMBRA_API int umbra_volume_stats(umbra_volume *vol);

/* Whether vol->directions' columns are orthonormal within 1e-6 (1), else
 * 0: sheared, which the renderer replaces by the nearest orthonormal
 * matrix (its polar factor), drawing the volume unsheared. */
UMBRA_API int umbra_volume_orthonormal(const umbra_volume *vol);

/* ------------------------------------------------------------------ loading */

typedef struct {
    /* Headerless raw input: set raw to 1 and give dims and type. */
    int raw;
    int64_t raw_dims[3];
    umbra_type raw_type;
    int raw_big_endian;
    /* Override (or, for raw, give) spacing and origin. */
    int have_spacing;
    double spacing[3];
    int have_origin;
    double origin[3];
    /* For formats with several arrays (VTK): which one; NULL = the active
     * scalars or the first. */
    const char *array;
    /* Print warnings (e.g. a header that disagrees with its file) to stderr. */
    int quiet;
    /* Threads the statistics may use (0 = one per core, as umbra_volume_stats). */
    int threads;
    /* Multi-component data (VTK VECTORS and multi-component arrays, a
     * VTI's NumberOfComponents, a NRRD's vector or colour axis first or
     * last, NIfTI's 5th dimension and RGB24/RGBA32, TIFF's samples per
     * pixel, MetaImage's ElementNumberOfChannels): without have_component
     * it is refused with a message; with it, component k (0-based, in the
     * data's type; a NIfTI with scl_slope: float32) or, for
     * UMBRA_COMPONENT_MAGNITUDE, the Euclidean magnitude of each tuple
     * (float32) becomes the volume. With have_component and no array
     * named, a VTK or VTI file's first multi-component point array is
     * read (a VTI's active Scalars first, if they have components). */
    int have_component;
    int component;
} umbra_load_options;

enum { UMBRA_COMPONENT_MAGNITUDE = -1 };

/* Options with nothing set. */
UMBRA_API void umbra_load_options_default(umbra_load_options *opt);

/* Load a volume, choosing the reader by options and file name:
 *   raw (opt->raw); .nrrd/.nhdr (Teem); .mhd/.mha (MetaImage);
 *   .nii, .nii.gz, .hdr/.img (NIfTI-1/-2, niftilib; either byte order);
 *   .vti (VTK XML ImageData: ascii, base64, appended raw/base64, zlib);
 *   .vtk (VTK legacy STRUCTURED_POINTS, ASCII or BINARY);
 *   .tif/.tiff, or a folder of TIFFs (a stack, natural name order);
 *   .vvd (Voreen) and .dat (Voreen/Inviwo text header) with a raw file;
 *   DICOM: a folder, or any one file of a series (.dcm, or any file with
 *   the DICM magic), through GDCM.
 * opt->array picks the array of a .vti/.vtk by name (default: the active
 * scalars, else the first).
 * Values: NIfTI scl_slope/scl_inter are applied; when slope is 0 ("not
 * set") or slope 1 and inter 0, the type stays native, otherwise the
 * volume becomes float32 (slope*v + inter). DICOM RescaleSlope/Intercept
 * are applied likewise (Hounsfield units for CT), giving int16 when all
 * slopes and intercepts are integers and the results fit, else float32.
 * Orientation: the directions are NRRD's space directions normalised
 * (spacing: their lengths), NIfTI's sform if sform_code > 0 else its qform
 * (spacing from pixdim), DICOM's ImageOrientationPatient row/column
 * cosines and their cross product (slices sorted along it; spacing from
 * PixelSpacing and the median slice step), VTK's Direction, MetaImage's
 * TransformMatrix. A file in an anatomical space (NRRD "space:" RAS, LAS,
 * LPS and their -time forms; NIfTI's sform/qform, RAS; DICOM, LPS; a
 * MetaImage with AnatomicalOrientation, LPS as ITK writes it) is
 * converted to LPS (RAS: the matrix's x and y rows and the origin's x and
 * y negated) and vol->space is LPS; other files keep their matrix, space
 * NONE (see umbra_space).
 * Statistics are computed. NULL on failure, with a message naming the file. */
UMBRA_API umbra_volume *umbra_volume_load(const char *path, const umbra_load_options *opt);
/* One box of a volume's voxels (distributed rendering: umbra-mpi, each
 * rank its brick; docs/NOTES.md "Distributed rendering"). Once the file's
 * dims are known, box(user, dims, lo, hi) sets the box, voxels lo .. hi
 * (inclusive, inside dims); the volume returned holds only those, with
 * the file's spacing, origin, directions and space unchanged (so voxel
 * (0,0,0) of it is the file's voxel lo: umbra_render_options.have_brick
 * takes it so, with brick_offset lo), and NO statistics (have_stats 0:
 * the caller sets them for the whole volume before rendering). whole_dims
 * receives the file's dims. Raw-encoded data -- headerless raw (--raw),
 * NRRD with raw encoding in one file (no byte or line skip), MetaImage
 * with one uncompressed data file, uncompressed NIfTI, Voreen .vvd, .dat
 * -- is read row by row, only the box's rows; compressed data -- gzip
 * NRRD in one file (no skips), MetaImage CompressedData in one file,
 * .nii.gz, VTI zlib blocks in one piece -- is inflated as a stream up to
 * the box's end, only the box's rows kept (*read_whole 0 for both; a
 * damaged stream after the box's end is not read, so not noticed); every
 * other format and encoding (bzip2, several data files, VTK, DICOM, TIFF,
 * multi-component data of any format) is loaded whole and the box cut out
 * (*read_whole 1; read_whole may be NULL). NULL on
 * failure, with a message naming the file. */
UMBRA_API umbra_volume *umbra_volume_load_box(const char *path, const umbra_load_options *opt,
                                              void (*box)(void *user, const int64_t dims[3], int64_t lo[3],
                                                          int64_t hi[3]),
                                              void *user, int64_t whole_dims[3], int *read_whole);

/* Write a volume as raw bytes in native (little-endian) order. */
UMBRA_API int umbra_volume_save_raw(const umbra_volume *vol, const char *path);

/* Write a volume as an attached NRRD (raw encoding, Teem): type, dims,
 * spacing, origin and directions ("space directions", "space origin") are
 * kept, with "space: left-posterior-superior" for a volume in LPS and
 * "space dimension: 3" for one without a space, so Teem, 3D Slicer, ITK
 * and ParaView place every voxel where umbra does. Written to a temporary
 * file and renamed. Returns 0, or -1 with a message. */
UMBRA_API int umbra_volume_save_nrrd(const umbra_volume *vol, const char *path);

/* The built-in procedural cloud: fractal noise in a soft-edged shape
 * (fixed seed, so always the same), float32 values in [0,1], n^3 voxels. */
UMBRA_API umbra_volume *umbra_demo_cloud(int n);

/* -------------------------------------------------------- transfer functions */

typedef struct { double x, r, g, b; } umbra_tf_color_point;
/* ParaView's opacity points: midpoint 0.5 and sharpness 0 mean linear. */
typedef struct { double x, a, midpoint, sharpness; } umbra_tf_opacity_point;
/* A gradient-opacity point: g a gradient magnitude (data units per world
 * unit), a the opacity multiplier in [0,1] there. */
typedef struct { double g, a; } umbra_tf_gradient_point;

typedef struct umbra_tf {
    char name[64];
    int ncolor;
    umbra_tf_color_point *color;     /* sorted by x */
    int nopacity;
    umbra_tf_opacity_point *opacity; /* sorted by x */
    /* 1 if the source has a gradient-opacity function umbra does not
     * apply (0 for 3D Slicer's files: their gradient opacity is applied). */
    int ignored_gradient;
    /* 1 for the presets in Hounsfield units (umbra's and 3D Slicer's ct-*). */
    int hounsfield;
    /* Gradient opacity: the sample's opacity multiplier, piecewise linear
     * in the gradient magnitude |grad| (data units per world unit), the end
     * points' beyond them; none (ngradient 0, the default) multiplies by 1.
     * The renderers scale the sample's extinction by it (sigma' = sigma m). */
    int ngradient;
    umbra_tf_gradient_point *gradient; /* sorted by g */
} umbra_tf;

/* A transfer function from colour and opacity points (copied, sorted). */
UMBRA_API umbra_tf *umbra_tf_new(const umbra_tf_color_point *color, int ncolor,
                       const umbra_tf_opacity_point *opacity, int nopacity);
/* Read a transfer-function file, by extension: .vp a 3D Slicer volume
 * property; .xml (or .mrml) the first <VolumeProperty> of a Slicer
 * presets.xml, or "presets.xml#CT-AAA" the one named CT-AAA; anything else
 * ParaView colour-map JSON (DESIGN 7). */
UMBRA_API umbra_tf *umbra_tf_load(const char *path);
/* Set tf's gradient opacity (points copied and sorted, multipliers clamped
 * to [0,1]); n 0 removes it. Returns 0, or -1 with the error set. */
UMBRA_API int umbra_tf_set_gradient_opacity(umbra_tf *tf, const umbra_tf_gradient_point *points, int n);
/* The gradient-opacity multiplier at gradient magnitude g (1 without). */
UMBRA_API double umbra_tf_gradient_eval(const umbra_tf *tf, double g);
/* Parse ParaView colour-map JSON from memory; 'what' names it in errors. */
UMBRA_API umbra_tf *umbra_tf_parse(const char *json, size_t len, const char *what);
/* Parse a 3D Slicer volume property from memory: the text of a .vp file
 * (nine lines; 7-9 are scalarOpacity, gradientOpacity, colorTransfer, each
 * "N v1 ... vN"), or XML whose first <VolumeProperty> element has those
 * attributes (one element or a whole presets.xml). Points are linear;
 * shading settings are ignored; a gradient opacity that is not 1 becomes
 * the TF's gradient opacity. 'what' names the text in errors. */
UMBRA_API umbra_tf *umbra_tf_parse_slicer(const char *text, size_t len, const char *what);
/* A named preset. Data-relative presets ("gray") need the volume's
 * statistics; the others are in the data's units (CT presets in Hounsfield
 * units). NULL if there is no such preset. */
UMBRA_API umbra_tf *umbra_tf_preset(const char *name, const umbra_volume *vol);
/* Name and one-line description of preset i; NULL past the end. */
UMBRA_API const char *umbra_tf_preset_name(int i);
UMBRA_API const char *umbra_tf_preset_description(int i);
/* A preset name, else a file. */
UMBRA_API umbra_tf *umbra_tf_from_arg(const char *preset_or_file, const umbra_volume *vol);
UMBRA_API void umbra_tf_free(umbra_tf *tf);
/* Whether tf can show vol's values; the library prints nothing, the caller
 * (the CLI, on stderr unless --quiet) shows the warning. Writes a sentence
 * (without "warning:" or a newline) into msg and returns 1 when
 *  - tf is in Hounsfield units (tf->hounsfield) and vol's range cannot be:
 *    it misses [-1024, 3071] entirely, or it has no value below 0 and none
 *    from 2000 up (a CT in HU has air near -1000; unsigned data of
 *    0..255 or 0..1 is not HU);
 *  - none of tf's opacity points lies within vol's range [min, max]: over
 *    the data the opacity is one ramp or a constant (a solid box or
 *    nothing).
 * Returns 0 (msg "") otherwise, and when vol has no statistics. */
UMBRA_API int umbra_tf_check(const umbra_tf *tf, const umbra_volume *vol, char *msg, size_t size);
/* Colour (linear RGB) and reference opacity at data value s (clamped to
 * the end points outside their range). */
UMBRA_API void umbra_tf_eval(const umbra_tf *tf, double s, double rgb[3], double *opacity);

/* ------------------------------------------------ 2D transfer functions */

/* A 2D transfer function over (value, gradient magnitude) after Kniss,
 * Kindlmann and Hansen (2002): a list of widgets, each a region of the
 * (value, |grad|) plane with a colour (linear RGB) and an opacity per
 * opacity unit, as a 1D TF point's. |grad| is in data units per world
 * unit, as gradient opacity's. Where widgets overlap their extinctions
 * add and their colours mix by extinction.
 *  - UMBRA_TF2D_RECT: value[0] <= v <= value[1] and gradient[0] <= |grad|
 *    <= gradient[1] (gradient[1] may be INFINITY). soft in [0, 0.5]: the
 *    fraction of each finite side over which the opacity falls linearly
 *    to 0 at the edge (0: a hard box); on an unbounded gradient side the
 *    lower edge falls over soft x gradient[0].
 *  - UMBRA_TF2D_TRIANGLE (Kniss's): apex at (value[0], 0), widening
 *    linearly to the full width `width` at |grad| = gradient[1] (its top),
 *    cut below gradient[0] (default 0); the opacity falls linearly from
 *    the centre line v = value[0] to 0 at its sides. value[1] unused.
 * Files (umbra_tf2d_load, docs/NOTES.md): JSON
 *   {"tf2d": [{"type": "rect", "value": [v0, v1], "gradient": [g0, g1 or "inf"],
 *              "color": [r, g, b], "opacity": a, "soft": s},
 *             {"type": "triangle", "value": v, "width": w, "gradient_max": g1,
 *              "gradient_min": g0, "color": [r, g, b], "opacity": a}]}
 * ("gradient" defaults to [0, "inf"], "soft" and "gradient_min" to 0). */
typedef enum { UMBRA_TF2D_RECT = 0, UMBRA_TF2D_TRIANGLE = 1 } umbra_tf2d_type;
typedef struct {
    umbra_tf2d_type type;
    double value[2];
    double gradient[2];
    double width;           /* triangle: full width at gradient[1] */
    double soft;            /* rect: edge fall-off fraction */
    double color[3];
    double opacity;         /* in [0,1], per opacity unit */
} umbra_tf2d_widget;
typedef struct umbra_tf2d {
    int n;
    umbra_tf2d_widget *w;
} umbra_tf2d;

/* A 2D TF of n widgets (copied, checked: finite numbers, opacity and
 * colour in [0,1], value[0] <= value[1], 0 <= gradient[0] <= gradient[1],
 * a triangle's width > 0 and gradient[1] > 0). NULL with the error set. */
UMBRA_API umbra_tf2d *umbra_tf2d_new(const umbra_tf2d_widget *w, int n);
/* Read the JSON above from a file; errors name the file and the widget. */
UMBRA_API umbra_tf2d *umbra_tf2d_load(const char *path);
/* The same from memory; 'what' names the text in errors. */
UMBRA_API umbra_tf2d *umbra_tf2d_parse(const char *json, size_t len, const char *what);
UMBRA_API void umbra_tf2d_free(umbra_tf2d *tf2d);
/* Colour and opacity (per opacity unit) at (value, gradient magnitude):
 * the widgets' opacities a_i combined as extinctions add,
 * 1 - prod(1 - a_i), the colour their mean weighted by -log(1 - a_i). */
UMBRA_API void umbra_tf2d_eval(const umbra_tf2d *tf2d, double value, double gradmag, double rgb[3], double *opacity);

/* ------------------------------------------------------------ label tables */

/* A segmentation's labels: the value in the volume, its colour and
 * opacity (each in [0,1]) and its name. */
typedef struct {
    int value;                      /* 0..65535 */
    float rgba[4];
    char name[64];
} umbra_label;

typedef struct umbra_labels {
    int count;
    umbra_label *label;             /* sorted by value, no value twice */
} umbra_labels;

/* A label table from a file: a 3D Slicer colour table (.ctbl, .txt:
 * "value name r g b a", 0..255), an ITK-SNAP label description ("value r
 * g b a vis mesh "name"", colours 0..255, a 0..1), JSON ({"1": [r, g, b,
 * a, "name"]}, each in [0,1]), a NIfTI segmentation (.nii, .nii.gz,
 * .hdr) with a Caret/Connectome Workbench XML <LabelTable> in a header
 * extension (<Label Key="1" Red=".." Green=".." Blue=".." Alpha="..">
 * name</Label>), or a 3D Slicer .seg.nrrd (its Segment<N>_LabelValue,
 * _Color, _Name fields). NULL with a message naming the file. */
UMBRA_API umbra_labels *umbra_labels_load(const char *path);
/* The same from text in memory (JSON, XML or the line formats, told
 * apart by their first character and quotes); 'what' names it. */
UMBRA_API umbra_labels *umbra_labels_parse(const char *text, size_t len, const char *what);
UMBRA_API void umbra_labels_free(umbra_labels *labels);
/* The entry of a value, or NULL. */
UMBRA_API const umbra_label *umbra_labels_find(const umbra_labels *labels, int value);

/* ------------------------------------------------------------------ images */

/* Linear float RGBA, premultiplied, no background: pixel (x,y) with y = 0
 * the top row is rgba[4*(y*width + x) + c]. */
typedef struct umbra_image {
    int width, height;
    float *rgba;
} umbra_image;

UMBRA_API umbra_image *umbra_image_new(int width, int height);
UMBRA_API void umbra_image_free(umbra_image *img);
/* Write PNG (8-bit sRGB; with alpha: straight alpha, else over background)
 * or PFM (linear float RGB over background), chosen by extension. The file
 * is written to a temporary name beside it and renamed, so an existing
 * file is never left half-written. */
UMBRA_API int umbra_image_write(const umbra_image *img, const char *path,
                      const double background[3], int alpha);
/* The pixels as the PNG writer encodes them, top row first: width*height
 * times R,G,B 8-bit sRGB over background (NULL: black), or with alpha
 * R,G,B,A (straight alpha). Returns 0, or -1 out of memory. */
UMBRA_API int umbra_image_to_bytes(const umbra_image *img, const double background[3], int alpha,
                                   unsigned char *out);

/* --------------------------------------------------------------- rendering */

typedef enum {
    UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_HALFANGLE,
    UMBRA_SHADOWS_LIGHTVOLUME, UMBRA_SHADOWS_RAYMARCH
} umbra_shadows;

typedef enum {
    UMBRA_SHADING_ISOTROPIC, UMBRA_SHADING_PHONG,
    UMBRA_SHADING_HYBRID, UMBRA_SHADING_PHASE
} umbra_shading;

UMBRA_API const char *umbra_shadows_name(umbra_shadows s);
UMBRA_API int umbra_shadows_parse(const char *name, umbra_shadows *s);
UMBRA_API const char *umbra_shading_name(umbra_shading s);
UMBRA_API int umbra_shading_parse(const char *name, umbra_shading *s);

/* Named anatomical views (DESIGN 6), for a volume in a patient space
 * (vol->space): the camera on the patient's named side, looking at the
 * volume's centre, superior up (anterior up for superior and inferior). */
typedef enum {
    UMBRA_VIEW_NONE,                  /* azimuth/elevation or view_dir */
    UMBRA_VIEW_ANTERIOR, UMBRA_VIEW_POSTERIOR, UMBRA_VIEW_LEFT,
    UMBRA_VIEW_RIGHT, UMBRA_VIEW_SUPERIOR, UMBRA_VIEW_INFERIOR
} umbra_view;

/* How samples are classified by the TF. */
typedef enum {
    UMBRA_CLASSIFY_POST,              /* the TF at each sample's value */
    UMBRA_CLASSIFY_PREINTEGRATED      /* the TF integrated over each segment
                                         between two samples (Engel et al. 2001) */
} umbra_classify;

/* What a pixel shows of the samples along its ray. */
typedef enum {
    UMBRA_MODE_COMPOSITE,             /* front-to-back emission and absorption, lit */
    UMBRA_MODE_MIP,                   /* the maximum value along the ray */
    UMBRA_MODE_MINIP,                 /* the minimum */
    UMBRA_MODE_AVERAGE,               /* the mean over the ray's length in the volume */
    UMBRA_MODE_ISO                    /* isosurfaces at iso[0..niso-1], shaded and lit */
} umbra_mode;

UMBRA_API const char *umbra_mode_name(umbra_mode m);
UMBRA_API int umbra_mode_parse(const char *name, umbra_mode *m);

/* "none", "anterior", ...; "post", "preintegrated". */
UMBRA_API const char *umbra_view_name(umbra_view v);
UMBRA_API int umbra_view_parse(const char *name, umbra_view *v);
UMBRA_API const char *umbra_classify_name(umbra_classify c);
UMBRA_API int umbra_classify_parse(const char *name, umbra_classify *c);

/* Vector code: the renderers' inner loops come in a portable scalar form
 * and, chosen at run time, in AVX2 (8 lanes) and AVX-512F (16 lanes)
 * forms that give the same images bit for bit. */
typedef enum {
    UMBRA_SIMD_AUTO,                  /* the widest this CPU has */
    UMBRA_SIMD_SCALAR,                /* the portable code only */
    UMBRA_SIMD_AVX2,                  /* at most AVX2 */
    UMBRA_SIMD_AVX512                 /* at most AVX-512F */
} umbra_simd_level;

/* "auto", "scalar", "avx2", "avx512". */
UMBRA_API const char *umbra_simd_level_name(umbra_simd_level level);
UMBRA_API int umbra_simd_level_parse(const char *name, umbra_simd_level *level);

/* A distributed light volume (umbra_render_options.light_exchange; docs/NOTES.md
 * "Distributed rendering"): a brick's part of the light grid. Node i (whole
 * grid coordinates, 0 <= i[a] < n[a]) lies at volume index coordinate
 * i[a] (whole_dims[a] - 1) / (n[a] - 1); the brick computes the nodes whose
 * points lie in its own region, own_lo <= i < own_hi per axis, and holds
 * box_lo <= i < box_hi (its nodes and a halo, inside the grid), each node's
 * `channels` 16-bit values (transmittance times 65535) at T + sum over a of
 * (i[a] - box_lo[a]) stride[a]. The sweep runs layer by layer along axis m
 * (the layer nearest the light first; towards = +1: that is layer n[m] - 1,
 * -1: layer 0). */
typedef struct umbra_light_box {
    int64_t n[3];
    int64_t own_lo[3], own_hi[3];
    int64_t box_lo[3], box_hi[3];
    int m, towards, channels;
    uint16_t *T;
    int64_t stride[3];
} umbra_light_box;

/* The messages of a distributed light sweep, which the library leaves to
 * its caller (umbra-mpi: tools/mpi/exchange.c). begin is called once, when
 * the brick's grid is allocated and nothing in the frame can fail any more
 * before the sweep ends (the place for every rank to agree that all
 * succeeded): nonzero stops the render with an error. A failure before it
 * returns from umbra_render without calling it. Then after each layer
 * (every layer but the first, in sweep order, on every brick) the brick has
 * computed its own nodes of it, and layer(user, L) must fill the box's
 * other nodes of layer L (those owned by other bricks) and send them this
 * brick's nodes that their boxes hold; nonzero stops the render. */
typedef struct umbra_light_exchange {
    int (*begin)(void *user, const umbra_light_box *box);
    int (*layer)(void *user, int64_t layer);
    void *user;
} umbra_light_exchange;

typedef struct umbra_render_options {
    /* sizeof(umbra_render_options) of the header the caller compiled
     * with, set by umbra_render_options_default: always start from it.
     * umbra_render refuses options whose struct_size is not this
     * library's sizeof (a program built against another header, or
     * options not made by the default function), with a message, rather
     * than read fields the caller never set or that lie past its struct.
     * New options are added at the end, so a rebuilt program keeps
     * compiling unchanged; a change of this size comes with a new minor
     * version, and the SONAME's major number keeps old binaries on their
     * own library. Exact match is the simple safe rule: accepting older,
     * smaller structs would need a default for every later field, kept in
     * step by hand. */
    size_t struct_size;

    int width, height;                /* image size (default 512x512) */

    /* Camera (DESIGN 6): orthographic, looking at the volume's centre,
     * from -y rotated by azimuth (about +z, counter-clockwise seen from
     * above) and elevation (upwards); or along view_dir. */
    double azimuth, elevation;        /* degrees */
    int have_view_dir;
    double view_dir[3];               /* direction the camera looks */
    double up[3];                     /* default 0,0,1 */
    double parallel_scale;            /* half image height, world; 0 = fit */
    double perspective_fov;           /* vertical degrees; 0 = orthographic */
    double zoom;                      /* >1 magnifies (default 1) */
    double pan[2];                    /* image-plane offset of the eye along the camera's
                                         right/up, in units of half the image height
                                         (at the volume centre in perspective);
                                         default 0,0 */

    /* Light at infinity: by default 45 degrees above the view direction. */
    double light_elevation, light_azimuth;   /* degrees, relative to view */
    int have_light_dir;
    double light_dir[3];              /* world, towards the light */
    double light_color[3];            /* default 1,1,1 */
    double light_intensity;           /* default 1 */

    /* Shading (DESIGN 3). */
    umbra_shading shading;            /* default phong */
    double ambient, diffuse, specular, shininess;
    int two_sided;                    /* light both faces (phong) */
    double gradient_scale;            /* hybrid: w = |grad| * scale; 0 = auto */
    double density_scale;             /* >0: physical mode (DESIGN 2) */
    double phase_g;                   /* Henyey-Greenstein g for phase */

    /* Shadows (DESIGN 5). */
    umbra_shadows shadows;            /* default halfangle */
    int light_buffer;                 /* halfangle light buffer side; 0 = the image's, at
                                         most 1.5 texels per voxel of the volume's extent */
    double light_blur;                /* halfangle forward-scattering blur, texels */
    int chromatic;                    /* per-channel light extinction */
    double light_grid_scale;          /* lightvolume grid nodes per voxel per
                                         axis (default 1; 0.5 halves it) */

    /* Sampling and compositing (DESIGN 4). */
    double step;                      /* in units of the min spacing (0.5) */
    /* The light's sample spacing, in units of the min spacing: raymarch's
     * shadow rays, the light volume's sweep and lookup marches, and the
     * isosurfaces' shadows take their samples this far apart. 0 (default):
     * the view step. A finer one converges the light on its own, as a
     * reference (at the view step, a shadow ray through a CT's opaque
     * bone is 1-4% off its converged light: docs/NOTES.md). Refused with
     * halfangle, whose light advances a slice at a time with the view. */
    double shadow_step;
    double opacity_unit;              /* d_ref in world units; 0 = min spacing */
    double ert_threshold;             /* early ray termination (0.99) */
    int threads;                      /* 0 = all cores */

    /* Progress: called now and then from the calling thread with the
     * fraction done (0..1) of the current phase and its name: at least
     * once per image tile, slice or light-grid layer finished, so a frame
     * can be stopped within milliseconds. Return 0 to go on; non-zero
     * cancels the frame: umbra_render stops its workers at their next
     * task and returns -1 with the message "cancelled". The image's
     * contents are then undefined (partly rendered or cleared; do not use
     * them), nothing half-built is cached (a cancelled light grid is
     * dropped), and the renderer renders its next frame as usual. */
    int (*progress)(void *user, const char *phase, double fraction);
    void *progress_user;

    /* Placement (DESIGN 6). 0 (default): the volume lies in the world as
     * its index-to-world matrix says (origin + directions * (index *
     * spacing)), and the camera, light and view_dir are world directions.
     * 1: the index grid scaled by spacing from the origin, directions
     * ignored (--space index). */
    int index_space;
    /* default NONE. A named view sets the whole camera (forward and up in
     * LPS, DESIGN 6): it is refused with have_view_dir, with a nonzero
     * azimuth or elevation, with index_space and for a volume whose space
     * is NONE ("no anatomical space"). Directions not orthonormal are
     * replaced by their nearest orthonormal matrix (umbra_volume_orthonormal). */
    umbra_view named_view;
    int orientation_marker;           /* 1: draw an L/R/A/P/S/I axis triad
                                         in the image's lower left corner */

    /* Offset each ray's samples by a deterministic per-pixel fraction of
     * the step, which turns the contour rings of a coarse step into fine
     * noise (default 1). The offset depends on the pixel only (the same for
     * any thread count, vector width and shadow method; half-angle
     * slicing's eye samples lie where the ray caster's do, jittered
     * alike). */
    int jitter;
    /* Default post. Preintegrated: every shadow method, in scalar code
     * (half-angle slicing: its eye segments run between consecutive
     * slices, and its light buffer's too); each segment is shaded at its
     * midpoint. Refused with label maps, channels, --rgba, a 2D TF and
     * brick renders. */
    umbra_classify classify;

    /* Projections (MIP, MinIP, average; iso below) map the ray's value through the
     * TF's colour and opacity (the opacity as a window: values the TF
     * makes transparent do not show) and draw no light: they need shadows
     * none, and shading is not used. */
    umbra_mode mode;                  /* default composite */

    /* Clipping (every mode and shadow method): up to 6 planes, each
     * keeping the world points x with n.x <= d (clip[i] = nx, ny, nz, d),
     * and a crop box [x0,x1]x[y0,y1]x[z0,z1], world coordinates, or index
     * coordinates with crop_index. clip_shadows: 1 (default) light passes
     * through the removed matter, so shadows follow the cut; 0 the removed
     * matter still casts its shadows. */
    int nclip;
    double clip[6][4];
    int have_crop, crop_index;
    double crop[6];
    int clip_shadows;

    /* Draw the TF's colour bar with the data's values in the image's
     * right edge. */
    int scalar_bar;

    /* Isosurfaces (mode UMBRA_MODE_ISO): 1 to 4 values in data units. A
     * ray meets each value at its first crossing (a sign change of
     * value - iso[i] between samples the view step apart, refined on the
     * trilinear field to 1e-3 voxel), in either direction; the surfaces
     * it meets are composited front to back, each with the TF's colour at
     * its value and opacity iso_opacity[i] (default 1), shaded by the
     * shading model with the field's gradient turned towards the viewer.
     * Shadows: raymarch (a shadow ray per hit: the light is scaled by
     * 1 - opacity at every crossing it meets on the way to the light),
     * lightvolume (the light grid swept with the same crossings),
     * halfangle (the slicer's light buffer dimmed where its rays cross a
     * surface, each hit lit from it and its own light ray's crossings
     * nearby) or none. niso must be 1..4 with mode iso and is 0..4
     * otherwise, where the values are not read. */
    int niso;
    double iso[4];
    double iso_opacity[4];

    /* Label maps (segmentations). labels: a volume of integer labels
     * (uint8, uint16, uint32, int8, int16 or int32 data, values 0..65535)
     * on the input's grid (the same dims and index-to-world placement),
     * drawn as a medium of its own in the same space as the intensity
     * TF's: at a point their extinctions add and their colours mix by
     * extinction. Each label's colour and opacity come from label_table
     * (values not in it are transparent; colours are sRGB, as tables
     * give them) or, with NULL, from a fixed palette (docs/NOTES.md: every
     * value >= 1 opaque, 0 transparent). A label's opacity is per opacity
     * unit, as a TF point's, scaled by label_opacity (default 1, in
     * [0,1]). Voxels are classified before they are interpolated, so a
     * sample never shows a label that none of its voxels has. labels_only:
     * the intensity volume's TF is not drawn (nor its scalar bar; the
     * volume still gives the grid and may be the label map itself). Composite mode only, post
     * classification, no chromatic attenuation; the scalar code. */
    const umbra_volume *labels;
    const umbra_labels *label_table;
    double label_opacity;
    int labels_only;

    /* A 2D transfer function (umbra_tf2d) or NULL. When set it replaces
     * the TF's classification (and its gradient opacity) on every sample
     * of every shadow method: the class at (value, |grad|), baked per
     * frame into a table of 256 values over the data's range x 256
     * gradient magnitudes over [0, the largest central difference the
     * data's range allows], bilinear between entries (beyond it: the top
     * row). The umbra_tf passed to umbra_render still colours the scalar
     * bar. Composite mode, post classification, without label maps or
     * chromatic attenuation; the scalar code. */
    const umbra_tf2d *tf2d;

    /* Distributed rendering (umbra-mpi, docs/NOTES.md "Distributed
     * rendering"): with have_brick, vol holds only voxels brick_offset ..
     * brick_offset + vol->dims - 1 (index coordinates) of a volume of
     * whole_dims voxels, and vol's origin, spacing, directions, space and
     * statistics are the whole volume's. The image is this brick's part of
     * the whole volume's: the camera, framing, clipping and every ray's
     * sample lattice (jitter included) are the whole's, and a ray takes
     * exactly the samples whose point p (whole index coordinates, clamped
     * into the whole box) lies in the own region: own_lo[a] <= p[a] <
     * own_hi[a] on every axis, the end closed where own_hi[a] is the whole
     * box's last index whole_dims[a] - 1. Own regions that partition
     * [0, whole_dims - 1] make every sample taken by exactly one brick;
     * composited front to back (premultiplied RGBA), the bricks' images
     * give the whole volume's image up to rounding. The brick must hold
     * the own region and one voxel more on each side (inside the whole),
     * what trilinear sampling and central-difference gradients read.
     * Early ray termination acts within the brick (a ray stops when its
     * own opacity reaches ert_threshold): with ert_threshold 1 the
     * composite equals the single-process image; below 1 a pixel differs
     * by at most 1 - ert_threshold. Shadows: none, or lightvolume with
     * light_exchange set (below). Refused with a mode other than
     * composite, pre-integration, a label map, the orientation marker and
     * the scalar bar. Scalar code only. */
    int have_brick;
    int64_t brick_offset[3], whole_dims[3], own_lo[3], own_hi[3];
    /* With have_brick and shadows lightvolume: the bricks sweep one light
     * grid together, each computing its own nodes with exactly the single
     * process's operations (so the image is the single process's up to the
     * blend's rounding), exchanging every layer through these callbacks
     * (umbra_light_exchange). The brick must then hold umbra_light_ghost
     * voxels around its own region (inside the whole). Never cached
     * between frames: every brick sweeps every frame. */
    const umbra_light_exchange *light_exchange;

    /* Channels (independent components, as VTK's): nchannels 0 (default:
     * none) or 1 to 4 volumes on the input's grid (the same dims and
     * index-to-world placement), each drawn through its own TF as a
     * medium of its own: at a point their extinctions add and their
     * colours mix by extinction, and every medium shadows every other
     * (all shadow methods and shading models; the shading gradient is
     * that of the medium with the largest extinction at the sample).
     * Channel 0 is the volume and TF passed to umbra_render: channel[0]
     * and channel_tf[0] must be those pointers or NULL. channel[1..] and
     * channel_tf[1..] (nchannels - 1 of each) must be set. Composite mode
     * only, post classification, no chromatic attenuation, not with
     * labels_only; the scalar code. Labels may be overlaid as well. */
    int nchannels;
    const umbra_volume *channel[4];
    const umbra_tf *channel_tf[4];

    /* Colour from the data (RGB(A) volumes, --rgba): with color[0..2] set
     * (three volumes on the input's grid: red, green, blue), the TF's
     * medium takes each sample's colour from them, each interpolated
     * trilinearly on its own, instead of from the TF; the opacity stays
     * the TF's over the volume passed to umbra_render (the CLI passes the
     * alpha component, or the colours' luminance). uint8 components are
     * display (sRGB) values 0..255, decoded to linear after interpolation;
     * other types are linear values, clamped to [0,1]. Composite mode
     * only, post classification, no chromatic attenuation, not with
     * channels; the scalar code. All three NULL (default): the TF's colour. */
    const umbra_volume *color[3];
} umbra_render_options;

/* The ghost voxels a brick needs around its own region for a distributed
 * light volume (umbra_render_options.light_exchange) of a volume of
 * whole_dims voxels with o's step (its shadow_step if set) and
 * light_grid_scale: what its light grid nodes' segments and its samples'
 * lookups read towards the light, for any light direction. At least 2
 * (trilinear and gradient reads). */
UMBRA_API int64_t umbra_light_ghost(const int64_t whole_dims[3], const umbra_render_options *o);

/* The defaults of DESIGN 6/7. */
UMBRA_API void umbra_render_options_default(umbra_render_options *opt);

/* Where umbra_render(vol, ..., opt) draws the point at voxel index
 * coordinates index (continuous: voxel (i,j,k)'s centre is i,j,k): xy
 * gets its image position in pixels, x to the right and y down from the
 * top-left corner (pixel (x, y) spans [x, x+1) x [y, y+1)). For overlays
 * on a rendered image (the viewer's crop box). Returns 0, or -1 with a
 * message (bad options, a point behind a perspective eye). */
UMBRA_API int umbra_project_index(const umbra_volume *vol, const umbra_render_options *opt,
                                  const double index[3], double xy[2]);

typedef struct umbra_stats {
    int threads;
    double ms_setup;        /* classification tables, camera */
    double ms_light;        /* lightvolume pass 1 (0 when cached) */
    double ms_render;       /* compositing */
    double ms_total;
    int64_t rays;           /* view rays that hit the volume */
    int64_t samples;        /* view-ray samples taken */
    int64_t light_samples;  /* shadow-ray / light-buffer / light-grid samples */
    size_t light_bytes;     /* memory of the light grid or buffers */
    int light_cached;       /* 1 if the light grid was reused */
    const char *simd;       /* the vector code that ran: "avx512", "avx2" or "scalar" */
} umbra_stats;

/* A renderer keeps state between frames (thread pool, cached light grid). */
typedef struct umbra_renderer umbra_renderer;

UMBRA_API umbra_renderer *umbra_renderer_new(void);
UMBRA_API void umbra_renderer_free(umbra_renderer *r);

/* Render vol through tf into img (whose size must match opt; opt made by
 * umbra_render_options_default, see struct_size). stats may be NULL.
 * Returns 0, or -1 with a message (also when the progress callback
 * cancels). The renderer caches what depends only on the volume
 * (empty-space cells) or on volume, TF and light (the light grid), keyed
 * on the volume's data pointer and generation: after changing voxel
 * values in place, call umbra_volume_modified. */
UMBRA_API int umbra_render(umbra_renderer *r, const umbra_volume *vol, const umbra_tf *tf,
                 const umbra_render_options *opt, umbra_image *img,
                 umbra_stats *stats);

/* ---- For tests and benchmarks ----
 * Choices that never change an image, only how it is computed: the tests
 * compare the vector widths with the scalar code, and empty-space
 * skipping on and off, through them; the benchmarks measure them. Not
 * meant for applications. */
typedef struct umbra_debug_options {
    umbra_simd_level simd;            /* the widest vector code to use (default auto) */
    int no_empty_skip;                /* 1: sample empty space too */
} umbra_debug_options;

/* Every later umbra_render of r runs this way; -1 with a message for an
 * unknown level. NULL restores the defaults. */
UMBRA_API int umbra_renderer_set_debug(umbra_renderer *r, const umbra_debug_options *debug);

/* Number of online CPU cores. */
UMBRA_API int umbra_cpu_count(void);
/* The widest vector code this CPU runs: "avx512", "avx2" or "scalar". */
UMBRA_API const char *umbra_simd_name(void);

#ifdef __cplusplus
}
#endif
#endif
