umbra_c_test(test_shadows)
umbra_c_test(test_bands)
