umbra_c_test(test_sampling)
target_link_options(test_sampling PRIVATE -Wl,--wrap=pthread_create)   # counts the loader's threads
umbra_c_test(test_render)
umbra_c_test(test_tf)
add_test(NAME test_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh $<TARGET_FILE:umbra_tool>)
umbra_c_test(test_tf_slicer)
umbra_c_test(test_extreme)
