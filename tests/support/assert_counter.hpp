// Counts pelt assertions instead of aborting, for tests that check a
// precondition is asserted.
#ifndef PELT_TESTS_ASSERT_COUNTER_HPP
#define PELT_TESTS_ASSERT_COUNTER_HPP

#include "pelt/core/config.hpp"

namespace pelt_test {

class assert_counter {
public:
    assert_counter() : previous_(pelt::set_assert_handler(&count)) { counter() = 0; }
    ~assert_counter() { pelt::set_assert_handler(previous_); }
    assert_counter(const assert_counter&) = delete;
    assert_counter& operator=(const assert_counter&) = delete;
    int count_seen() const { return counter(); }

private:
    static int& counter() {
        static int n = 0;
        return n;
    }
    static void count(const char*, const char*, const char*, int) { ++counter(); }
    pelt::assert_handler previous_;
};

}  // namespace pelt_test

#endif
