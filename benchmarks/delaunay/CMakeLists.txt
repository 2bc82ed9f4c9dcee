pelt_add_benchmark(pelt_delaunay_bench SOURCES delaunay_bench.cpp PEERS cgal)
