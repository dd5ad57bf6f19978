# Formats of issue 5: NIfTI, VTK XML and legacy, DICOM, TIFF, Voreen .vvd,
# .dat, and NRRD writing, on the shared data and on synthetic files that the
# test writes (libtiff writes its TIFFs, zlib compresses its .vti blocks,
# Teem checks the NRRDs it writes), plus the tool on broken files.
umbra_c_test(test_formats)
target_include_directories(test_formats PRIVATE ${TIFF_INCLUDE_DIR} ${TEEM_INCLUDE_DIR})
target_link_libraries(test_formats PRIVATE ${TIFF_LIBRARY} ${TEEM_LIBRARY} ZLIB::ZLIB PNG::PNG)
# The tool is run by the test, so it must be built first.
add_dependencies(test_formats umbra_tool)
set_tests_properties(test_formats PROPERTIES LABELS formats TIMEOUT ${UMBRA_TEST_TIMEOUT})
