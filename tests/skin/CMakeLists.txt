# towel
pelt_add_test_suite(pelt_skin_towel_tests SOURCES warm_towel_test.cpp lips_test.cpp initial_skin_test.cpp LABELS skin)
# remeshing a fitted skin
pelt_add_test_suite(pelt_skin_remesh_tests SOURCES remesh_skin_test.cpp towel_remesh_test.cpp LABELS skin)
pelt_add_test_suite(pelt_skin_face_tests SOURCES eyes_test.cpp mouth_test.cpp LABELS skin)
pelt_add_test_suite(pelt_skin_bottom_up_tests SOURCES bottom_up_test.cpp topology_rules_test.cpp mirror_stitch_test.cpp
                    LABELS skin)
pelt_add_test_suite(pelt_skin_uv_atlas_tests SOURCES uv_atlas_test.cpp LABELS skin)
