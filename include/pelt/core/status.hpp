// pelt/core/status.hpp - the exception-free error model.
//
// Data errors (bad input meshes, malformed files, unreachable thresholds) are
// values: `pelt::status` carries a code and a message a person can act on,
// `pelt::result<T>` carries either a T or a status, with std::expected-like
// member names. A status owns a fixed-size message buffer, so building and
// returning a status never allocates. A failed `result<T>` keeps its status in
// a block of its own so that the result stays as small as its value: that
// block comes from PELT_ERROR_ALLOCATE / PELT_ERROR_DEALLOCATE, global
// `operator new(std::nothrow)` / `operator delete` unless the engine defines
// both (before including pelt, or in pelt_user_config.hpp), e.g. to route
// them to its own heap. Only errors allocate; a result holding a value never
// does.
#ifndef PELT_CORE_STATUS_HPP
#define PELT_CORE_STATUS_HPP

#include "pelt/core/config.hpp"

#include <cstdarg>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

#if defined(PELT_ERROR_ALLOCATE) != defined(PELT_ERROR_DEALLOCATE)
#error "define both PELT_ERROR_ALLOCATE(size) and PELT_ERROR_DEALLOCATE(pointer, size), or neither"
#endif
#ifndef PELT_ERROR_ALLOCATE
#define PELT_ERROR_ALLOCATE(size) ::operator new((size), std::nothrow)
#define PELT_ERROR_DEALLOCATE(pointer, size) ::operator delete(pointer)
#endif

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
    constexpr status() noexcept : message_{} {}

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

    /// A success, as one constant (what `result::error()` returns for a value).
    static const status& ok_instance() noexcept;
    /// The status of a failed result whose message block could not be
    /// allocated: the code is kept, the message says what happened.
    static const status& lost_instance(errc code) noexcept;

private:
    static constexpr const char* lost_text = "(the error message was lost: no memory to keep it)";
    constexpr status(errc code, const char* text) noexcept : code_(code), message_{} {
        for (std::size_t i = 0; i + 1 < sizeof(message_) && text[i] != '\0'; ++i) message_[i] = text[i];
    }

    errc code_ = errc::ok;
    char message_[PELT_STATUS_MESSAGE_CAPACITY];
};

inline const status& status::ok_instance() noexcept {
    static constexpr status instance{};
    return instance;
}

inline const status& status::lost_instance(errc code) noexcept {
    static constexpr status lost[] = {
        status(errc::ok, ""),
        status(errc::invalid_argument, lost_text),
        status(errc::invalid_mesh, lost_text),
        status(errc::degenerate_input, lost_text),
        status(errc::out_of_memory, lost_text),
        status(errc::io_error, lost_text),
        status(errc::parse_error, lost_text),
        status(errc::not_converged, lost_text),
        status(errc::unsupported, lost_text),
    };
    const std::size_t i = static_cast<std::size_t>(code);
    return i < sizeof(lost) / sizeof(lost[0]) ? lost[i] : lost[static_cast<std::size_t>(errc::invalid_argument)];
}

namespace detail {
/// The block a failed result keeps its status in (see `result`).
inline status* new_error_block(const status& error) noexcept {
    void* memory = PELT_ERROR_ALLOCATE(sizeof(status));
    if (!memory) return nullptr;
    return ::new (memory) status(error);
}
inline void delete_error_block(status* block) noexcept {
    if (!block) return;
    block->~status();
    PELT_ERROR_DEALLOCATE(block, sizeof(status));
}
}  // namespace detail

