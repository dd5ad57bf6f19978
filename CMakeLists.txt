cmake_minimum_required(VERSION 3.16)
project(umbra VERSION 0.1.0 LANGUAGES C CXX)
# The version lives in two places: here and in include/umbra.h's
# UMBRA_VERSION_MAJOR/MINOR/PATCH (the header is installed as it is, no
# generated copy); configuring fails when they disagree.
file(STRINGS include/umbra.h umbra_header_version REGEX "^#define UMBRA_VERSION_(MAJOR|MINOR|PATCH) ")
string(REGEX REPLACE "[^;]*_(MAJOR|MINOR|PATCH) +([0-9]+)" "\\2" umbra_header_version "${umbra_header_version}")
string(REPLACE ";" "." umbra_header_version "${umbra_header_version}")
if(NOT umbra_header_version STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "include/umbra.h says version ${umbra_header_version}, project() says ${PROJECT_VERSION}")
endif()
include(GNUInstallDirs)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# The default build runs on any x86-64: no -march=native.
set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(UMBRA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# Float-to-int conversions out of range (a NaN or 1e30 spacing cast to an
# index): GCC's -fsanitize=undefined leaves this check out, clang's has it;
# naming it makes both compilers trap. -fsanitize=implicit-conversion (clang
# only) adds integer truncations and sign changes that have no cast: those
# are defined, but here the intended ones are written as casts (the render,
# reader and format tests and the fuzz corpora run with it without one
# report), so a report is a conversion nobody meant. GCC ignores it.
option(UMBRA_SANITIZE_FLOAT "Add -fsanitize=float-cast-overflow to UMBRA_SANITIZE/UMBRA_FUZZ" ON)
option(UMBRA_SANITIZE_IMPLICIT "Add clang's -fsanitize=implicit-conversion to UMBRA_SANITIZE/UMBRA_FUZZ" ON)
set(umbra_extra_sanitizers "")
if(UMBRA_SANITIZE_FLOAT)
  string(APPEND umbra_extra_sanitizers ",float-cast-overflow")
endif()
if(UMBRA_SANITIZE_IMPLICIT AND CMAKE_C_COMPILER_ID MATCHES "Clang")
  string(APPEND umbra_extra_sanitizers ",implicit-conversion")
endif()
if(UMBRA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined${umbra_extra_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined${umbra_extra_sanitizers})
endif()
option(UMBRA_TSAN "Build with ThreadSanitizer" OFF)
# The Python package (python/): AUTO builds it when Python 3's headers are
# found, and never in the sanitizer builds (their runtimes would have to be
# preloaded into the interpreter).
set(UMBRA_PYTHON AUTO CACHE STRING "Build the Python package: ON, OFF or AUTO")
if(UMBRA_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()
# libFuzzer targets (fuzz/, see fuzz/README.md): needs clang; everything is
# instrumented for coverage and built with ASan and UBSan.
option(UMBRA_FUZZ "Build the libFuzzer targets of fuzz/ (clang)" OFF)
if(UMBRA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined${umbra_extra_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined${umbra_extra_sanitizers})
endif()

find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_path(CJSON_INCLUDE_DIR cjson/cJSON.h REQUIRED)
find_library(CJSON_LIBRARY cjson REQUIRED)
find_path(TEEM_INCLUDE_DIR teem/nrrd.h REQUIRED)
find_library(TEEM_LIBRARY teem REQUIRED)
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
find_path(EXPAT_INCLUDE_DIR expat.h REQUIRED)
find_library(EXPAT_LIBRARY expat REQUIRED)
find_path(TIFF_INCLUDE_DIR tiffio.h REQUIRED)
find_library(TIFF_LIBRARY tiff REQUIRED)
find_path(DEFLATE_INCLUDE_DIR libdeflate.h REQUIRED)
find_library(DEFLATE_LIBRARY deflate REQUIRED)
find_path(GDCM_INCLUDE_DIR gdcmImageReader.h PATH_SUFFIXES gdcm-3.0 REQUIRED)
find_library(GDCM_MSFF_LIBRARY gdcmMSFF REQUIRED)
find_library(GDCM_DSED_LIBRARY gdcmDSED REQUIRED)
find_library(GDCM_COMMON_LIBRARY gdcmCommon REQUIRED)

# The library's objects, compiled once, position-independent and with
# hidden visibility: they make both libumbra.a (target umbra, which the
# programs, tests, benchmarks and fuzz targets link: they use internal um_
# functions) and libumbra.so (target umbra_shared), which exports only
# include/umbra.h's functions (those marked UMBRA_API).
add_library(umbra_objects OBJECT
  src/base/version.c src/base/error.c src/base/mem.c src/base/sys.c src/base/files.c src/base/atomic.c src/base/pool.c
  src/data/volume.c src/data/image.c src/data/demo.c
  src/tf/tf.c src/tf/tf_paraview.c src/tf/tf_presets.c src/tf/tf_slicer.c src/tf/tf_slicer_presets.c src/tf/tf_load.c src/tf/labels.c
  src/tf/tf2d.c src/render/core/tf2d_table.c
  src/io/load.c src/io/box.c src/io/inflate_box.c src/io/readers.c src/io/raw.c src/io/nrrd.c src/io/mhd.c
  src/io/helpers.c src/io/components.c src/io/base64.c src/io/nifti.c src/io/vti.c src/io/vtk.c
  src/io/dicom_spawn.c src/io/tiff.c src/io/vvd.c src/io/dat.c src/io/nrrd_write.c src/io/labels_file.c
  src/render/core/camera.c src/render/core/sampler.c src/render/core/classify.c src/render/core/shade.c
  src/render/core/label_field.c src/render/skip/label_cells.c
  src/render/skip/macrocell.c src/render/skip/range_map.c
  src/render/frame/frame.c src/render/frame/transmittance.c src/render/frame/iso_cross.c
  src/render/simd/level.c
  src/render/ray/render_ray.c src/render/ray/project.c src/render/ray/project_line.c src/render/ray/project_bundle.c src/render/ray/tiles.c src/render/ray/iso.c src/render/ray/blue_noise.c src/render/lightvol/light_volume.c src/render/lightvol/iso_sweep.c
  src/render/slice/render_slice.c src/render/slice/slice_rays.c src/render/slice/slice_rows.c
  src/render/slice/slice_iso.c
  src/render/kernels.c src/render/kernels_avx2.c src/render/kernels_avx512.c
  src/render/render.c src/render/brick.c src/render/project_point.c src/render/marker.c src/render/font5x7.c src/render/scalar_bar.c)
set_target_properties(umbra_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
                      C_VISIBILITY_PRESET hidden CXX_VISIBILITY_PRESET hidden)
target_include_directories(umbra_objects PUBLIC include PRIVATE src ${CJSON_INCLUDE_DIR} ${TEEM_INCLUDE_DIR}
                           ${NIFTI_INCLUDE_DIR} ${EXPAT_INCLUDE_DIR} ${TIFF_INCLUDE_DIR} ${DEFLATE_INCLUDE_DIR}
                           ${PNG_INCLUDE_DIRS} ${ZLIB_INCLUDE_DIRS})
# Where the library looks for umbra_dicom_reader (um_find_program in
# src/base/sys.c): beside the running program, then at the install layout's
# bin/ relative to the library file (UMBRA_LIBDIR_TO_BINDIR, so that an
# install to any --prefix finds its own), then the build tree's, then the
# configured install prefix's.
file(RELATIVE_PATH umbra_libdir_to_bindir "${CMAKE_INSTALL_FULL_LIBDIR}" "${CMAKE_INSTALL_FULL_BINDIR}")
target_compile_definitions(umbra_objects PRIVATE _FILE_OFFSET_BITS=64 _POSIX_C_SOURCE=200809L
                           UMBRA_DICOM_READER_PATH="$<TARGET_FILE:umbra_dicom_reader>"
                           UMBRA_LIBDIR_TO_BINDIR="${umbra_libdir_to_bindir}"
                           UMBRA_INSTALL_BINDIR="${CMAKE_INSTALL_FULL_BINDIR}")
set(umbra_link_private PNG::PNG ZLIB::ZLIB ${CJSON_LIBRARY} ${TEEM_LIBRARY}
    ${NIFTI_LIBRARY} ${ZNZ_LIBRARY} ${EXPAT_LIBRARY} ${TIFF_LIBRARY} ${DEFLATE_LIBRARY} ${CMAKE_DL_LIBS})
add_library(umbra STATIC $<TARGET_OBJECTS:umbra_objects>)
target_include_directories(umbra PUBLIC include)
target_link_libraries(umbra PRIVATE ${umbra_link_private} PUBLIC Threads::Threads m)
add_library(umbra_shared SHARED $<TARGET_OBJECTS:umbra_objects>)
set_target_properties(umbra_shared PROPERTIES OUTPUT_NAME umbra EXPORT_NAME umbra
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(umbra_shared PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(umbra_shared PRIVATE ${umbra_link_private} Threads::Threads m)
# Every symbol resolved at link time (not in sanitizer builds, whose
# runtime the program brings).
if(NOT (UMBRA_SANITIZE OR UMBRA_TSAN OR UMBRA_FUZZ))
  target_link_options(umbra_shared PRIVATE -Wl,--no-undefined)
endif()
# GDCM only in the DICOM reader program (src/io/dicom_wire.h says why):
# linking it costs every process ~55 ms at start.
add_executable(umbra_dicom_reader src/io/dicom_reader.c src/io/dicom.cpp)
target_include_directories(umbra_dicom_reader PRIVATE src ${GDCM_INCLUDE_DIR})
target_link_libraries(umbra_dicom_reader PRIVATE umbra ${GDCM_MSFF_LIBRARY} ${GDCM_DSED_LIBRARY}
                      ${GDCM_COMMON_LIBRARY})
target_compile_definitions(umbra_dicom_reader PRIVATE _FILE_OFFSET_BITS=64 _POSIX_C_SOURCE=200809L)
# The vector kernels alone are compiled for AVX2 and AVX-512F (never with
# FMA or contraction, so that they round as the scalar code does); they
# run only where the CPU has the instructions (src/render/kernels.c).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set_source_files_properties(src/render/kernels_avx2.c PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma;-ffp-contract=off")
  set_source_files_properties(src/render/kernels_avx512.c PROPERTIES COMPILE_OPTIONS "-mavx512f;-mno-fma;-ffp-contract=off")
endif()
# The empty-space cells' build folds whole rows of voxels into their min
# and max; vectorised (SSE2 on any x86-64) it takes B1's volume in 5 ms
# instead of 15.
set_source_files_properties(src/render/skip/macrocell.c PROPERTIES COMPILE_OPTIONS "-ftree-vectorize")

# tools/cli: the command line both programs share (options, numbers, scene
# files, the input, signals); the fuzz targets and tests/bad link it too.
add_library(umbra_cli STATIC tools/cli/args.c tools/cli/channels.c tools/cli/fail.c tools/cli/input.c tools/cli/numbers.c
            tools/cli/options.c tools/cli/rgba.c tools/cli/scene.c tools/cli/signals.c tools/cli/usage.c)
target_include_directories(umbra_cli PUBLIC tools src ${CJSON_INCLUDE_DIR})
target_link_libraries(umbra_cli PUBLIC umbra ${CJSON_LIBRARY})
target_compile_definitions(umbra_cli PRIVATE _POSIX_C_SOURCE=200809L)
set_target_properties(umbra_cli PROPERTIES POSITION_INDEPENDENT_CODE ON)   # the Python module links it

add_executable(umbra_tool tools/umbra/main.c tools/umbra/render.c tools/umbra/animate.c tools/umbra/info.c tools/umbra/labels.c)
set_target_properties(umbra_tool PROPERTIES OUTPUT_NAME umbra)
target_link_libraries(umbra_tool PRIVATE umbra_cli umbra)
add_dependencies(umbra_tool umbra_dicom_reader)   # umbra runs it to read DICOM
target_compile_definitions(umbra_tool PRIVATE _POSIX_C_SOURCE=200809L)
# umbra view (tools/viewer/): with SDL2 (Debian's libsdl2-dev) the interactive
# viewer, a program of its own (umbra_viewer: the same command line, see
# tools/viewer/view.h) that umbra view runs; without SDL2 a command that says so.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(SDL2 QUIET IMPORTED_TARGET sdl2)
endif()
if(SDL2_FOUND)
  add_executable(umbra_viewer tools/viewer/main.c tools/viewer/setup.c tools/viewer/view.c
                 tools/viewer/script.c tools/viewer/replay.c tools/viewer/command.c tools/viewer/font.c tools/viewer/view_render.c
                 tools/viewer/strip.c tools/viewer/cropbox.c tools/viewer/tf2d_panel.c)
  target_link_libraries(umbra_viewer PRIVATE umbra_cli umbra PkgConfig::SDL2)
  target_compile_definitions(umbra_viewer PRIVATE _POSIX_C_SOURCE=200809L)
  target_compile_definitions(umbra_tool PRIVATE UMBRA_VIEWER_PATH="$<TARGET_FILE:umbra_viewer>")
  add_dependencies(umbra_tool umbra_viewer)
  set(UMBRA_HAVE_SDL2 ON)
else()
  message(STATUS "SDL2 not found: umbra view is left out (install libsdl2-dev)")
  set(UMBRA_HAVE_SDL2 OFF)
endif()

# umbra-mpi (tools/mpi/): sort-last distributed rendering, MPI ranks each
# rendering a brick and IceT compositing their images (docs/NOTES.md,
# "Distributed rendering"). A program of its own, so that umbra never links
# MPI. AUTO builds it when MPI and IceT (cmake/FindIceT.cmake: Debian's
# libopenmpi-dev and paraview-dev) are found; ON fails without them.
set(UMBRA_MPI AUTO CACHE STRING "Build umbra-mpi, the distributed renderer (MPI and IceT): ON, OFF or AUTO")
set(UMBRA_HAVE_MPI OFF)
if(NOT UMBRA_MPI STREQUAL "OFF")
  list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
  if(UMBRA_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS C)
    find_package(IceT REQUIRED)
  else()
    find_package(MPI QUIET COMPONENTS C)
    find_package(IceT QUIET)
  endif()
  if(MPI_C_FOUND AND IceT_FOUND)
    add_executable(umbra_mpi tools/mpi/main.c tools/mpi/agree.c tools/mpi/decompose.c tools/mpi/brick_load.c
                   tools/mpi/composite.c tools/mpi/exchange.c)
    set_target_properties(umbra_mpi PROPERTIES OUTPUT_NAME umbra-mpi)
    target_link_libraries(umbra_mpi PRIVATE umbra_cli umbra IceT::IceT MPI::MPI_C m)
    target_compile_definitions(umbra_mpi PRIVATE _POSIX_C_SOURCE=200809L)
    add_dependencies(umbra_mpi umbra_dicom_reader)
    install(TARGETS umbra_mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    set(UMBRA_HAVE_MPI ON)
  else()
    message(STATUS "MPI or IceT not found: umbra-mpi is left out (install libopenmpi-dev openmpi-bin paraview-dev)")
  endif()
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
add_subdirectory(examples)
if(NOT UMBRA_PYTHON STREQUAL "OFF" AND NOT (UMBRA_SANITIZE OR UMBRA_TSAN OR UMBRA_FUZZ))
  add_subdirectory(python)
endif()
# cmake --install: header, libraries, programs, umbra.pc, the CMake package.
include(cmake/install.cmake)
