umbra_c_test(test_sampling)
target_link_options(test_sampling PRIVATE -Wl,--wrap=pthread_create)   # counts the loader's threads
umbra_c_test(test_render)
umbra_c_test(test_api)
# The vector code against the scalar code, one width per test: a width this
# CPU cannot run is reported as skipped, never as passed.
foreach(width avx2 avx512)
  add_test(NAME test_simd_${width} COMMAND test_render --simd ${width})
  set_tests_properties(test_simd_${width} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
umbra_c_test(test_tf)
umbra_c_test(test_defaults)
add_test(NAME test_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:umbra_tool>)
umbra_c_test(test_tf_slicer)
umbra_c_test(test_labels)
target_link_libraries(test_labels PRIVATE ZLIB::ZLIB)
umbra_c_test(test_extreme)
umbra_c_test(test_jitter)
umbra_c_test(test_marker)
