pelt_add_test_suite(pelt_fur_tests SOURCES shells_test.cpp opacity_test.cpp fins_test.cpp regions_test.cpp LABELS fur)
