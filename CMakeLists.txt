cmake_minimum_required(VERSION 3.16)
project(umbra VERSION 0.1.0 LANGUAGES C)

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
if(UMBRA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
find_path(CJSON_INCLUDE_DIR cjson/cJSON.h REQUIRED)
find_library(CJSON_LIBRARY cjson REQUIRED)
find_path(TEEM_INCLUDE_DIR teem/nrrd.h REQUIRED)
find_library(TEEM_LIBRARY teem REQUIRED)

add_library(umbra STATIC
  src/util.c src/volume.c src/sampler.c src/tf.c src/tf_presets.c
  src/classify.c src/camera.c src/shade.c src/parallel.c
  src/render.c src/render_ray.c src/render_slice.c src/light_volume.c
  src/image.c src/demo.c
  src/io/load.c src/io/raw.c src/io/nrrd.c src/io/mhd.c)
target_include_directories(umbra PUBLIC include PRIVATE src ${CJSON_INCLUDE_DIR} ${TEEM_INCLUDE_DIR})
target_link_libraries(umbra PRIVATE PNG::PNG ZLIB::ZLIB ${CJSON_LIBRARY} ${TEEM_LIBRARY}
                      PUBLIC Threads::Threads m)
target_compile_definitions(umbra PRIVATE _FILE_OFFSET_BITS=64 _POSIX_C_SOURCE=200809L)

add_executable(umbra_tool tools/umbra.c)
set_target_properties(umbra_tool PROPERTIES OUTPUT_NAME umbra)
target_link_libraries(umbra_tool PRIVATE umbra)
target_compile_definitions(umbra_tool PRIVATE _POSIX_C_SOURCE=200809L)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
