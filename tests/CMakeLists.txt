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
foreach(group core shadows readers formats fuzz viewer)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${group}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${group}.cmake)
  endif()
endforeach()

# The layers of docs/ARCHITECTURE.md: no include goes upward, no circle.
add_test(NAME layout COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layout/check_layers.py ${PROJECT_SOURCE_DIR})
