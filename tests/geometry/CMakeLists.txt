# subdivision
pelt_add_test_suite(pelt_geometry_subdivision_tests SOURCES subdivision_test.cpp LABELS geometry)
# spline
pelt_add_test_suite(pelt_geometry_spline_tests SOURCES spline_test.cpp LABELS geometry)
# bvh
pelt_add_test_suite(pelt_geometry_bvh_tests SOURCES bvh_test.cpp LABELS geometry)
