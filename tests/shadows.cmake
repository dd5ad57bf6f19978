umbra_c_test(test_shadows)
umbra_c_test(test_bands)
umbra_c_test(test_gradient_opacity)
