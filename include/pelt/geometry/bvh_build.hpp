// pelt/geometry/bvh_build.hpp - binned SAH construction of a binary BVH over
// primitive boxes, and bottom-up refit.
//
// Technique: binned surface-area heuristic (Wald 2007, "On fast construction
// of SAH-based bounding volume hierarchies"), all three axes binned at every
// node, partition in place. The top of the tree is built breadth-first until
// there are enough independent subtrees, which are then built through
// pelt::parallel_for into private node arrays and spliced in; the splits
// depend only on the input, so the tree is the same with or without a job
// system. Nodes are 32 bytes; the two children of an inner node are adjacent
// and always come after their parent, so a reverse sweep refits the tree.
//
// Cost: O(N log N) time (one binning pass and one partition pass per level);
// allocates the node array (about 2N / max_leaf_size nodes), a permutation of
// N indices and 32 bytes per primitive of scratch.
#ifndef PELT_GEOMETRY_BVH_BUILD_HPP
#define PELT_GEOMETRY_BVH_BUILD_HPP

#include "pelt/core/config.hpp"
#include "pelt/core/context.hpp"
#include "pelt/core/memory.hpp"
#include "pelt/core/status.hpp"

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2)
#include <emmintrin.h>
#define PELT_BVH_SSE2 1
#endif

PELT_NAMESPACE_BEGIN

struct bvh_build_options {
    std::uint32_t max_leaf_size = 4;  ///< primitives per leaf (1..64)
    std::uint32_t sah_bins = 16;      ///< bins per axis (2..64)
};

/// 32 bytes. Inner node: count == 0, children at index and index + 1.
/// Leaf: primitives [index, index + count) of the BVH's primitive order.
/// Node 0 is the root; when the root is an inner node, node 1 is padding
/// (never referenced) so that every child pair shares one 64-byte line.
struct alignas(32) bvh_node {
    float lo[3];
    std::uint32_t index;
    float hi[3];
    std::uint32_t count;

    bool leaf() const noexcept { return count != 0; }
};
static_assert(sizeof(bvh_node) == 32, "bvh_node is 32 bytes");

