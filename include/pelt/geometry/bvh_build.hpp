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
// Cost: O(N log N) time; allocates the node array (< 2N / max_leaf_size * 2
// nodes), a permutation of N indices and N boxes + centers of scratch.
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

struct build_input {
    const bbox* boxes;
    const glm::vec3* centers;
    std::uint32_t* order;
    std::uint32_t max_leaf;
    std::uint32_t bins;
};

// Split [begin, end) of order; returns the split position, or begin when the
// range should become a leaf. Also reports the box of the range.
inline std::uint32_t split_range(bbox& box, const build_input& in, std::uint32_t begin, std::uint32_t end) {
    bbox cbox;
    for (std::uint32_t i = begin; i < end; ++i) {
        box.grow(in.boxes[in.order[i]]);
        cbox.grow(in.centers[in.order[i]]);
    }
    const std::uint32_t n = end - begin;
    if (n <= in.max_leaf) return begin;
    const std::uint32_t bins = in.bins;
    int best_axis = -1;
    std::uint32_t best_split = 0;
    float best_cost = std::numeric_limits<float>::infinity();
    float scale[3];
    for (int axis = 0; axis < 3; ++axis) {
        const float ext = cbox.hi[axis] - cbox.lo[axis];
        scale[axis] = ext > 0.0f ? static_cast<float>(bins) * (1.0f - 1e-6f) / ext : 0.0f;
    }
    for (int axis = 0; axis < 3; ++axis) {
        if (!(scale[axis] > 0.0f)) continue;
        bbox bin_box[max_bins];
        std::uint32_t bin_count[max_bins] = {};
        const float lo = cbox.lo[axis], s = scale[axis];
        for (std::uint32_t i = begin; i < end; ++i) {
            const std::uint32_t p = in.order[i];
            std::uint32_t b = static_cast<std::uint32_t>((in.centers[p][axis] - lo) * s);
            if (b >= bins) b = bins - 1;
            ++bin_count[b];
            bin_box[b].grow(in.boxes[p]);
        }
        float right_area[max_bins];
        std::uint32_t right_count[max_bins];
        bbox acc;
        std::uint32_t cnt = 0;
        for (std::uint32_t b = bins - 1; b > 0; --b) {
            acc.grow(bin_box[b]);
            cnt += bin_count[b];
            right_area[b] = acc.half_area();
            right_count[b] = cnt;
        }
        acc = bbox();
        cnt = 0;
        for (std::uint32_t b = 0; b + 1 < bins; ++b) {
            acc.grow(bin_box[b]);
            cnt += bin_count[b];
            if (cnt == 0 || right_count[b + 1] == 0) continue;
            const float cost = acc.half_area() * static_cast<float>(cnt) +
                               right_area[b + 1] * static_cast<float>(right_count[b + 1]);
            if (cost < best_cost) {
                best_cost = cost;
                best_axis = axis;
                best_split = b + 1;
            }
        }
    }
    std::uint32_t mid = begin;
    if (best_axis >= 0) {
        const float lo = cbox.lo[best_axis], s = scale[best_axis];
        const bbox* boxes = in.boxes;
        (void)boxes;
        const glm::vec3* centers = in.centers;
        const int axis = best_axis;
        const std::uint32_t bins_m1 = bins - 1;
        std::uint32_t* first = std::partition(in.order + begin, in.order + end, [&](std::uint32_t p) {
            std::uint32_t b = static_cast<std::uint32_t>((centers[p][axis] - lo) * s);
            if (b > bins_m1) b = bins_m1;
            return b < best_split;
        });
        mid = static_cast<std::uint32_t>(first - in.order);
    }
    if (mid == begin || mid == end) mid = begin + n / 2;  // all centers equal: split by order
    return mid;
}

