# Readers: NRRD (Teem), MetaImage and raw, on the shared data and on
# synthetic files written by the test (zlib and bzip2 make the compressed
# ones), plus the command-line tool on broken files.
find_library(UMBRA_BZ2_LIBRARY bz2 REQUIRED)
find_path(UMBRA_BZ2_INCLUDE_DIR bzlib.h REQUIRED)
umbra_c_test(test_readers)
target_include_directories(test_readers PRIVATE ${UMBRA_BZ2_INCLUDE_DIR})
target_link_libraries(test_readers PRIVATE ZLIB::ZLIB ${UMBRA_BZ2_LIBRARY})
# The tool is run by the test, so it must be built first.
add_dependencies(test_readers umbra_tool)
set_tests_properties(test_readers PROPERTIES LABELS readers TIMEOUT ${UMBRA_TEST_TIMEOUT})
if(UMBRA_SANITIZE)
  # Full stacks, so that the suppressions (a leak inside Teem) can match.
  set_tests_properties(test_readers PROPERTIES ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/test_readers.lsan.supp:fast_unwind_on_malloc=0:print_suppressions=0")
endif()

# Every reader against inputs and detached data files that are FIFOs,
# folders, devices or the header itself, the DICOM reader dying without an
# answer, and data files that shrink while they are read (tests/special).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME special_files COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/special/special_files.py
         $<TARGET_FILE:umbra_tool> ${CMAKE_CURRENT_BINARY_DIR}/special)
set_tests_properties(special_files PROPERTIES LABELS "readers;bad" TIMEOUT 600)
if(UMBRA_SANITIZE)
  set_tests_properties(special_files PROPERTIES ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/fuzz/lsan.supp:fast_unwind_on_malloc=0:print_suppressions=0")
endif()

# Multi-component data: VTK vectors and multi-component scalars, MetaImage
# channels, the carotid's velocity (--component N|magnitude).
umbra_c_test(test_components)
set_tests_properties(test_components PROPERTIES LABELS readers TIMEOUT ${UMBRA_TEST_TIMEOUT})

# Multi-component data in the NRRD, VTI, NIfTI and TIFF readers (files
# written by hand for NRRD and VTI, through niftilib and libtiff), and
# `umbra render --rgba` equal across formats.
umbra_c_test(test_components_formats)
target_include_directories(test_components_formats PRIVATE ${NIFTI_INCLUDE_DIR} ${TIFF_INCLUDE_DIR})
target_link_libraries(test_components_formats PRIVATE ${NIFTI_LIBRARY} ${ZNZ_LIBRARY} ${TIFF_LIBRARY} ZLIB::ZLIB)
add_dependencies(test_components_formats umbra_tool)
set_tests_properties(test_components_formats PROPERTIES LABELS readers TIMEOUT ${UMBRA_TEST_TIMEOUT})

# A box of a compressed volume (umbra-mpi's brick) inflated as a stream:
# gzip NRRD, MetaImage CompressedData and .nii.gz, every box equal to the
# whole load's part, truncated and corrupt streams refused (inflate_box.c).
umbra_c_test(test_box_streams)
target_link_libraries(test_box_streams PRIVATE ZLIB::ZLIB)
set_tests_properties(test_box_streams PROPERTIES LABELS readers TIMEOUT ${UMBRA_TEST_TIMEOUT})