/// Either a value or an error status. `has_value()`, `value()`, `error()`,
/// `operator*`, `operator->`, `value_or()` behave as std::expected's do,
/// except that accessing the value of an error is a PELT_ASSERT, not a throw.
///
/// A result is as small as its value allows (`sizeof(result<float>)` is 16
/// bytes): the value shares its storage with a pointer to the error's status,
/// which lives in a block of its own, allocated only when a result is built
/// from (or copied from) an error, through `PELT_ERROR_ALLOCATE` (global
/// `operator new(std::nothrow)` unless the engine defines it, see config.hpp).
/// If that block cannot be allocated the result still fails with the right
/// code, and its message says the original message was lost.
template <class T>
class [[nodiscard]] result {
    static_assert(!std::is_reference<T>::value, "result<T&> is not supported");

public:
    using value_type = T;

    result(const T& value) : code_(errc::ok) { ::new (static_cast<void*>(&storage_)) T(value); }
    result(T&& value) noexcept(std::is_nothrow_move_constructible<T>::value) : code_(errc::ok) {
        ::new (static_cast<void*>(&storage_)) T(std::move(value));
    }
    result(const status& error) noexcept { set_error(error); }
    result(const result& other) { copy_from(other); }
    result(result&& other) noexcept(std::is_nothrow_move_constructible<T>::value) { move_from(other); }
    result& operator=(const result& other) {
        if (this != &other) {
            reset();
            copy_from(other);
        }
        return *this;
    }
    result& operator=(result&& other) noexcept(std::is_nothrow_move_constructible<T>::value) {
        if (this != &other) {
            reset();
            move_from(other);
        }
        return *this;
    }
    ~result() { reset(); }

    bool has_value() const noexcept { return code_ == errc::ok; }
    explicit operator bool() const noexcept { return has_value(); }

    T& value() & {
        PELT_ASSERT(has_value(), "result::value() called on an error");
        return *ptr();
    }
    const T& value() const& {
        PELT_ASSERT(has_value(), "result::value() called on an error");
        return *ptr();
    }
    T&& value() && {
        PELT_ASSERT(has_value(), "result::value() called on an error");
        return std::move(*ptr());
    }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T&& operator*() && { return std::move(*this).value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

    template <class U>
    T value_or(U&& fallback) const& {
        return has_value() ? *ptr() : static_cast<T>(std::forward<U>(fallback));
    }

    /// The error; an ok status when the result holds a value.
    const status& error() const noexcept {
        if (has_value()) return status::ok_instance();
        if (error_) return *error_;
        return status::lost_instance(code_);
    }

private:
    T* ptr() noexcept { return std::launder(reinterpret_cast<T*>(&storage_)); }
    const T* ptr() const noexcept { return std::launder(reinterpret_cast<const T*>(&storage_)); }

    void set_error(const status& error) noexcept {
        PELT_ASSERT(!error.ok(), "a result must be built from a value or from a failed status");
        if (error.ok()) {
            code_ = errc::invalid_argument;
            error_ = detail::new_error_block(status::error(errc::invalid_argument, "result built from an ok status"));
        } else {
            code_ = error.code();
            error_ = detail::new_error_block(error);
        }
    }
    void copy_from(const result& other) {
        if (other.has_value()) {
            code_ = errc::ok;
            ::new (static_cast<void*>(&storage_)) T(*other.ptr());
        } else {
            code_ = other.code_;
            error_ = other.error_ ? detail::new_error_block(*other.error_) : nullptr;
        }
    }
    void move_from(result& other) noexcept(std::is_nothrow_move_constructible<T>::value) {
        if (other.has_value()) {
            code_ = errc::ok;
            ::new (static_cast<void*>(&storage_)) T(std::move(*other.ptr()));
        } else {
            code_ = other.code_;
            error_ = other.error_;
            other.error_ = nullptr;  // other stays an error; its message is now this one's
        }
    }
    void reset() noexcept {
        if (has_value())
            ptr()->~T();
        else
            detail::delete_error_block(error_);
        error_ = nullptr;
        code_ = errc::invalid_argument;
    }

    union {
        typename std::aligned_storage<sizeof(T), alignof(T)>::type storage_;
        status* error_ = nullptr;
    };
    errc code_ = errc::invalid_argument;  ///< errc::ok exactly when the result holds a value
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
