// pelt/core/name.hpp - short names of parts, regions and recipe entries.
//
// A `pelt::name_string` holds up to `name_string::capacity` characters in
// place: copying, assigning and comparing names never allocates, so anatomy,
// recipes and skins carry their names without going around the context's
// allocator (a std::string longer than its small buffer would reach the
// global heap). A longer input is cut and remembered as truncated;
// validate(anatomy) and the recipe readers report it as an error naming it.
//
// Reads like a std::string_view (it converts to one), builds like a small
// string (append, push_back); converts to std::string (an owning copy).
#ifndef PELT_CORE_NAME_HPP
#define PELT_CORE_NAME_HPP

#include "pelt/core/config.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <type_traits>

PELT_NAMESPACE_BEGIN

class name_string {
    template <class S>
    struct is_string_like
        : std::integral_constant<bool, std::is_convertible<const S&, std::string_view>::value &&
                                           !std::is_convertible<const S&, const char*>::value &&
                                           !std::is_same<S, name_string>::value> {};

public:
    static constexpr std::size_t capacity = 63;

    name_string() noexcept { data_[0] = '\0'; }
    name_string(const char* s) noexcept { assign(s ? std::string_view(s) : std::string_view()); }
    /// Any string-like type (std::string, std::string_view, ...).
    template <class S, class = typename std::enable_if<is_string_like<S>::value>::type>
    name_string(const S& s) noexcept {
        assign(std::string_view(s));
    }

    name_string& assign(std::string_view s) noexcept {
        size_ = 0;
        truncated_ = false;
        return append(s);
    }
    name_string& append(std::string_view s) noexcept {
        std::size_t n = s.size();
        if (size_ + n > capacity) {
            n = capacity - size_;
            truncated_ = true;
        }
        if (n) std::memcpy(data_ + size_, s.data(), n);
        size_ = static_cast<std::uint8_t>(size_ + n);
        data_[size_] = '\0';
        return *this;
    }
    /// Appends the decimal digits of `v`.
    name_string& append_number(unsigned long long v) noexcept {
        char digits[24];
        std::size_t n = 0;
        do {
            digits[sizeof(digits) - 1 - n++] = static_cast<char>('0' + v % 10);
            v /= 10;
        } while (v && n < sizeof(digits));
        return append(std::string_view(digits + sizeof(digits) - n, n));
    }
    name_string& push_back(char c) noexcept { return append(std::string_view(&c, 1)); }
    name_string& operator+=(std::string_view s) noexcept { return append(s); }
    name_string& operator+=(char c) noexcept { return push_back(c); }
    void clear() noexcept {
        size_ = 0;
        truncated_ = false;
        data_[0] = '\0';
    }

    const char* c_str() const noexcept { return data_; }
    const char* data() const noexcept { return data_; }
    std::size_t size() const noexcept { return size_; }
    std::size_t length() const noexcept { return size_; }
    bool empty() const noexcept { return size_ == 0; }
    /// True when an assignment or append did not fit and was cut.
    bool truncated() const noexcept { return truncated_; }
    char operator[](std::size_t i) const noexcept { return data_[i]; }
    const char* begin() const noexcept { return data_; }
    const char* end() const noexcept { return data_ + size_; }

    std::string_view view() const noexcept { return std::string_view(data_, size_); }
    operator std::string_view() const noexcept { return view(); }
    /// An owning copy in any string type built from (pointer, length), e.g.
    /// std::string (which this header does not include).
    template <class String,
              class = typename std::enable_if<std::is_constructible<String, const char*, std::size_t>::value &&
                                              !std::is_same<String, std::string_view>::value>::type>
    operator String() const {
        return String(data_, size_);
    }

    friend bool operator==(const name_string& a, const name_string& b) noexcept { return a.view() == b.view(); }
    friend bool operator!=(const name_string& a, const name_string& b) noexcept { return a.view() != b.view(); }
    friend bool operator<(const name_string& a, const name_string& b) noexcept { return a.view() < b.view(); }
    // Any string-like type, compared as a view (exact matches, so a
    // std::string on either side is not ambiguous with the conversions).
    template <class S, class = typename std::enable_if<is_string_like<S>::value>::type>
    friend bool operator==(const name_string& a, const S& b) noexcept {
        return a.view() == std::string_view(b);
    }
    template <class S, class = typename std::enable_if<is_string_like<S>::value>::type>
    friend bool operator!=(const name_string& a, const S& b) noexcept {
        return a.view() != std::string_view(b);
    }
    template <class S, class = typename std::enable_if<is_string_like<S>::value>::type>
    friend bool operator==(const S& a, const name_string& b) noexcept {
        return std::string_view(a) == b.view();
    }
    template <class S, class = typename std::enable_if<is_string_like<S>::value>::type>
    friend bool operator!=(const S& a, const name_string& b) noexcept {
        return std::string_view(a) != b.view();
    }
    friend bool operator==(const name_string& a, const char* b) noexcept { return a.view() == std::string_view(b); }
    friend bool operator!=(const name_string& a, const char* b) noexcept { return a.view() != std::string_view(b); }
    friend bool operator==(const char* a, const name_string& b) noexcept { return std::string_view(a) == b.view(); }
    friend bool operator!=(const char* a, const name_string& b) noexcept { return std::string_view(a) != b.view(); }

private:
    char data_[capacity + 1];
    std::uint8_t size_ = 0;
    bool truncated_ = false;
};

PELT_NAMESPACE_END

#endif  // PELT_CORE_NAME_HPP
