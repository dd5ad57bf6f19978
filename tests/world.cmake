# World space (issue #22 item 1): one phantom stored as NRRD (LPS, and with
# a flipped axis), MetaImage (flipping TransformMatrix), NIfTI (RAS, oblique
# qform) and DICOM (written by GDCM) renders to the same image from every
# named view; the tool's info and convert name and keep the space (Teem
# reads the converted files back).
add_executable(world_dicom_writer world/dicom_writer.cpp)
target_include_directories(world_dicom_writer PRIVATE ${GDCM_INCLUDE_DIR})
target_link_libraries(world_dicom_writer PRIVATE ${GDCM_MSFF_LIBRARY} ${GDCM_DSED_LIBRARY} ${GDCM_COMMON_LIBRARY})
umbra_c_test(test_world)
target_include_directories(test_world PRIVATE ${TEEM_INCLUDE_DIR} ${NIFTI_INCLUDE_DIR})
target_link_libraries(test_world PRIVATE ${TEEM_LIBRARY} ${NIFTI_LIBRARY})
target_compile_definitions(test_world PRIVATE WORLD_DICOM_WRITER="$<TARGET_FILE:world_dicom_writer>")
add_dependencies(test_world umbra_tool world_dicom_writer umbra_dicom_reader)
set_tests_properties(test_world PROPERTIES LABELS world TIMEOUT ${UMBRA_TEST_TIMEOUT})