namespace detail {

struct bbox {
    glm::vec3 lo{std::numeric_limits<float>::max()};
    glm::vec3 hi{-std::numeric_limits<float>::max()};
    void grow(const glm::vec3& p) noexcept {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void grow(const bbox& b) noexcept {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    float half_area() const noexcept {
        const glm::vec3 e = hi - lo;
        if (e.x < 0.0f || e.y < 0.0f || e.z < 0.0f) return 0.0f;
        return e.x * e.y + e.y * e.z + e.z * e.x;
    }
};

inline void set_node_box(bvh_node& n, const bbox& b) noexcept {
    for (int k = 0; k < 3; ++k) {
        n.lo[k] = b.lo[k];
        n.hi[k] = b.hi[k];
    }
}

constexpr std::uint32_t max_bins = 64;
/// Deeper ranges become leaves, so traversal stacks of max_depth entries
/// never overflow.
constexpr std::uint32_t max_depth = 100;
constexpr std::uint32_t top_max_depth = 40;

// Four floats in one register where SSE2 exists (x86-64 always), plain
// arrays elsewhere; the build's inner loops are written against it.
#if defined(PELT_BVH_SSE2)
struct f4 {
    __m128 v;
    static f4 load(const float* p) noexcept { return {_mm_loadu_ps(p)}; }
    static f4 set(float x) noexcept { return {_mm_set1_ps(x)}; }
    static f4 set(float x, float y, float z, float w) noexcept { return {_mm_setr_ps(x, y, z, w)}; }
    void store(float* p) const noexcept { _mm_storeu_ps(p, v); }
    friend f4 operator+(f4 a, f4 b) noexcept { return {_mm_add_ps(a.v, b.v)}; }
    friend f4 operator-(f4 a, f4 b) noexcept { return {_mm_sub_ps(a.v, b.v)}; }
    friend f4 operator*(f4 a, f4 b) noexcept { return {_mm_mul_ps(a.v, b.v)}; }
    friend f4 vmin(f4 a, f4 b) noexcept { return {_mm_min_ps(a.v, b.v)}; }
    friend f4 vmax(f4 a, f4 b) noexcept { return {_mm_max_ps(a.v, b.v)}; }
    // Truncated to int32 lanes.
    void to_int(std::int32_t* out) const noexcept {
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm_cvttps_epi32(v));
    }
    // Bit k set when lane k of a < lane k of b.
    friend int less_mask(f4 a, f4 b) noexcept { return _mm_movemask_ps(_mm_cmplt_ps(a.v, b.v)); }
    // Lane masks (all ones / all zeros) and a blend on them.
    friend f4 cmp_ge(f4 a, f4 b) noexcept { return {_mm_cmpge_ps(a.v, b.v)}; }
    friend f4 cmp_le(f4 a, f4 b) noexcept { return {_mm_cmple_ps(a.v, b.v)}; }
    friend f4 operator&(f4 a, f4 b) noexcept { return {_mm_and_ps(a.v, b.v)}; }
    friend f4 select(f4 mask, f4 a, f4 b) noexcept {
        return {_mm_or_ps(_mm_and_ps(mask.v, a.v), _mm_andnot_ps(mask.v, b.v))};
    }
};
#else
struct f4 {
    float v[4];
    static f4 load(const float* p) noexcept { return {{p[0], p[1], p[2], p[3]}}; }
    static f4 set(float x) noexcept { return {{x, x, x, x}}; }
    static f4 set(float x, float y, float z, float w) noexcept { return {{x, y, z, w}}; }
    void store(float* p) const noexcept { std::memcpy(p, v, sizeof(v)); }
    friend f4 operator+(f4 a, f4 b) noexcept { return {{a.v[0] + b.v[0], a.v[1] + b.v[1], a.v[2] + b.v[2], a.v[3] + b.v[3]}}; }
    friend f4 operator-(f4 a, f4 b) noexcept { return {{a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2], a.v[3] - b.v[3]}}; }
    friend f4 operator*(f4 a, f4 b) noexcept { return {{a.v[0] * b.v[0], a.v[1] * b.v[1], a.v[2] * b.v[2], a.v[3] * b.v[3]}}; }
    // Same NaN rule as SSE: the second operand wins when either is NaN.
    static float mn(float a, float b) noexcept { return a < b ? a : b; }
    static float mx(float a, float b) noexcept { return a > b ? a : b; }
    friend f4 vmin(f4 a, f4 b) noexcept { return {{mn(a.v[0], b.v[0]), mn(a.v[1], b.v[1]), mn(a.v[2], b.v[2]), mn(a.v[3], b.v[3])}}; }
    friend f4 vmax(f4 a, f4 b) noexcept { return {{mx(a.v[0], b.v[0]), mx(a.v[1], b.v[1]), mx(a.v[2], b.v[2]), mx(a.v[3], b.v[3])}}; }
    void to_int(std::int32_t* out) const noexcept {
        for (int k = 0; k < 4; ++k) out[k] = static_cast<std::int32_t>(v[k]);
    }
    friend int less_mask(f4 a, f4 b) noexcept {
        int m = 0;
        for (int k = 0; k < 4; ++k) m |= (a.v[k] < b.v[k] ? 1 : 0) << k;
        return m;
    }
    // Masks are stored as 0 / 1 per lane in this fallback.
    friend f4 cmp_ge(f4 a, f4 b) noexcept {
        return {{a.v[0] >= b.v[0] ? 1.0f : 0.0f, a.v[1] >= b.v[1] ? 1.0f : 0.0f, a.v[2] >= b.v[2] ? 1.0f : 0.0f,
                 a.v[3] >= b.v[3] ? 1.0f : 0.0f}};
    }
    friend f4 cmp_le(f4 a, f4 b) noexcept { return cmp_ge(b, a); }
    friend f4 operator&(f4 a, f4 b) noexcept { return a * b; }
    friend f4 select(f4 mask, f4 a, f4 b) noexcept {
        return {{mask.v[0] != 0.0f ? a.v[0] : b.v[0], mask.v[1] != 0.0f ? a.v[1] : b.v[1],
                 mask.v[2] != 0.0f ? a.v[2] : b.v[2], mask.v[3] != 0.0f ? a.v[3] : b.v[3]}};
    }
};
#endif

// A primitive reference moved around by the partitions: 32 bytes, loaded
// as two f4 (lo + id, hi + pad) so the binning passes read memory
// sequentially. Lane 3 of either load is never used.
struct prim_ref {
    float lo[3];
    std::uint32_t id;
    float hi[3];
    std::uint32_t pad;
};

struct box4 {
    f4 lo, hi;
    static box4 empty() noexcept { return {f4::set(std::numeric_limits<float>::max()), f4::set(-std::numeric_limits<float>::max())}; }
    void grow(f4 l, f4 h) noexcept {
        lo = vmin(lo, l);
        hi = vmax(hi, h);
    }
    void grow(const box4& b) noexcept { grow(b.lo, b.hi); }
    float half_area() const noexcept {
        float e[4];
        (hi - lo).store(e);
        if (e[0] < 0.0f || e[1] < 0.0f || e[2] < 0.0f) return 0.0f;
        return e[0] * e[1] + e[1] * e[2] + e[2] * e[0];
    }
    bbox to_bbox() const noexcept {
        float l[4], h[4];
        lo.store(l);
        hi.store(h);
        bbox b;
        b.lo = glm::vec3(l[0], l[1], l[2]);
        b.hi = glm::vec3(h[0], h[1], h[2]);
        return b;
    }
};

// A range of references with its bounds and the bounds of its doubled
// centers (lo + hi).
struct build_range {
    std::uint32_t begin, end;
    box4 box, cbox;
};

inline void bound_range(build_range& r, const prim_ref* refs) noexcept {
    r.box = box4::empty();
    r.cbox = box4::empty();
    for (std::uint32_t i = r.begin; i < r.end; ++i) {
        const f4 lo = f4::load(refs[i].lo), hi = f4::load(refs[i].hi);
        r.box.grow(lo, hi);
        const f4 c = lo + hi;
        r.cbox.grow(c, c);
    }
}

// Split r into left and right by the binned SAH over all three axes (one
// pass bins every axis, a second pass partitions and bounds the halves).
// Returns false when r should become a leaf.
inline bool split_range(build_range& left, build_range& right, prim_ref* refs, const build_range& r,
                        std::uint32_t max_leaf, std::uint32_t bins) {
    const std::uint32_t n = r.end - r.begin;
    if (n <= max_leaf) return false;
    float clo[4], chi[4];
    r.cbox.lo.store(clo);
    r.cbox.hi.store(chi);
    float scale[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    bool any = false;
    for (int axis = 0; axis < 3; ++axis) {
        const float ext = chi[axis] - clo[axis];
        scale[axis] = ext > 0.0f ? static_cast<float>(bins) * (1.0f - 1e-6f) / ext : 0.0f;
        any = any || scale[axis] > 0.0f;
    }
    const f4 origin = f4::set(clo[0], clo[1], clo[2], 0.0f);
    const f4 vscale = f4::load(scale);
    const f4 zero = f4::set(0.0f), vlast = f4::set(static_cast<float>(bins - 1));
    int best_axis = -1;
    std::int32_t best_split = 0;
    if (any) {
        box4 bin_box[3][max_bins];
        std::uint32_t bin_count[3][max_bins];
        for (int axis = 0; axis < 3; ++axis)
            for (std::uint32_t b = 0; b < bins; ++b) {
                bin_box[axis][b] = box4::empty();
                bin_count[axis][b] = 0;
            }
        for (std::uint32_t i = r.begin; i < r.end; ++i) {
            const f4 lo = f4::load(refs[i].lo), hi = f4::load(refs[i].hi);
            std::int32_t idx[4];
            vmin(vmax((lo + hi - origin) * vscale, zero), vlast).to_int(idx);
            for (int axis = 0; axis < 3; ++axis) {
                ++bin_count[axis][idx[axis]];
                bin_box[axis][idx[axis]].grow(lo, hi);
            }
        }
        float best_cost = std::numeric_limits<float>::infinity();
        for (int axis = 0; axis < 3; ++axis) {
            if (!(scale[axis] > 0.0f)) continue;
            float right_area[max_bins];
            std::uint32_t right_count[max_bins];
            box4 acc = box4::empty();
            std::uint32_t cnt = 0;
            for (std::uint32_t b = bins - 1; b > 0; --b) {
                acc.grow(bin_box[axis][b]);
                cnt += bin_count[axis][b];
                right_area[b] = acc.half_area();
                right_count[b] = cnt;
            }
            acc = box4::empty();
            cnt = 0;
            for (std::uint32_t b = 0; b + 1 < bins; ++b) {
                acc.grow(bin_box[axis][b]);
                cnt += bin_count[axis][b];
                if (cnt == 0 || right_count[b + 1] == 0) continue;
                const float cost = acc.half_area() * static_cast<float>(cnt) +
                                   right_area[b + 1] * static_cast<float>(right_count[b + 1]);
                if (cost < best_cost) {
                    best_cost = cost;
                    best_axis = axis;
                    best_split = static_cast<std::int32_t>(b + 1);
                }
            }
        }
    }
    left = build_range{r.begin, r.begin, box4::empty(), box4::empty()};
    right = build_range{r.end, r.end, box4::empty(), box4::empty()};
    if (best_axis >= 0) {
        const int axis = best_axis;
        std::uint32_t lo_i = r.begin, hi_i = r.end;
        while (lo_i < hi_i) {
            const f4 lo = f4::load(refs[lo_i].lo), hi = f4::load(refs[lo_i].hi);
            const f4 c = lo + hi;
            std::int32_t idx[4];
            vmin(vmax((c - origin) * vscale, zero), vlast).to_int(idx);
            if (idx[axis] < best_split) {
                left.box.grow(lo, hi);
                left.cbox.grow(c, c);
                ++lo_i;
            } else {
                --hi_i;
                std::swap(refs[lo_i], refs[hi_i]);
                right.box.grow(lo, hi);
                right.cbox.grow(c, c);
            }
        }
        left.end = lo_i;
        right.begin = lo_i;
    }
    if (left.end == r.begin || left.end == r.end) {  // all centers equal: split by order
        const std::uint32_t mid = r.begin + n / 2;
        left = build_range{r.begin, mid, box4::empty(), box4::empty()};
        right = build_range{mid, r.end, box4::empty(), box4::empty()};
        bound_range(left, refs);
        bound_range(right, refs);
    }
    return true;
}

// Build the subtree of r with its root at nodes[root] (already allocated);
// children are appended to nodes.
inline void build_subtree(vector<bvh_node>& nodes, prim_ref* refs, std::uint32_t root, const build_range& r,
                          std::uint32_t depth, std::uint32_t max_leaf, std::uint32_t bins) {
    struct item {
        std::uint32_t node, depth;
        build_range r;
    };
    item stack[max_depth + 4];
    int top = 0;
    stack[top++] = {root, depth, r};
    while (top > 0) {
        const item it = stack[--top];
        set_node_box(nodes[it.node], it.r.box.to_bbox());
        build_range left, right;
        if (it.depth + 1 >= max_depth || !split_range(left, right, refs, it.r, max_leaf, bins)) {
            nodes[it.node].index = it.r.begin;
            nodes[it.node].count = it.r.end - it.r.begin;
            continue;
        }
        const std::uint32_t child = static_cast<std::uint32_t>(nodes.size());
        nodes[it.node].index = child;
        nodes[it.node].count = 0;
        nodes.push_back(bvh_node{});
        nodes.push_back(bvh_node{});
        stack[top++] = {child + 1, it.depth + 1, right};
        stack[top++] = {child, it.depth + 1, left};
    }
}

}  // namespace detail

/// Build a BVH over n primitives; box_of(i, lo, hi) writes primitive i's
/// box (finite). `order` receives the primitive order (leaves refer to
/// ranges of it).
template <class BoxOf>
status build_bvh(vector<bvh_node>& nodes, vector<std::uint32_t>& order, std::size_t n, BoxOf&& box_of,
                 const bvh_build_options& options, const context& ctx = default_context()) {
    nodes.clear();
    order.clear();
    if (options.max_leaf_size < 1 || options.max_leaf_size > 64)
        return status::error(errc::invalid_argument, "bvh max_leaf_size must be in [1, 64], got %u",
                             options.max_leaf_size);
    if (options.sah_bins < 2 || options.sah_bins > detail::max_bins)
        return status::error(errc::invalid_argument, "bvh sah_bins must be in [2, 64], got %u", options.sah_bins);
    if (n >= (std::size_t(1) << 31))
        return status::error(errc::out_of_memory, "bvh over %zu primitives exceeds the 2^31 limit", n);
    if (n == 0) return status::success();
    const std::uint32_t max_leaf = options.max_leaf_size, bins = options.sah_bins;
    vector<detail::prim_ref> refs = ctx.make_vector<detail::prim_ref>();
    refs.resize(n);
    parallel_for(ctx, n, 65536, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            detail::prim_ref& r = refs[i];
            glm::vec3 lo, hi;
            box_of(i, lo, hi);
            for (int k = 0; k < 3; ++k) {
                r.lo[k] = lo[k];
                r.hi[k] = hi[k];
            }
            r.id = static_cast<std::uint32_t>(i);
            r.pad = 0;
        }
    });
    detail::build_range all{0, static_cast<std::uint32_t>(n), detail::box4::empty(), detail::box4::empty()};
    detail::bound_range(all, refs.data());
    nodes.reserve(2 * n + 2);  // the upper bound; untouched pages cost nothing
    nodes.push_back(bvh_node{});

    // Top levels breadth-first until ranges are small enough to hand out.
    const std::uint32_t task_size = static_cast<std::uint32_t>(std::max<std::size_t>(4096, n / 64));
    struct task {
        std::uint32_t node, depth;
        detail::build_range r;
    };
    vector<task> pending = ctx.make_vector<task>();
    vector<task> tasks = ctx.make_vector<task>();
    pending.push_back({0, 0, all});
    for (std::size_t head = 0; head < pending.size(); ++head) {
        const task t = pending[head];
        if (t.r.end - t.r.begin <= task_size || t.depth >= detail::top_max_depth) {
            tasks.push_back(t);
            continue;
        }
        detail::set_node_box(nodes[t.node], t.r.box.to_bbox());
        detail::build_range left, right;
        if (!detail::split_range(left, right, refs.data(), t.r, max_leaf, bins)) {  // only at max_leaf
            nodes[t.node].index = t.r.begin;
            nodes[t.node].count = t.r.end - t.r.begin;
            continue;
        }
        if (nodes.size() == 1) nodes.push_back(bvh_node{});  // padding: child pairs start at even indices
        const std::uint32_t child = static_cast<std::uint32_t>(nodes.size());
        nodes[t.node].index = child;
        nodes[t.node].count = 0;
        nodes.push_back(bvh_node{});
        nodes.push_back(bvh_node{});
        pending.push_back({child, t.depth + 1, left});
        pending.push_back({child + 1, t.depth + 1, right});
    }

    if (nodes.size() == 1 && tasks.size() == 1 && tasks[0].r.end - tasks[0].r.begin > max_leaf)
        nodes.push_back(bvh_node{});  // padding
    if (!ctx.jobs.parallel_for || tasks.size() == 1) {
        // Sequential: straight into the node array. The layout is the one the
        // parallel path produces by splicing.
        for (const task& t : tasks) detail::build_subtree(nodes, refs.data(), t.node, t.r, t.depth, max_leaf, bins);
    } else {
        // Subtrees in parallel, each into its own node array (local root at 0),
        // then spliced in task order.
        vector<vector<bvh_node>> locals = ctx.make_vector<vector<bvh_node>>();
        locals.reserve(tasks.size());
        for (std::size_t i = 0; i < tasks.size(); ++i) locals.emplace_back(ctx.allocator_for<bvh_node>());
        parallel_for(ctx, tasks.size(), 1, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                vector<bvh_node>& local = locals[i];
                local.reserve(2 * (tasks[i].r.end - tasks[i].r.begin) + 1);
                local.push_back(bvh_node{});
                detail::build_subtree(local, refs.data(), 0, tasks[i].r, tasks[i].depth, max_leaf, bins);
            }
        });
        for (std::size_t i = 0; i < tasks.size(); ++i) {
            const vector<bvh_node>& local = locals[i];
            const std::uint32_t base = static_cast<std::uint32_t>(nodes.size());
            auto remap = [&](const bvh_node& in_node) {
                bvh_node nd = in_node;
                if (!nd.leaf()) nd.index = base + nd.index - 1;
                return nd;
            };
            nodes[tasks[i].node] = remap(local[0]);
            for (std::size_t k = 1; k < local.size(); ++k) nodes.push_back(remap(local[k]));
        }
    }
    nodes.shrink_to_fit();
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = refs[i].id;
    return status::success();
}

