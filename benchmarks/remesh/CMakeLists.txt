# remesh: pelt::remesh against CGAL isotropic_remeshing on the same inputs.
pelt_add_benchmark(pelt_remesh_bench SOURCES remesh_bench.cpp PEERS cgal)
