pelt_add_test_suite(pelt_wrinkles_tests SOURCES strain_test.cpp furrows_test.cpp microstructure_test.cpp runtime_test.cpp surface_furrows_test.cpp
                    LABELS wrinkles)
pelt_add_fuzzer(pelt_wrinkles_fuzz SOURCE wrinkles_fuzz.cpp SECONDS 20)
