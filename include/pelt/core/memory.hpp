// pelt/core/memory.hpp - the allocation hook.
//
// Every allocation pelt makes goes through a `pelt::allocator`: a table of two
// function pointers and a user pointer that an engine fills with its own heap.
// `pelt::vector<T>` is a std::vector whose allocator forwards to it, so results
// that pelt hands back live in the engine's memory.
#ifndef PELT_CORE_MEMORY_HPP
#define PELT_CORE_MEMORY_HPP

#include "pelt/core/config.hpp"

#include <cstddef>
#include <new>
#include <limits>
#include <type_traits>
#include <vector>

PELT_NAMESPACE_BEGIN

struct allocator {
    /// Return memory of at least `size` bytes aligned to `alignment`, or null.
    void* (*allocate)(std::size_t size, std::size_t alignment, void* user) = nullptr;
    /// Release memory returned by `allocate` with the same size and alignment.
    void (*deallocate)(void* pointer, std::size_t size, std::size_t alignment, void* user) = nullptr;
    void* user = nullptr;
};

namespace detail {
inline void* default_allocate(std::size_t size, std::size_t alignment, void*) {
    if (alignment <= __STDCPP_DEFAULT_NEW_ALIGNMENT__) return ::operator new(size, std::nothrow);
    return ::operator new(size, std::align_val_t(alignment), std::nothrow);
}
inline void default_deallocate(void* pointer, std::size_t, std::size_t alignment, void*) {
    if (alignment <= __STDCPP_DEFAULT_NEW_ALIGNMENT__)
        ::operator delete(pointer);
    else
        ::operator delete(pointer, std::align_val_t(alignment));
}
}  // namespace detail

/// The allocator used when none is given: global operator new (nothrow).
inline const allocator& default_allocator() noexcept {
    static const allocator instance{&detail::default_allocate, &detail::default_deallocate, nullptr};
    return instance;
}

/// A standard-library allocator that forwards to a `pelt::allocator`. It holds
/// a pointer to the table, which must outlive every container using it.
///
/// Without exceptions a failed allocation cannot unwind; the hook's null is
/// turned into a PELT_ASSERT. Stages that allocate large, input-dependent
/// amounts check sizes against their limits first and report
/// `errc::out_of_memory` as a status before asking for the memory.
///
/// The allocator travels with the contents: move and copy assignment and swap
/// propagate it, so `x = ctx.make_vector<T>()` leaves `x` allocating through
/// `ctx` (not through whatever `x` was constructed with), and a container's
/// memory always returns to the table it came from.
template <class T>
class allocator_ref {
public:
    using value_type = T;
    using propagate_on_container_copy_assignment = std::true_type;
    using propagate_on_container_move_assignment = std::true_type;
    using propagate_on_container_swap = std::true_type;
    using is_always_equal = std::false_type;

    allocator_ref() noexcept : table_(&default_allocator()) {}
    explicit allocator_ref(const allocator& table) noexcept : table_(&table) {}
    template <class U>
    allocator_ref(const allocator_ref<U>& other) noexcept : table_(other.table()) {}

    T* allocate(std::size_t n) {
        if (n > std::numeric_limits<std::size_t>::max() / sizeof(T)) {
            PELT_ASSERT(false, "allocation size overflows size_t");
            return nullptr;
        }
        void* p = table_->allocate(n * sizeof(T), alignof(T), table_->user);
        PELT_ASSERT(p != nullptr, "pelt allocation hook returned null");
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) noexcept {
        if (p) table_->deallocate(p, n * sizeof(T), alignof(T), table_->user);
    }

    const allocator* table() const noexcept { return table_; }

    template <class U>
    bool operator==(const allocator_ref<U>& other) const noexcept {
        return table_ == other.table();
    }
    template <class U>
    bool operator!=(const allocator_ref<U>& other) const noexcept {
        return table_ != other.table();
    }

private:
    const allocator* table_;
};

template <class T>
using vector = std::vector<T, allocator_ref<T>>;

PELT_NAMESPACE_END

#endif  // PELT_CORE_MEMORY_HPP