/// Recompute inner boxes from the leaves' boxes, bottom-up (children come
/// after parents, so a reverse sweep sees children first). `leaf_box(node)`
/// must set the leaf's box.
template <class LeafBox>
void refit_bvh(vector<bvh_node>& nodes, LeafBox&& leaf_box) {
    for (std::size_t i = nodes.size(); i-- > 0;) {
        if (i == 1) continue;  // padding
        bvh_node& n = nodes[i];
        if (n.leaf()) {
            leaf_box(n);
            continue;
        }
        const bvh_node& l = nodes[n.index];
        const bvh_node& r = nodes[n.index + 1];
        for (int k = 0; k < 3; ++k) {
            n.lo[k] = std::min(l.lo[k], r.lo[k]);
            n.hi[k] = std::max(l.hi[k], r.hi[k]);
        }
    }
}

/// A four-wide node for queries, collapsed from the binary tree: child boxes
/// in SIMD-friendly rows (128 bytes, two cache lines). Slot k is a leaf when
/// count[k] > 0 (primitives [child[k], child[k] + count[k])), an inner wide
/// node child[k] when count[k] == 0, and empty when its box is inverted
/// (lo = +inf, hi = -inf: every distance to it is +inf).
struct alignas(64) bvh4_node {
    float lo[3][4];
    float hi[3][4];
    std::uint32_t child[4];
    std::uint32_t count[4];
};
static_assert(sizeof(bvh4_node) == 128, "bvh4_node is 128 bytes");

