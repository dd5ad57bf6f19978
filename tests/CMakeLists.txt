# Tests. Data tests read ../shared/data beside the checkout, in place.
get_filename_component(UMBRA_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

function(umbra_c_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE umbra m)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE
    UMBRA_SHARED_DATA="${UMBRA_SHARED_DATA}" UMBRA_TOOL="$<TARGET_FILE:umbra_tool>"
    _POSIX_C_SOURCE=200809L)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

# Sanitizer builds run several times slower (and the readers' leak
# suppressions need slow, full stack unwinding): give tests more time there.
if(UMBRA_SANITIZE OR UMBRA_TSAN)
  set(UMBRA_TEST_TIMEOUT 1500)
else()
  set(UMBRA_TEST_TIMEOUT 300)
endif()

# Each group of tests lives in its own file.
foreach(group core shadows readers formats fuzz viewer world mpi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${group}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${group}.cmake)
  endif()
endforeach()

# The command line against hostile inputs (tests/cli): where outputs may go,
# numbers read whole and range-checked, signals during a write, memory
# limits. Each is also run by hand: sh tests/cli/test_outputs.sh build/umbra.
set(UMBRA_CLI_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/cli)
add_test(NAME cli_outputs COMMAND sh ${UMBRA_CLI_TESTS}/test_outputs.sh $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_numbers COMMAND sh ${UMBRA_CLI_TESTS}/test_numbers.sh $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_small COMMAND sh ${UMBRA_CLI_TESTS}/test_small.sh $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_defaults COMMAND sh ${UMBRA_CLI_TESTS}/test_defaults.sh $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_animate COMMAND sh ${UMBRA_CLI_TESTS}/test_animate.sh $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_labels COMMAND sh ${UMBRA_CLI_TESTS}/test_labels_cli.sh $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_channels COMMAND sh ${UMBRA_CLI_TESTS}/test_channels_cli.sh $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_signals COMMAND python3 ${UMBRA_CLI_TESTS}/test_signals.py $<TARGET_FILE:umbra_tool>)
add_test(NAME cli_memlimit COMMAND sh ${UMBRA_CLI_TESTS}/test_memlimit.sh $<TARGET_FILE:umbra_tool>
         $<OR:$<BOOL:${UMBRA_SANITIZE}>,$<BOOL:${UMBRA_TSAN}>>)
add_executable(test_cgroup cli/test_cgroup.c)
target_link_libraries(test_cgroup PRIVATE umbra m)
target_include_directories(test_cgroup PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_cgroup PRIVATE _POSIX_C_SOURCE=200809L)
add_test(NAME cli_cgroup COMMAND test_cgroup)
set_tests_properties(cli_outputs cli_numbers cli_small cli_signals cli_memlimit cli_cgroup PROPERTIES
                     LABELS cli TIMEOUT ${UMBRA_TEST_TIMEOUT})
set_tests_properties(cli_memlimit PROPERTIES SKIP_RETURN_CODE 77)

# The layers of docs/ARCHITECTURE.md: no include goes upward, no circle.
add_test(NAME layout COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layers.py ${PROJECT_SOURCE_DIR})
