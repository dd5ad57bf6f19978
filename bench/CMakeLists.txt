# The benchmark suite (see README.md). Its inputs are generated in memory;
# only the optional B4 reads a real dataset from ../shared/data, in place.
get_filename_component(UMBRA_BENCH_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

add_executable(umbra_bench bench.c roofline_avx2.c roofline_avx512.c)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set_source_files_properties(roofline_avx2.c PROPERTIES COMPILE_OPTIONS "-mavx2;-mno-fma;-ffp-contract=off")
  set_source_files_properties(roofline_avx512.c PROPERTIES COMPILE_OPTIONS "-mavx512f;-mno-fma;-ffp-contract=off")
endif()
target_link_libraries(umbra_bench PRIVATE umbra m)
# The roofline microbenchmark calls the renderers' internal sampler.
target_include_directories(umbra_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(umbra_bench PRIVATE
  _POSIX_C_SOURCE=200809L
  UMBRA_SHARED_DATA="${UMBRA_BENCH_SHARED_DATA}"
  UMBRA_BENCH_BUILD="$<IF:$<BOOL:$<CONFIG>>,$<CONFIG>,none>"
  UMBRA_BENCH_TOOL="$<TARGET_FILE:umbra_tool>")
add_dependencies(umbra_bench umbra_tool)   # the cli scene runs it

# Smoke test: the bench compiles and runs. Timings are printed, never asserted.
# (add_test is a no-op unless testing is enabled, as include(CTest) does.)
add_test(NAME bench_smoke COMMAND umbra_bench --quick --scenes B1,B2,B3,pairs --runs 1)
set_tests_properties(bench_smoke PROPERTIES TIMEOUT 120)

# An experiment (see the file): bricked vs linear volume reads with the
# kernels' gather pattern. Needs AVX-512F to run; never run by CTest, and
# built only on request.
option(UMBRA_BENCH_EXPERIMENTS "Build the bench's experiments (bench/brick_layout.c)" OFF)
if(UMBRA_BENCH_EXPERIMENTS AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  add_executable(umbra_brick_layout brick_layout.c)
  target_compile_options(umbra_brick_layout PRIVATE -mavx512f)
  target_compile_definitions(umbra_brick_layout PRIVATE _POSIX_C_SOURCE=200809L)
endif()
