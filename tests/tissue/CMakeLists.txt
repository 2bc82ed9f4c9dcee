pelt_add_test_suite(pelt_tissue_tests SOURCES muscle_test.cpp membrane_test.cpp action_units_test.cpp tissue_model_test.cpp
                    aged_shape_test.cpp
                    LABELS tissue)
pelt_add_fuzzer(pelt_tissue_fuzz SOURCE tissue_fuzz.cpp SECONDS 20)
