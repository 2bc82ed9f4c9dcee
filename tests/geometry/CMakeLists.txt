# bvh
pelt_add_test_suite(pelt_geometry_bvh_tests SOURCES bvh_test.cpp LABELS geometry)

# delaunay
pelt_add_test_suite(pelt_geometry_delaunay_tests SOURCES predicates_test.cpp delaunay_test.cpp LABELS geometry)
# the seed corpus holds inputs the fuzzer once failed on: every run replays them
pelt_add_fuzzer(pelt_delaunay_fuzz SOURCE delaunay_fuzz.cpp SECONDS 20 CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/delaunay_fuzz_corpus)

# spline
pelt_add_test_suite(pelt_geometry_spline_tests SOURCES spline_test.cpp uv_raster_test.cpp LABELS geometry)

# subdivision
pelt_add_test_suite(pelt_geometry_subdivision_tests SOURCES subdivision_test.cpp LABELS geometry)

# containment oracle and self-intersection guard (the warm towel's two reusable parts)
pelt_add_test_suite(pelt_geometry_guard_tests SOURCES containment_test.cpp self_intersection_test.cpp LABELS geometry)

# remesh
pelt_add_test_suite(pelt_geometry_remesh_tests SOURCES remesh_test.cpp LABELS geometry)
