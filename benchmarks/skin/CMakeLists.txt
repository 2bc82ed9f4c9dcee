pelt_add_benchmark(pelt_skin_bench SOURCES skin_bench.cpp PEERS cgal)
