# The Python package umbra (python/umbra/) and its C extension _umbra,
# built into ${CMAKE_BINARY_DIR}/python/umbra so that
# PYTHONPATH=build/python finds it; setup.py (pip install .) builds this
# same target. The extension links the static libumbra and the command
# line's parser (its render options are the CLI's).
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_FOUND)
  if(UMBRA_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "UMBRA_PYTHON=ON but Python 3's headers were not found (install python3-dev)")
  endif()
  message(STATUS "Python 3 headers not found: the Python package is left out (install python3-dev)")
  return()
endif()
set(UMBRA_PYTHON_DIR "${CMAKE_BINARY_DIR}/python/umbra" CACHE PATH "where the built Python package goes")
Python3_add_library(umbra_python MODULE WITH_SOABI _umbra/module.c _umbra/volume.c _umbra/tf.c _umbra/render.c)
set_target_properties(umbra_python PROPERTIES OUTPUT_NAME _umbra LIBRARY_OUTPUT_DIRECTORY "${UMBRA_PYTHON_DIR}"
                      C_VISIBILITY_PRESET hidden)
target_link_libraries(umbra_python PRIVATE umbra_cli umbra)
target_compile_definitions(umbra_python PRIVATE _POSIX_C_SOURCE=200809L)
add_custom_command(OUTPUT "${UMBRA_PYTHON_DIR}/__init__.py"
                   COMMAND ${CMAKE_COMMAND} -E copy "${CMAKE_CURRENT_SOURCE_DIR}/umbra/__init__.py" "${UMBRA_PYTHON_DIR}/__init__.py"
                   DEPENDS umbra/__init__.py)
# The DICOM reader program (umbra reads DICOM in a child process) goes
# beside the module; __init__.py points UMBRA_DICOM_READER at it.
add_custom_command(OUTPUT "${UMBRA_PYTHON_DIR}/umbra_dicom_reader"
                   COMMAND ${CMAKE_COMMAND} -E copy "$<TARGET_FILE:umbra_dicom_reader>" "${UMBRA_PYTHON_DIR}/umbra_dicom_reader"
                   DEPENDS umbra_dicom_reader)
add_custom_target(umbra_python_files ALL DEPENDS "${UMBRA_PYTHON_DIR}/__init__.py" "${UMBRA_PYTHON_DIR}/umbra_dicom_reader")
add_dependencies(umbra_python umbra_python_files)
if(BUILD_TESTING)
  # pytest on the build tree; 77 (skipped, with the reason) when numpy or
  # pytest is missing (scripts/setup.sh installs both).
  add_test(NAME python COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/run.py
           ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python PROPERTIES SKIP_RETURN_CODE 77 LABELS python
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;UMBRA_DATA=${CMAKE_SOURCE_DIR}/../shared/data;UMBRA_BIN=${CMAKE_BINARY_DIR}")
endif()
