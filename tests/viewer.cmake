# The interactive viewer (umbra view, issue 7) under a virtual X server
# (Xvfb), driven by xdotool and checked with ImageMagick: a non-blank
# window, a drag that changes it, a screenshot identical to umbra render's,
# a clean exit. Skipped (77) when umbra was built without SDL2 or the X
# tools are missing. With -DUMBRA_SANITIZE=ON it runs under ASan/LSan; the
# suppressions cover the leaks of SDL's and X11's own libraries only.
add_test(NAME test_viewer COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_viewer.sh
         $<TARGET_FILE:umbra_tool> ${UMBRA_HAVE_SDL2})
set_tests_properties(test_viewer PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${UMBRA_TEST_TIMEOUT} LABELS viewer)
if(UMBRA_SANITIZE)
  set_tests_properties(test_viewer PROPERTIES ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/viewer.lsan.supp:fast_unwind_on_malloc=0:print_suppressions=0")
endif()

# The viewer's arithmetic without a window or SDL2: the shortest numbers of
# its printed command, the TF strip's range and point insertion, the crop box, the
# 2D-TF panel (histogram, picking, dragging, adding and deleting widgets, its file).
add_executable(test_viewer_units test_viewer_units.c ${PROJECT_SOURCE_DIR}/tools/viewer/command.c
               ${PROJECT_SOURCE_DIR}/tools/viewer/strip.c ${PROJECT_SOURCE_DIR}/tools/viewer/cropbox.c
               ${PROJECT_SOURCE_DIR}/tools/viewer/tf2d_panel.c)
target_link_libraries(test_viewer_units PRIVATE umbra m)
target_include_directories(test_viewer_units PRIVATE ${PROJECT_SOURCE_DIR}/tools/viewer ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_viewer_units PRIVATE _POSIX_C_SOURCE=200809L)
add_test(NAME test_viewer_units COMMAND test_viewer_units)
set_tests_properties(test_viewer_units PROPERTIES LABELS viewer)