// Build the subtree of [begin, end) with its root at nodes[root] (already
// allocated); children are appended to nodes.
inline void build_subtree(vector<bvh_node>& nodes, const build_input& in, std::uint32_t root, std::uint32_t begin,
                          std::uint32_t end, std::uint32_t depth) {
    struct item {
        std::uint32_t node, begin, end, depth;
    };
    item stack[max_depth + 4];
    int top = 0;
    stack[top++] = {root, begin, end, depth};
    while (top > 0) {
        const item it = stack[--top];
        bbox box;
        const std::uint32_t mid = split_range(box, in, it.begin, it.end);
        set_node_box(nodes[it.node], box);
        if (mid == it.begin || it.depth + 1 >= max_depth) {
            nodes[it.node].index = it.begin;
            nodes[it.node].count = it.end - it.begin;
            continue;
        }
        const std::uint32_t child = static_cast<std::uint32_t>(nodes.size());
        nodes[it.node].index = child;
        nodes[it.node].count = 0;
        nodes.push_back(bvh_node{});
        nodes.push_back(bvh_node{});
        stack[top++] = {child + 1, mid, it.end, it.depth + 1};
        stack[top++] = {child, it.begin, mid, it.depth + 1};
    }
}

}  // namespace detail

/// Build a BVH over n primitive boxes. `order` receives the primitive order
/// (leaves refer to ranges of it). The boxes must be finite.
inline status build_bvh(vector<bvh_node>& nodes, vector<std::uint32_t>& order, const detail::bbox* boxes,
                        const glm::vec3* centers, std::size_t n, const bvh_build_options& options,
                        const context& ctx = default_context()) {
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
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
    detail::build_input in{boxes, centers, order.data(), options.max_leaf_size, options.sah_bins};
    nodes.reserve(2 * (n / options.max_leaf_size + 1));
    nodes.push_back(bvh_node{});

    // Top levels breadth-first until ranges are small enough to hand out.
    const std::uint32_t task_size = static_cast<std::uint32_t>(std::max<std::size_t>(4096, n / 64));
    struct task {
        std::uint32_t node, begin, end, depth;
    };
    vector<task> pending = ctx.make_vector<task>();
    vector<task> tasks = ctx.make_vector<task>();
    pending.push_back({0, 0, static_cast<std::uint32_t>(n), 0});
    for (std::size_t head = 0; head < pending.size(); ++head) {
        const task t = pending[head];
        if (t.end - t.begin <= task_size || t.depth >= detail::top_max_depth) {
            tasks.push_back(t);
            continue;
        }
        detail::bbox box;
        const std::uint32_t mid = detail::split_range(box, in, t.begin, t.end);
        detail::set_node_box(nodes[t.node], box);
        if (mid == t.begin) {  // cannot happen above max_leaf, kept for safety
            nodes[t.node].index = t.begin;
            nodes[t.node].count = t.end - t.begin;
            continue;
        }
        if (nodes.size() == 1) nodes.push_back(bvh_node{});  // padding: child pairs start at even indices
        const std::uint32_t child = static_cast<std::uint32_t>(nodes.size());
        nodes[t.node].index = child;
        nodes[t.node].count = 0;
        nodes.push_back(bvh_node{});
        nodes.push_back(bvh_node{});
        pending.push_back({child, t.begin, mid, t.depth + 1});
        pending.push_back({child + 1, mid, t.end, t.depth + 1});
    }

    // Subtrees in parallel, each into its own node array (local root at 0).
    vector<vector<bvh_node>> locals = ctx.make_vector<vector<bvh_node>>();
    locals.reserve(tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i) locals.emplace_back(ctx.allocator_for<bvh_node>());
    parallel_for(ctx, tasks.size(), 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            vector<bvh_node>& local = locals[i];
            local.reserve(2 * ((tasks[i].end - tasks[i].begin) / options.max_leaf_size + 1));
            local.push_back(bvh_node{});
            detail::build_subtree(local, in, 0, tasks[i].begin, tasks[i].end, tasks[i].depth);
        }
    });
    if (nodes.size() == 1 && locals.size() == 1 && locals[0].size() > 1) nodes.push_back(bvh_node{});  // padding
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