/// Collapse a binary BVH into four-wide nodes (repeatedly opening the inner
/// child of largest surface area). src receives, per wide slot, the binary
/// node it mirrors (0xFFFFFFFF for empty slots), so refit_bvh4 can copy boxes.
inline void collapse_bvh4(vector<bvh4_node>& wide, vector<std::uint32_t>& src, const vector<bvh_node>& nodes) {
    wide.clear();
    src.clear();
    if (nodes.empty()) return;
    auto area = [&](std::uint32_t i) {
        const bvh_node& n = nodes[i];
        const float x = n.hi[0] - n.lo[0], y = n.hi[1] - n.lo[1], z = n.hi[2] - n.lo[2];
        return x * y + y * z + z * x;
    };
    vector<std::uint32_t> todo(src.get_allocator());
    todo.push_back(0);
    for (std::size_t w = 0; w < todo.size(); ++w) {
        std::uint32_t slots[4];
        int used = 0;
        if (nodes[todo[w]].leaf()) {
            slots[used++] = todo[w];  // a leaf root
        } else {
            slots[used++] = nodes[todo[w]].index;
            slots[used++] = nodes[todo[w]].index + 1;
            while (used < 4) {
                int pick = -1;
                float best = -1.0f;
                for (int k = 0; k < used; ++k)
                    if (!nodes[slots[k]].leaf() && area(slots[k]) > best) {
                        best = area(slots[k]);
                        pick = k;
                    }
                if (pick < 0) break;
                const std::uint32_t open = slots[pick];
                slots[pick] = nodes[open].index;
                slots[used++] = nodes[open].index + 1;
            }
        }
        bvh4_node out;
        for (int k = 0; k < 4; ++k) {
            std::uint32_t s = 0xFFFFFFFFu;
            if (k < used) s = slots[k];
            src.push_back(s);
            if (s == 0xFFFFFFFFu) {
                for (int a = 0; a < 3; ++a) {
                    out.lo[a][k] = std::numeric_limits<float>::infinity();
                    out.hi[a][k] = -std::numeric_limits<float>::infinity();
                }
                out.child[k] = 0;
                out.count[k] = 0;
                continue;
            }
            const bvh_node& n = nodes[s];
            for (int a = 0; a < 3; ++a) {
                out.lo[a][k] = n.lo[a];
                out.hi[a][k] = n.hi[a];
            }
            if (n.leaf()) {
                out.child[k] = n.index;
                out.count[k] = n.count;
            } else {
                out.child[k] = static_cast<std::uint32_t>(todo.size());
                out.count[k] = 0;
                todo.push_back(s);
            }
        }
        wide.push_back(out);
    }
}

