pelt_add_test_suite(pelt_wrinkles_tests SOURCES strain_test.cpp furrows_test.cpp microstructure_test.cpp runtime_test.cpp
                    LABELS wrinkles)
