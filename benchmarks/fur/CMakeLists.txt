pelt_add_benchmark(pelt_fur_bench SOURCES fur_bench.cpp)
