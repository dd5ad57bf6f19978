# The examples (README.md here): built against the in-tree shared library,
# as a program outside the project would be against the installed one.
foreach(example render_file turntable)
  add_executable(example_${example} ${example}.c)
  set_target_properties(example_${example} PROPERTIES OUTPUT_NAME ${example})
  target_link_libraries(example_${example} PRIVATE umbra_shared m)
endforeach()
# (The DICOM reader is found from the build tree by the library.)
add_dependencies(example_render_file umbra_dicom_reader)

if(BUILD_TESTING)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/out)
  set(check ${CMAKE_CURRENT_SOURCE_DIR}/check_png.py)
  add_test(NAME example_render_file COMMAND sh -c
           "rm -f \"$1\" && \"$0\" \"$2\" \"$1\" gray 96 && python3 \"$3\" \"$1\""
           $<TARGET_FILE:example_render_file> ${out}/render_file.png
           ${PROJECT_SOURCE_DIR}/../shared/data/bonsai/bonsai.vti ${check})
  add_test(NAME example_turntable COMMAND sh -c
           "rm -f \"$1\"*.png && \"$0\" \"$1\" 4 64 && python3 \"$2\" \"$1\"000.png \"$1\"001.png \"$1\"002.png \"$1\"003.png && ! test -e \"$1\"004.png"
           $<TARGET_FILE:example_turntable> ${out}/turntable_ ${check})
  set_tests_properties(example_render_file example_turntable PROPERTIES LABELS examples TIMEOUT 300)
  # Install to a temporary prefix, build the examples against the installed
  # library with pkg-config and with find_package(umbra), run them. (Not in
  # sanitizer builds: a program compiled without the sanitizer cannot load
  # an instrumented library.)
  if(NOT (UMBRA_SANITIZE OR UMBRA_TSAN OR UMBRA_FUZZ))
    add_test(NAME example_installed COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_installed.sh
             ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}/../shared/data)
    set_tests_properties(example_installed PROPERTIES LABELS examples TIMEOUT 300)
  endif()
  file(MAKE_DIRECTORY ${out})
endif()
