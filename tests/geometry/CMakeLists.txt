# bvh
pelt_add_test_suite(pelt_geometry_bvh_tests SOURCES bvh_test.cpp LABELS geometry)
