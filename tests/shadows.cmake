umbra_c_test(test_shadows)
