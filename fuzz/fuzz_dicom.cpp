/* fuzz_dicom.cpp -- DICOM through GDCM. The input is one DICOM file, or
 * several separated by FUZZ_NEXT_FILE (a series); they are written into a
 * folder of their own and loaded (the file, or the folder for a series).
 *
 * The real reader runs GDCM in a program of its own (umbra_dicom_reader,
 * src/io/dicom.cpp; see src/io/dicom_wire.h), so that GDCM's assertions and
 * crashes become error messages; a fuzzer cannot see coverage or memory
 * errors in a child process. So this target compiles dicom.cpp into itself
 * and replaces um_read_dicom with an in-process call of the same
 * read_series() the reader program runs. A GDCM assertion (abort) is what the
 * isolation exists for: it is counted and the input treated as refused
 * (run this target with -detect_leaks=0: such an escape leaks GDCM's
 * objects). Any other crash or sanitizer report is a finding. */
#define um_read_dicom um_read_dicom_isolated
#include "../src/io/dicom.cpp"
#undef um_read_dicom

#include "fuzz_common.h"

#include <csetjmp>
#include <csignal>

extern "C" umbra_volume *um_read_dicom(const char *path, const umbra_load_options *opt);

extern "C" umbra_volume *um_read_dicom(const char *path, const umbra_load_options *opt)
{
    std::vector<std::string> warnings;
    try {
        umbra_volume *vol = read_series(path, opt, warnings);
        if (!vol && !umbra_error()[0]) umbra_error_set("'%s': no volume and no reason", path);
        return vol;
    } catch (const failure &e) {
        umbra_error_set("%s", e.what());
    } catch (const std::bad_alloc &) {
        umbra_error_set("out of memory reading '%s'", path);
    } catch (const std::exception &e) {
        umbra_error_set("'%s': %s", path, e.what());
    } catch (...) {
        umbra_error_set("'%s': GDCM failed to read the series", path);
    }
    return NULL;
}

/* The real reader's child has an address-space limit of memory_budget()
 * (see limit_memory in dicom.cpp), which cannot be set under ASan; here
 * the same budget bounds each allocation, so that a lying element length
 * is refused as it is in the child, instead of being an out-of-memory
 * report of libFuzzer (a smaller one, see below). GDCM allocates through
 * operator new. */
static uint64_t budget = UINT64_MAX;

void *operator new(size_t n)
{
    void *p = n <= budget ? malloc(n ? n : 1) : NULL;
    if (!p) throw std::bad_alloc();
    return p;
}
void *operator new[](size_t n) { return operator new(n); }
void *operator new(size_t n, const std::nothrow_t &) noexcept { return n <= budget ? malloc(n ? n : 1) : NULL; }
void *operator new[](size_t n, const std::nothrow_t &) noexcept { return n <= budget ? malloc(n ? n : 1) : NULL; }
void operator delete(void *p) noexcept { free(p); }
void operator delete[](void *p) noexcept { free(p); }
void operator delete(void *p, size_t) noexcept { free(p); }
void operator delete[](void *p, size_t) noexcept { free(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { free(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { free(p); }

static sigjmp_buf escape;
static volatile sig_atomic_t armed;
static unsigned long gdcm_aborts;

static void on_abort(int sig)
{
    if (armed) { armed = 0; siglongjmp(escape, 1); }
    signal(sig, SIG_DFL);
    raise(sig);
}

static void report_aborts(void)
{
    if (gdcm_aborts) fprintf(stderr, "fuzz_dicom: %lu GDCM assertions escaped\n", gdcm_aborts);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static bool quiet = false;
    if (!quiet) {
        atexit(report_aborts);
        gdcm::Trace::SetDebug(false);
        gdcm::Trace::SetWarning(false);
        gdcm::Trace::SetError(false);
        quiet = true;
    }
    int n = 0;
    const char *folder = fuzz_write_folder("dcm", "dcm", data, size, &n);
    if (!folder) return 0;
    static char path[1200];
    if (n == 1) snprintf(path, sizeof path, "%s/0.dcm", folder);
    else snprintf(path, sizeof path, "%s", folder);
    struct sigaction sa, old;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_abort;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGABRT, &sa, &old);
    if (sigsetjmp(escape, 1) == 0) {
        armed = 1;
        /* At most 256 MiB here: the inputs are a few kB, and ASan zeroing
         * (and quarantining) a budget of 1 GiB per input made the target
         * run at 2 inputs a second and pass libFuzzer's RSS limit. */
        budget = std::min<uint64_t>(memory_budget(path), (uint64_t)256 << 20);
        fuzz_load(path);
        armed = 0;
    } else {
        gdcm_aborts++;
        if (getenv("UMBRA_FUZZ_VERBOSE")) fprintf(stderr, "fuzz_dicom: GDCM aborted (%lu so far)\n", gdcm_aborts);
    }
    budget = UINT64_MAX;
    sigaction(SIGABRT, &old, NULL);
    return 0;
}
