# towel
pelt_add_test_suite(pelt_skin_towel_tests SOURCES warm_towel_test.cpp lips_test.cpp initial_skin_test.cpp LABELS skin)
