# Hostile input (issue 6): the fuzz targets of fuzz/ replayed over their
# seed corpus (generated into the build tree by fuzz/make_corpus.py) and
# their regression inputs (fuzz/regressions/<target>/, committed), with
# whatever compiler builds the project; the libFuzzer binaries themselves
# with -DUMBRA_FUZZ=ON (clang; see fuzz/README.md). Also the malformed-file
# corpus of tests/bad/ through the tool, and the ThreadSanitizer renderer
# test (test_tsan, meant for -DUMBRA_TSAN=ON builds; it passes in any build).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(UMBRA_FUZZ_DIR ${PROJECT_SOURCE_DIR}/fuzz)
set(UMBRA_FUZZ_CORPUS ${CMAKE_BINARY_DIR}/fuzz/corpus)
set(UMBRA_FUZZ_TARGETS raw nrrd mhd nifti vti vtk dicom tiff vvd dat tf scene cli)

add_custom_command(OUTPUT ${UMBRA_FUZZ_CORPUS}/.stamp
  COMMAND ${Python3_EXECUTABLE} ${UMBRA_FUZZ_DIR}/make_corpus.py ${UMBRA_FUZZ_CORPUS}
  COMMAND ${CMAKE_COMMAND} -E touch ${UMBRA_FUZZ_CORPUS}/.stamp
  DEPENDS ${UMBRA_FUZZ_DIR}/make_corpus.py
  COMMENT "Generating the fuzz seed corpus")
add_custom_target(umbra_fuzz_corpus ALL DEPENDS ${UMBRA_FUZZ_CORPUS}/.stamp)

function(umbra_fuzz_target target t)
  if(t STREQUAL "dicom")
    set(main ${UMBRA_FUZZ_DIR}/fuzz_dicom.cpp)
  else()
    set(main ${UMBRA_FUZZ_DIR}/fuzz_${t}.c)
  endif()
  target_sources(${target} PRIVATE ${main} ${UMBRA_FUZZ_DIR}/fuzz_common.c)
  if(t STREQUAL "cli" OR t STREQUAL "scene")
    # The programs' parser and scene files (tools/cli).
    target_link_libraries(${target} PRIVATE umbra_cli)
  endif()
  if(t STREQUAL "dicom")
    target_link_libraries(${target} PRIVATE ${GDCM_MSFF_LIBRARY} ${GDCM_DSED_LIBRARY} ${GDCM_COMMON_LIBRARY})
  endif()
  target_include_directories(${target} PRIVATE ${UMBRA_FUZZ_DIR} ${PROJECT_SOURCE_DIR}/src
                             ${PROJECT_SOURCE_DIR}/tools ${CJSON_INCLUDE_DIR} ${GDCM_INCLUDE_DIR})
  target_compile_definitions(${target} PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(${target} PRIVATE umbra ZLIB::ZLIB m)
endfunction()

foreach(t ${UMBRA_FUZZ_TARGETS})
  add_executable(fuzz_replay_${t} ${UMBRA_FUZZ_DIR}/replay.c)
  umbra_fuzz_target(fuzz_replay_${t} ${t})
  add_dependencies(fuzz_replay_${t} umbra_fuzz_corpus)
  add_test(NAME fuzz_${t} COMMAND fuzz_replay_${t} ${UMBRA_FUZZ_CORPUS}/${t} ${UMBRA_FUZZ_DIR}/regressions/${t})
  set_tests_properties(fuzz_${t} PROPERTIES LABELS fuzz TIMEOUT ${UMBRA_TEST_TIMEOUT})
  if(UMBRA_FUZZ)
    add_executable(fuzz_${t})
    umbra_fuzz_target(fuzz_${t} ${t})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_${t} umbra_fuzz_corpus)  # run.sh reads the seeds
    set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    # The structure-aware mutator (fuzz/mutator.c) for the text headers,
    # with the way each one writes a field.
    set(dialect "")
    if(t STREQUAL "nrrd" OR t STREQUAL "dat")
      set(dialect D_COLON)
    elseif(t STREQUAL "mhd")
      set(dialect D_EQUALS)
    elseif(t STREQUAL "vtk")
      set(dialect D_SPACE)
    elseif(t STREQUAL "vvd" OR t STREQUAL "vti")
      set(dialect D_XML)
    endif()
    if(dialect)
      target_sources(fuzz_${t} PRIVATE ${UMBRA_FUZZ_DIR}/mutator.c)
      target_compile_definitions(fuzz_${t} PRIVATE FUZZ_DIALECT=${dialect})
    endif()
  endif()
endforeach()
if(UMBRA_SANITIZE OR UMBRA_FUZZ)
  # Teem's own leaks (see fuzz/lsan.supp).
  foreach(t nrrd)
    set_tests_properties(fuzz_${t} PROPERTIES ENVIRONMENT
      "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/fuzz/lsan.supp:fast_unwind_on_malloc=0:print_suppressions=0")
  endforeach()
endif()

# The malformed-file corpus (tests/bad/make_bad.py): every case through the tool.
add_test(NAME bad_inputs COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/bad/make_bad.py
         --check $<TARGET_FILE:umbra_tool> ${CMAKE_CURRENT_BINARY_DIR}/bad)
set_tests_properties(bad_inputs PROPERTIES LABELS bad TIMEOUT 600)
if(UMBRA_SANITIZE)
  set_tests_properties(bad_inputs PROPERTIES ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/fuzz/lsan.supp:fast_unwind_on_malloc=0:print_suppressions=0")
endif()

# The same corpus in-process (no process per case: the fast form for the
# sanitizer builds, see .ci/run).
add_executable(bad_load bad/bad_load.c)
target_link_libraries(bad_load PRIVATE umbra_cli umbra)
target_include_directories(bad_load PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(bad_load PRIVATE _POSIX_C_SOURCE=200809L)
add_test(NAME bad_load COMMAND sh -c "'${Python3_EXECUTABLE}' '${CMAKE_CURRENT_SOURCE_DIR}/bad/make_bad.py' '${CMAKE_CURRENT_BINARY_DIR}/bad-lib' >/dev/null && '$<TARGET_FILE:bad_load>' '${CMAKE_CURRENT_BINARY_DIR}/bad-lib'")
set_tests_properties(bad_load PROPERTIES LABELS bad TIMEOUT ${UMBRA_TEST_TIMEOUT})
if(UMBRA_SANITIZE)
  set_tests_properties(bad_load PROPERTIES ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/fuzz/lsan.supp:fast_unwind_on_malloc=0:print_suppressions=0")
endif()

# The threaded renderers, for ThreadSanitizer (label tsan).
umbra_c_test(test_tsan)
set_tests_properties(test_tsan PROPERTIES LABELS tsan TIMEOUT 600)
