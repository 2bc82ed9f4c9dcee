// pelt/core/status.hpp - the exception-free error model.
//
// Data errors (bad input meshes, malformed files, unreachable thresholds) are
// values: `pelt::status` carries a code and a message a person can act on,
// `pelt::result<T>` carries either a T or a status, with std::expected-like
// member names. A status owns a fixed-size message buffer, so reporting an
// error never allocates.
#ifndef PELT_CORE_STATUS_HPP
#define PELT_CORE_STATUS_HPP

#include "pelt/core/config.hpp"

#include <cstdarg>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

PELT_NAMESPACE_BEGIN

enum class errc : std::uint8_t {
    ok = 0,
    invalid_argument,   ///< a parameter is out of its documented range
    invalid_mesh,       ///< NaN/Inf positions, indices out of range, bad strides, empty meshes
    degenerate_input,   ///< collinear points, zero-area input, nothing to work with
    out_of_memory,      ///< the allocation hook returned null, or a size limit was hit
    io_error,           ///< a file could not be opened, read or written
    parse_error,        ///< a file or recipe is malformed
    not_converged,      ///< an iterative stage hit its iteration cap
    unsupported,        ///< a valid request pelt does not implement
};

/// A short stable name for a code, e.g. "invalid_mesh".
constexpr const char* errc_name(errc code) noexcept {
    switch (code) {
        case errc::ok: return "ok";
        case errc::invalid_argument: return "invalid_argument";
        case errc::invalid_mesh: return "invalid_mesh";
        case errc::degenerate_input: return "degenerate_input";
        case errc::out_of_memory: return "out_of_memory";
        case errc::io_error: return "io_error";
        case errc::parse_error: return "parse_error";
        case errc::not_converged: return "not_converged";
        case errc::unsupported: return "unsupported";
    }
    return "unknown";
}

class [[nodiscard]] status {
public:
    status() noexcept { message_[0] = '\0'; }

    static status success() noexcept { return status(); }

    /// printf-style message; truncated to PELT_STATUS_MESSAGE_CAPACITY - 1 bytes.
#if defined(__GNUC__) || defined(__clang__)
    __attribute__((format(printf, 2, 3)))
#endif
    static status error(errc code, const char* format, ...) noexcept {
        status s;
        s.code_ = code;
        std::va_list args;
        va_start(args, format);
        std::vsnprintf(s.message_, sizeof(s.message_), format, args);
        va_end(args);
        return s;
    }

    bool ok() const noexcept { return code_ == errc::ok; }
    explicit operator bool() const noexcept { return ok(); }
    errc code() const noexcept { return code_; }
    const char* message() const noexcept { return message_; }

    /// Prefix the message with context, e.g. "reading anatomy.glb: ".
    status& prepend(const char* prefix) noexcept {
        const std::size_t cap = sizeof(message_) - 1;
        std::size_t p = std::strlen(prefix);
        if (p > cap) p = cap;
        std::size_t m = std::strlen(message_);
        if (p + m > cap) m = cap - p;
        std::memmove(message_ + p, message_, m);
        std::memcpy(message_, prefix, p);
        message_[p + m] = '\0';
        return *this;
    }

private:
    errc code_ = errc::ok;
    char message_[PELT_STATUS_MESSAGE_CAPACITY];
};

/// Either a value or an error status. `has_value()`, `value()`, `error()`,
/// `operator*`, `operator->`, `value_or()` behave as std::expected's do,
/// except that accessing the value of an error is a PELT_ASSERT, not a throw.
template <class T>
class [[nodiscard]] result {
    static_assert(!std::is_reference<T>::value, "result<T&> is not supported");

public:
    using value_type = T;

    result(const T& value) : has_(true) { ::new (static_cast<void*>(&storage_)) T(value); }
    result(T&& value) noexcept(std::is_nothrow_move_constructible<T>::value) : has_(true) {
        ::new (static_cast<void*>(&storage_)) T(std::move(value));
    }
    result(status error) noexcept : error_(error) {
        PELT_ASSERT(!error_.ok(), "a result must be built from a value or from a failed status");
        if (error_.ok()) error_ = status::error(errc::invalid_argument, "result built from an ok status");
    }
    result(const result& other) : has_(other.has_), error_(other.error_) {
        if (has_) ::new (static_cast<void*>(&storage_)) T(*other);
    }
    result(result&& other) noexcept(std::is_nothrow_move_constructible<T>::value)
        : has_(other.has_), error_(other.error_) {
        if (has_) ::new (static_cast<void*>(&storage_)) T(std::move(*other));
    }
    result& operator=(const result& other) {
        if (this != &other) {
            reset();
            has_ = other.has_;
            error_ = other.error_;
            if (has_) ::new (static_cast<void*>(&storage_)) T(*other);
        }
        return *this;
    }
    result& operator=(result&& other) noexcept(std::is_nothrow_move_constructible<T>::value) {
        if (this != &other) {
            reset();
            has_ = other.has_;
            error_ = other.error_;
            if (has_) ::new (static_cast<void*>(&storage_)) T(std::move(*other));
        }
        return *this;
    }
    ~result() { reset(); }

    bool has_value() const noexcept { return has_; }
    explicit operator bool() const noexcept { return has_; }

    T& value() & {
        PELT_ASSERT(has_, "result::value() called on an error");
        return *ptr();
    }
    const T& value() const& {
        PELT_ASSERT(has_, "result::value() called on an error");
        return *ptr();
    }
    T&& value() && {
        PELT_ASSERT(has_, "result::value() called on an error");
        return std::move(*ptr());
    }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T&& operator*() && { return std::move(*this).value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

    template <class U>
    T value_or(U&& fallback) const& {
        return has_ ? *ptr() : static_cast<T>(std::forward<U>(fallback));
    }

    /// The error; an ok status when the result holds a value.
    const status& error() const noexcept { return error_; }

private:
    T* ptr() noexcept { return std::launder(reinterpret_cast<T*>(&storage_)); }
    const T* ptr() const noexcept { return std::launder(reinterpret_cast<const T*>(&storage_)); }
    void reset() noexcept {
        if (has_) ptr()->~T();
        has_ = false;
    }

    typename std::aligned_storage<sizeof(T), alignof(T)>::type storage_;
    bool has_ = false;
    status error_;
};

PELT_NAMESPACE_END

/// Return early from a function returning status or result<T> when `expr`
/// (a status) failed.
#define PELT_TRY(expr)                                    \
    do {                                                  \
        ::pelt::status pelt_try_status_ = (expr);         \
        if (PELT_UNLIKELY(!pelt_try_status_.ok())) return pelt_try_status_; \
    } while (0)

#endif  // PELT_CORE_STATUS_HPP