/// Copy the binary tree's (refitted) boxes into the wide nodes.
inline void refit_bvh4(vector<bvh4_node>& wide, const vector<std::uint32_t>& src, const vector<bvh_node>& nodes) noexcept {
    for (std::size_t w = 0; w < wide.size(); ++w)
        for (int k = 0; k < 4; ++k) {
            const std::uint32_t s = src[4 * w + k];
            if (s == 0xFFFFFFFFu) continue;
            for (int a = 0; a < 3; ++a) {
                wide[w].lo[a][k] = nodes[s].lo[a];
                wide[w].hi[a][k] = nodes[s].hi[a];
            }
        }
}

/// Surface-area cost of a tree (sum over nodes of box half-area, leaves
/// weighted by their primitive count), relative to the root's area. Used to
/// decide when a refitted tree should be rebuilt.
inline double bvh_sah_cost(const vector<bvh_node>& nodes) noexcept {
    if (nodes.empty()) return 0.0;
    auto area = [](const bvh_node& n) {
        const double x = n.hi[0] - n.lo[0], y = n.hi[1] - n.lo[1], z = n.hi[2] - n.lo[2];
        return x * y + y * z + z * x;
    };
    const double root = area(nodes[0]);
    if (!(root > 0.0)) return 0.0;
    double cost = 0.0;
    for (std::size_t i = 0; i < nodes.size(); ++i)
        if (i != 1) cost += area(nodes[i]) * (nodes[i].leaf() ? static_cast<double>(nodes[i].count) : 1.0);
    return cost / root;
}

PELT_NAMESPACE_END

#endif  // PELT_GEOMETRY_BVH_BUILD_HPP
