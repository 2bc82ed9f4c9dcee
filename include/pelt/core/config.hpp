// pelt/core/config.hpp - version, assertion hook, ABI namespace, user config.
//
// Every pelt header includes this one first. It defines nothing that
// allocates, and no global state: the assertion hook is a function pointer the
// engine may set through `set_assert_handler`, stored in a function-local
// static (a single pointer, constant-initialized, never touched by pelt code
// unless an assertion fires).
#ifndef PELT_CORE_CONFIG_HPP
#define PELT_CORE_CONFIG_HPP

#if defined(__has_include)
#if __has_include(<pelt_user_config.hpp>)
#include <pelt_user_config.hpp>
#endif
#endif

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#define PELT_VERSION_MAJOR 0
#define PELT_VERSION_MINOR 1
#define PELT_VERSION_PATCH 0
#define PELT_VERSION_STRING "0.1.0"

// Layout-changing configuration: every macro that changes the size or layout
// of a public type must enter the ABI tag below, so that two translation
// units built with different settings fail to link instead of corrupting
// memory.
//   PELT_STATUS_MESSAGE_CAPACITY  bytes kept for a status message (default 256)
#ifndef PELT_STATUS_MESSAGE_CAPACITY
#define PELT_STATUS_MESSAGE_CAPACITY 256
#endif

#define PELT_CONCAT_IMPL_(a, b) a##b
#define PELT_CONCAT_(a, b) PELT_CONCAT_IMPL_(a, b)
#define PELT_ABI_NAMESPACE                                                         \
    PELT_CONCAT_(PELT_CONCAT_(PELT_CONCAT_(v, PELT_VERSION_MAJOR), PELT_CONCAT_(_, PELT_VERSION_MINOR)), \
                 PELT_CONCAT_(_m, PELT_STATUS_MESSAGE_CAPACITY))

#define PELT_NAMESPACE_BEGIN \
    namespace pelt {         \
    inline namespace PELT_ABI_NAMESPACE {
#define PELT_NAMESPACE_END \
    }                      \
    }

#if defined(__GNUC__) || defined(__clang__)
#define PELT_LIKELY(x) __builtin_expect(!!(x), 1)
#define PELT_UNLIKELY(x) __builtin_expect(!!(x), 0)
#define PELT_FORCE_INLINE inline __attribute__((always_inline))
#else
#define PELT_LIKELY(x) (x)
#define PELT_UNLIKELY(x) (x)
#define PELT_FORCE_INLINE inline
#endif

PELT_NAMESPACE_BEGIN

/// Called when a programmer error is detected (a broken precondition, not bad
/// data: bad data is reported through `pelt::status`). The default handler
/// prints the message and aborts. Tests and engines install their own, e.g.
/// one that breaks into the debugger or records a test failure. A handler that
/// returns lets execution continue past the assertion.
using assert_handler = void (*)(const char* condition, const char* message, const char* file, int line);

namespace detail {
inline void default_assert_handler(const char* condition, const char* message, const char* file, int line) {
    std::fprintf(stderr, "%s:%d: pelt assertion failed: %s (%s)\n", file, line, message, condition);
    std::abort();
}
inline assert_handler& assert_handler_slot() noexcept {
    static assert_handler handler = &default_assert_handler;
    return handler;
}
}  // namespace detail

/// Replace the assertion handler; returns the previous one. Passing nullptr
/// restores the default.
inline assert_handler set_assert_handler(assert_handler handler) noexcept {
    assert_handler previous = detail::assert_handler_slot();
    detail::assert_handler_slot() = handler ? handler : &detail::default_assert_handler;
    return previous;
}

PELT_NAMESPACE_END

#ifndef PELT_ASSERT
#if defined(PELT_DISABLE_ASSERTS)
#define PELT_ASSERT(cond, msg) ((void)0)
#else
#define PELT_ASSERT(cond, msg)                                                     \
    (PELT_LIKELY(cond) ? (void)0                                                   \
                       : ::pelt::detail::assert_handler_slot()(#cond, (msg), __FILE__, __LINE__))
#endif
#endif

#endif  // PELT_CORE_CONFIG_HPP
