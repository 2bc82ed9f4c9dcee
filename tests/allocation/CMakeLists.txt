# Every public stage allocates only through its context: this binary replaces
# global operator new with a counting one (so it is a suite of its own).
pelt_add_test_suite(pelt_allocation_tests SOURCES allocation_test.cpp LABELS core)
