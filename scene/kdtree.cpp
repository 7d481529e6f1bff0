// SAH kd-tree construction in O(N log N) after Wald & Havran, "On building fast kd-trees for
// ray tracing, and on doing that in O(N log N)" (2006):
//  - every triangle contributes, per axis, a start and an end event (or one planar event if
//    its clipped bounds are flat on that axis); all events are sorted once by
//    (axis, position, type) with end < planar < start;
//  - a node finds its best plane by one sweep over its sorted events, evaluating the SAH with
//    the planar triangles on either side and the empty-space factor lambda;
//  - triangles are classified left / right / both with one pass over the events of the split
//    axis; the events of one-sided triangles are split off in order, those straddling the
//    plane are clipped to each child cell ("perfect splits"), their new events sorted
//    (few of them) and merged with the already-sorted ones.
// Costs are compared unnormalised (multiplied by the cell's surface area) in double, so flat
// and zero-area cells and huge coordinates neither divide by zero nor overflow.
#include "scene/kdtree.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>

#include <sys/mman.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "scene/content_hash.h"
#include "scene/kdtree_clip.h"
#include "scene/scene_validate.h"

namespace rtsim {

namespace {

constexpr int kHardDepthLimit = 60;

enum EventType : uint8_t { kEnd = 0, kPlanar = 1, kStart = 2 };

/// One sweep event: where a triangle's clipped bounds start, end, or lie flat on an axis.
struct Event {
    float pos;
    uint32_t tri;
    uint8_t axis;
    uint8_t type;
    Event() {}  // left uninitialised: buffers are sized first and then written
    Event(float p, uint32_t t, uint8_t a, uint8_t ty) : pos(p), tri(t), axis(a), type(ty) {}
};

/// Allocator of the event buffers: buffers of 4 MiB and more are 2 MiB-aligned and marked for
/// transparent huge pages, so that touching fresh memory costs one page fault per 2 MiB
/// instead of per 4 KiB (the faults were most of the build's system time on large scenes).
template <class T>
struct LargeBufferAllocator {
    using value_type = T;
    static constexpr size_t kLarge = size_t(4) << 20;
    static constexpr size_t kHuge = size_t(2) << 20;
    LargeBufferAllocator() = default;
    template <class U>
    LargeBufferAllocator(const LargeBufferAllocator<U>&) {}
    T* allocate(size_t n) {
        const size_t bytes = n * sizeof(T);
        if (bytes < kLarge) return static_cast<T*>(::operator new(bytes));
        const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
        void* p = std::aligned_alloc(kHuge, rounded);
        if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
        madvise(p, rounded, MADV_HUGEPAGE);  // advice only: without THP nothing changes
#endif
        return static_cast<T*>(p);
    }
    void deallocate(T* p, size_t n) {
        if (n * sizeof(T) < kLarge) ::operator delete(p);
        else std::free(p);
    }
    template <class U>
    bool operator==(const LargeBufferAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const LargeBufferAllocator<U>&) const { return false; }
};

using EventVector = std::vector<Event, LargeBufferAllocator<Event>>;

bool eventLess(const Event& a, const Event& b) {
    if (a.axis != b.axis) return a.axis < b.axis;
    if (a.pos != b.pos) return a.pos < b.pos;
    if (a.type != b.type) return a.type < b.type;
    return a.tri < b.tri;
}

enum Side : uint8_t { kBoth = 0, kLeftOnly = 1, kRightOnly = 2 };

double surfaceArea(const Aabb& b) {
    double ex = double(b.hi.x) - double(b.lo.x);
    double ey = double(b.hi.y) - double(b.lo.y);
    double ez = double(b.hi.z) - double(b.lo.z);
    return 2.0 * (ex * ey + ey * ez + ez * ex);
}

/// Append the events of one triangle's clipped bounds (positions normalised: -0 -> +0).
void appendEvents(const Aabb& b, uint32_t tri, EventVector& out) {
    for (int a = 0; a < 3; ++a) {
        float lo = b.lo[a] + 0.0f;
        float hi = b.hi[a] + 0.0f;
        if (lo == hi) {
            out.push_back({lo, tri, uint8_t(a), kPlanar});
        } else {
            out.push_back({lo, tri, uint8_t(a), kStart});
            out.push_back({hi, tri, uint8_t(a), kEnd});
        }
    }
}

struct SplitChoice {
    bool found = false;
    int axis = 0;
    float pos = 0.0f;
    bool planar_left = true;
    double cost = 0.0;  ///< unnormalised (times the cell's surface area)
    size_t axis_begin = 0, axis_end = 0;  ///< the split axis's events in the node's list
};

/// Per-thread scratch indexed by triangle id, valid only within the node being split.
struct Scratch {
    std::vector<uint8_t> side;   ///< classification in the current node
    std::vector<uint32_t> slot;  ///< index of a straddling triangle's clipped bounds
    std::vector<EventVector> spares;  ///< this thread's recycled event buffers (EventPool)
    void ensure(size_t n) {
        if (side.size() < n) {
            side.resize(n);
            slot.resize(n);
        }
    }
};

/// Event buffers for reuse. Each node's events are released once its children's are
/// written, and the children's are smaller: recycling the buffers saves the allocator calls
/// and, above all, the page faults of fresh memory (most of the build's system time).
class EventPool {
public:
    /// Buffers above `max_kept` events are freed, not kept: the few of the top levels would
    /// otherwise hold memory the size of the root's events for the whole build.
    explicit EventPool(size_t max_kept) : max_kept_(max_kept) {}

    /// An empty buffer with room for at least n events.
    EventVector acquire(std::vector<EventVector>& spares, size_t n) const {
        size_t best = spares.size();
        for (size_t i = 0; i < spares.size(); ++i)
            if (spares[i].capacity() >= n &&
                (best == spares.size() || spares[i].capacity() < spares[best].capacity()))
                best = i;
        EventVector v;
        if (best < spares.size()) {
            v = std::move(spares[best]);
            spares[best] = std::move(spares.back());
            spares.pop_back();
        }
        v.reserve(n);
        return v;
    }

    /// Return a buffer; the pool keeps the largest few per thread.
    void release(std::vector<EventVector>& spares, EventVector& v) const {
        if (v.capacity() == 0) return;
        if (v.capacity() > max_kept_) {
            EventVector().swap(v);
            return;
        }
        v.clear();
        spares.push_back(std::move(v));
        v = EventVector();
        if (spares.size() > kKeep) {
            auto smallest = std::min_element(spares.begin(), spares.end(), [](auto& a, auto& b) {
                return a.capacity() < b.capacity();
            });
            *smallest = std::move(spares.back());
            spares.pop_back();
        }
    }

private:
    static constexpr size_t kKeep = 6;
    const size_t max_kept_;
};

/// A subtree built by one task, laid out as the serial builder would lay out a tree rooted
/// at it: its root at index 0, the children of an inner node adjacent, child indices and
/// leaf offsets local to this subtree.
struct Subtree {
    std::vector<KdNode> nodes;
    std::vector<uint32_t> tri_ids;
    uint32_t max_depth = 0;
};

/// The top of the tree when subtrees are built in parallel: either one serial subtree, or an
/// inner node whose two children are parts themselves.
struct Part {
    bool split = false;
    KdNode node;                       ///< the inner node (split parts)
    std::unique_ptr<Part> left, right;  ///< split parts
    Subtree subtree;                    ///< leaf parts
};

class KdBuilder {
public:
    KdBuilder(const std::vector<Triangle>& tris, const KdBuildParams& params, int depth_limit,
              uint32_t parallel_cutoff)
        : tris_(tris), params_(params), depth_limit_(depth_limit),
          parallel_cutoff_(parallel_cutoff),
          pool_(std::max<size_t>(size_t(1) << 20, size_t(parallel_cutoff) * 6)) {}

    /// Build the part rooted at a cell: split nodes in parallel tasks while they hold at least
    /// parallel_cutoff triangles, serial subtrees below that.
    std::unique_ptr<Part> buildPart(EventVector& events, uint32_t n, const Aabb& cell,
                                    int depth) {
        auto part = std::make_unique<Part>();
        if (n < parallel_cutoff_) {
            buildSerial(part->subtree, events, n, cell, depth);
            return part;
        }
        Children c;
        SplitChoice split;
        if (n > 0 && depth < depth_limit_) split = findPlane(events, n, cell, true);
        if (!split.found) {
            part->subtree.nodes.emplace_back();
            makeLeaf(part->subtree, 0, events, depth);
            pool_.release(scratch_.local().spares, events);
            return part;
        }
        splitEvents(scratch_.local(), events, split, cell, c);
        part->split = true;
        part->node = KdNode::makeInner(split.axis, split.pos, 0);
        tbb::task_group group;
        group.run([&] { part->left = buildPart(c.events_left, c.n_left, c.left_cell, depth + 1); });
        part->right = buildPart(c.events_right, c.n_right, c.right_cell, depth + 1);
        group.wait();
        return part;
    }

private:
    struct Children {
        EventVector events_left, events_right;
        uint32_t n_left = 0, n_right = 0;
        Aabb left_cell, right_cell;
    };

    /// The best plane of a node: the first candidate, in (axis, position) order, of least
    /// cost strictly below the leaf's. The axes are swept in parallel in large nodes; the
    /// result is the same.
    SplitChoice findPlane(const EventVector& events, uint32_t n, const Aabb& cell,
                          bool parallel) const {
        SplitChoice leaf;
        leaf.cost = params_.intersect_cost * double(n) * surfaceArea(cell);
        const Event* ev = events.data();
        const size_t m = events.size();
        size_t bounds[4] = {0, 0, 0, 0};  // axis a's events: [bounds[a], bounds[a + 1])
        for (int a = 0; a < 3; ++a)
            bounds[a + 1] = size_t(std::partition_point(ev + bounds[a], ev + m,
                                                        [a](const Event& e) { return e.axis <= a; }) - ev);
        SplitChoice per_axis[3] = {leaf, leaf, leaf};
        auto sweep = [&](int a) { sweepAxis(ev, bounds[a], bounds[a + 1], a, n, cell, per_axis[a]); };
        if (parallel) tbb::parallel_invoke([&] { sweep(0); }, [&] { sweep(1); }, [&] { sweep(2); });
        else for (int a = 0; a < 3; ++a) sweep(a);
        SplitChoice best = leaf;
        for (const SplitChoice& c : per_axis)
            if (c.found && c.cost < best.cost) best = c;
        return best;
    }

    /// Sweep one axis's sorted events [begin, end), improving `best` (strictly) in order.
    void sweepAxis(const Event* ev, size_t begin, size_t end, int axis, uint32_t n,
                   const Aabb& cell, SplitChoice& best) const {
        const double sa = surfaceArea(cell);
        const double kt = params_.traversal_cost;
        const double ki = params_.intersect_cost;
        const double lambda = params_.empty_bonus;
        uint32_t nl = 0, nr = n;
        const float lo = cell.lo[axis], hi = cell.hi[axis];
        // Child areas as a function of the plane: 2 (e1 e2 + (e1 + e2) * length).
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        const double e1 = double(cell.hi[a1]) - double(cell.lo[a1]);
        const double e2 = double(cell.hi[a2]) - double(cell.lo[a2]);
        const double cap = 2.0 * e1 * e2, side = 2.0 * (e1 + e2);
        size_t i = begin;
        while (i < end) {
            // The events at one position: ends, then planars, then starts.
            const float p = ev[i].pos;
            const size_t group = i;
            while (i < end && ev[i].pos == p && ev[i].type == kEnd) ++i;
            const uint32_t p_end = uint32_t(i - group);
            const size_t planar_from = i;
            while (i < end && ev[i].pos == p && ev[i].type == kPlanar) ++i;
            const uint32_t p_planar = uint32_t(i - planar_from);
            const size_t start_from = i;
            while (i < end && ev[i].pos == p) ++i;
            const uint32_t p_start = uint32_t(i - start_from);
            const uint32_t np = p_planar;
            nr -= p_planar + p_end;
            if (lo < p && p < hi) {
                const double sl = cap + side * (double(p) - double(lo));
                const double sr = cap + side * (double(hi) - double(p));
                auto cost = [&](uint32_t cl, uint32_t cr) {
                    double c = kt * sa + ki * (sl * double(cl) + sr * double(cr));
                    return (cl == 0 || cr == 0) ? lambda * c : c;
                };
                const double c_left = cost(nl + np, nr);
                const double c_right = cost(nl, nr + np);
                const bool planar_left = c_left <= c_right;
                const double c = planar_left ? c_left : c_right;
                if (c < best.cost) {
                    best.found = true;
                    best.axis = axis;
                    best.pos = p;
                    best.planar_left = planar_left;
                    best.cost = c;
                    best.axis_begin = begin;
                    best.axis_end = end;
                }
            }
            nl += p_start + p_planar;
        }
    }

    void makeLeaf(Subtree& out, uint32_t index, const EventVector& events, int depth) {
        const size_t first = out.tri_ids.size();
        for (const Event& e : events)
            if (e.axis == 0 && e.type != kEnd) out.tri_ids.push_back(e.tri);
        std::sort(out.tri_ids.begin() + first, out.tri_ids.end());
        const size_t count = out.tri_ids.size() - first;
        if (count > kKdMaxPayload || first > 0xFFFFFFFFu)
            throw std::runtime_error("kdtree: leaf list too large for the 8-byte node format");
        out.nodes[index] = KdNode::makeLeaf(uint32_t(count), uint32_t(first));
        out.max_depth = std::max(out.max_depth, uint32_t(depth));
    }

    void buildSerial(Subtree& out, EventVector& events, uint32_t n, const Aabb& cell,
                     int depth) {
        out.nodes.emplace_back();
        buildNode(scratch_.local(), out, 0, events, n, cell, depth);
    }

    /// One node of a serial subtree and, recursively, its descendants, on this thread's
    /// scratch `local` (looked up once per subtree, not per node).
    void buildNode(Scratch& local, Subtree& out, uint32_t index, EventVector& events, uint32_t n,
                   const Aabb& cell, int depth) {
        SplitChoice split;
        if (n > 0 && depth < depth_limit_) split = findPlane(events, n, cell, false);
        Children c;
        if (!split.found) {
            makeLeaf(out, index, events, depth);
            pool_.release(local.spares, events);
            return;
        }
        splitEvents(local, events, split, cell, c);
        const size_t left_index = out.nodes.size();
        if (left_index + 1 > kKdMaxPayload)
            throw std::runtime_error("kdtree: more nodes than the 8-byte node format addresses");
        out.nodes.emplace_back();
        out.nodes.emplace_back();
        out.nodes[index] = KdNode::makeInner(split.axis, split.pos, uint32_t(left_index));
        buildNode(local, out, uint32_t(left_index), c.events_left, c.n_left, c.left_cell, depth + 1);
        buildNode(local, out, uint32_t(left_index + 1), c.events_right, c.n_right, c.right_cell,
                  depth + 1);
    }

    /// Split a node's sorted events at the chosen plane into the children's sorted events
    /// (the parent's are released).
    void splitEvents(Scratch& scratch, EventVector& events, const SplitChoice& split, const Aabb& cell,
                     Children& c) {
        scratch.ensure(tris_.size());
        uint8_t* side = scratch.side.data();
        uint32_t* slot = scratch.slot.data();
        const int k = split.axis;
        const float p = split.pos;
        // Classify from the split axis's events alone: every triangle has a start and an end
        // (start first in the sorted order) or one planar event there.
        for (size_t i = split.axis_begin; i < split.axis_end; ++i) {
            const Event& e = events[i];
            if (e.type == kStart) side[e.tri] = e.pos >= p ? kRightOnly : kBoth;
            else if (e.type == kEnd) {
                if (e.pos <= p) side[e.tri] = kLeftOnly;
            } else {
                side[e.tri] = (e.pos < p || (e.pos == p && split.planar_left)) ? kLeftOnly
                                                                               : kRightOnly;
            }
        }
        // One pass: the one-sided events go, still sorted, straight into the children's
        // buffers (sized for the worst case, all of the parent's); the clipped bounds of the
        // straddling triangles are recovered from their events (axis 0 comes first: it
        // assigns the slot).
        const size_t m = events.size();
        const Event* ev = events.data();
        c.events_left = pool_.acquire(scratch.spares, m);
        c.events_right = pool_.acquire(scratch.spares, m);
        c.events_left.resize(m);
        c.events_right.resize(m);
        Event* out_l = c.events_left.data();
        Event* out_r = c.events_right.data();
        std::vector<Aabb> boxes;
        std::vector<uint32_t> both;
        for (size_t i = 0; i < m; ++i) {
            const Event& e = ev[i];
            const uint8_t s = side[e.tri];
            const bool counts = e.axis == 0 && e.type != kEnd;
            if (s == kLeftOnly) {
                *out_l++ = e;
                c.n_left += counts;
            } else if (s == kRightOnly) {
                *out_r++ = e;
                c.n_right += counts;
            } else {
                if (counts) {
                    slot[e.tri] = uint32_t(both.size());
                    both.push_back(e.tri);
                    boxes.emplace_back();
                }
                Aabb& b = boxes[slot[e.tri]];
                if (e.type != kEnd) b.lo[e.axis] = e.pos;
                if (e.type != kStart) b.hi[e.axis] = e.pos;
            }
        }
        const size_t left_events = size_t(out_l - c.events_left.data());
        const size_t right_events = size_t(out_r - c.events_right.data());
        pool_.release(scratch.spares, events);  // the parent's events are no longer needed
        c.left_cell = cell;
        c.right_cell = cell;
        c.left_cell.hi[k] = p;
        c.right_cell.lo[k] = p;
        EventVector new_left, new_right;
        for (size_t j = 0; j < both.size(); ++j) {
            const uint32_t t = both[j];
            const Aabb& b = boxes[j];
            Aabb bl, br;
            if (params_.perfect_splits) {
                const Triangle& tri = tris_[t];
                bl = intersectBoxes(clipTriangleToBox(tri.p[0], tri.p[1], tri.p[2], c.left_cell), b);
                br = intersectBoxes(clipTriangleToBox(tri.p[0], tri.p[1], tri.p[2], c.right_cell), b);
                if (bl.empty() && br.empty()) {
                    // Only possible through rounding on a sliver: keep it on both sides.
                    bl = intersectBoxes(b, c.left_cell);
                    br = intersectBoxes(b, c.right_cell);
                }
            } else {
                bl = intersectBoxes(b, c.left_cell);
                br = intersectBoxes(b, c.right_cell);
            }
            if (!bl.empty()) {
                appendEvents(bl, t, new_left);
                ++c.n_left;
            }
            if (!br.empty()) {
                appendEvents(br, t, new_right);
                ++c.n_right;
            }
        }
        std::sort(new_left.begin(), new_left.end(), eventLess);
        std::sort(new_right.begin(), new_right.end(), eventLess);
        // Merge the new events in from the back of each child's buffer.
        mergeFromBack(c.events_left, left_events, new_left);
        mergeFromBack(c.events_right, right_events, new_right);
    }

    /// v holds `kept` sorted events: make it those and `added` (sorted) in one sorted run,
    /// merging from the back so that nothing is moved twice.
    static void mergeFromBack(EventVector& v, size_t kept, const EventVector& added) {
        v.resize(kept);
        v.resize(kept + added.size());
        Event* d = v.data();
        size_t i = kept, j = added.size(), k = kept + added.size();
        while (j > 0) {
            if (i > 0 && eventLess(added[j - 1], d[i - 1])) d[--k] = d[--i];
            else d[--k] = added[--j];
        }
    }

    static Aabb intersectBoxes(const Aabb& a, const Aabb& b) {
        Aabb r;
        r.lo = glm::max(a.lo, b.lo);
        r.hi = glm::min(a.hi, b.hi);
        return r.empty() ? Aabb{} : r;
    }

    const std::vector<Triangle>& tris_;
    const KdBuildParams& params_;
    const int depth_limit_;
    const uint32_t parallel_cutoff_;
    tbb::enumerable_thread_specific<Scratch> scratch_;
    EventPool pool_;
};

/// Lay the parts out as the serial builder would: a node's two children adjacent at the end
/// of the array when it is split, then the left subtree's descendants, then the right's.
class PartFlattener {
public:
    explicit PartFlattener(KdTree& tree) : tree_(tree) {}

    uint32_t flatten(const Part& root) {
        tree_.nodes.assign(1, KdNode{});
        place(root, 0);
        return max_depth_;
    }

private:
    void place(const Part& part, uint32_t index) {
        if (part.split) {
            const size_t left = tree_.nodes.size();
            if (left + 1 > kKdMaxPayload)
                throw std::runtime_error("kdtree: more nodes than the 8-byte node format addresses");
            tree_.nodes.emplace_back();
            tree_.nodes.emplace_back();
            tree_.nodes[index] = KdNode::makeInner(part.node.axis(), part.node.split(), uint32_t(left));
            place(*part.left, uint32_t(left));
            place(*part.right, uint32_t(left + 1));
            return;
        }
        const Subtree& s = part.subtree;
        const size_t node_base = tree_.nodes.size();  // where local node 1 goes
        const size_t tri_base = tree_.tri_ids.size();
        if (node_base + s.nodes.size() > kKdMaxPayload || tri_base + s.tri_ids.size() > 0xFFFFFFFFu)
            throw std::runtime_error("kdtree: more nodes than the 8-byte node format addresses");
        auto moved = [&](const KdNode& n) {
            if (n.isLeaf()) return KdNode::makeLeaf(n.triangleCount(), uint32_t(n.firstTriangle() + tri_base));
            return KdNode::makeInner(n.axis(), n.split(), uint32_t(n.leftChild() - 1 + node_base));
        };
        tree_.nodes[index] = moved(s.nodes[0]);
        for (size_t i = 1; i < s.nodes.size(); ++i) tree_.nodes.push_back(moved(s.nodes[i]));
        tree_.tri_ids.insert(tree_.tri_ids.end(), s.tri_ids.begin(), s.tri_ids.end());
        max_depth_ = std::max(max_depth_, s.max_depth);
    }

    KdTree& tree_;
    uint32_t max_depth_ = 0;
};

bool finiteTriangle(const Triangle& t) {
    for (const glm::vec3& p : t.p)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    return true;
}

/// Sort key of an event within its axis: its position as an unsigned integer in the order of
/// the floats (positions are finite and -0 is normalised to +0).
uint32_t positionKey(const Event& e) {
    uint32_t u;
    std::memcpy(&u, &e.pos, 4);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

/// Stable LSD radix sort of one axis's events by position (four 8-bit digits). Events enter
/// ordered by (type, triangle), so equal positions keep that order: the result is the order
/// of eventLess.
void radixSortAxis(Event* ev, size_t n) {
    if (n == 0) return;
    constexpr size_t kBuckets = 256;
    EventVector buffer(n);
    Event* from = ev;
    Event* to = buffer.data();
    for (int shift = 0; shift < 32; shift += 8) {
        size_t count[kBuckets] = {};
        for (size_t i = 0; i < n; ++i) ++count[(positionKey(from[i]) >> shift) & 0xFF];
        if (count[(positionKey(from[0]) >> shift) & 0xFF] == n) continue;  // one digit value
        size_t sum = 0;
        for (size_t& c : count) {
            const size_t k = c;
            c = sum;
            sum += k;
        }
        for (size_t i = 0; i < n; ++i) to[count[(positionKey(from[i]) >> shift) & 0xFF]++] = from[i];
        std::swap(from, to);
    }
    if (from != ev) std::copy(from, from + n, ev);
}

/// The root's events over every finite triangle, sorted by eventLess: each axis's slice
/// generated in (type, triangle) order and radix-sorted by position, the axes in parallel.
EventVector sortedRootEvents(const std::vector<Triangle>& triangles, uint32_t count) {
    // Each axis's slice of the result: two events per triangle, one if it is flat there.
    size_t flat[3] = {0, 0, 0};
    for (const Triangle& t : triangles) {
        if (!finiteTriangle(t)) continue;
        for (int a = 0; a < 3; ++a) flat[a] += t.p[0][a] == t.p[1][a] && t.p[1][a] == t.p[2][a];
    }
    size_t begin[4] = {0, 0, 0, 0};
    for (int a = 0; a < 3; ++a) begin[a + 1] = begin[a] + 2 * size_t(count) - flat[a];
    EventVector events(begin[3]);
    auto make = [&](int a) {
        // Ends, then planars, then starts, each in triangle order.
        Event* out = events.data() + begin[a];
        for (uint8_t type : {kEnd, kPlanar, kStart}) {
            for (size_t i = 0; i < triangles.size(); ++i) {
                const Triangle& t = triangles[i];
                if (!finiteTriangle(t)) continue;
                const float lo = std::min({t.p[0][a], t.p[1][a], t.p[2][a]}) + 0.0f;
                const float hi = std::max({t.p[0][a], t.p[1][a], t.p[2][a]}) + 0.0f;
                if ((lo == hi) != (type == kPlanar)) continue;
                *out++ = Event(type == kEnd ? hi : lo, uint32_t(i), uint8_t(a), type);
            }
        }
        radixSortAxis(events.data() + begin[a], begin[a + 1] - begin[a]);
    };
    tbb::parallel_invoke([&] { make(0); }, [&] { make(1); }, [&] { make(2); });
    return events;
}

/// Expected cost per ray of the finished tree (plain SAH: no empty-space factor), from a pass
/// over its nodes with the cells recomputed from the split planes.
void sahPass(const KdTree& tree, uint32_t index, const Aabb& cell, const KdBuildParams& params,
             double& cost) {
    const KdNode& node = tree.nodes[index];
    const double sa = surfaceArea(cell);
    if (node.isLeaf()) {
        cost += params.intersect_cost * double(node.triangleCount()) * sa;
        return;
    }
    cost += params.traversal_cost * sa;
    Aabb left = cell, right = cell;
    left.hi[node.axis()] = node.split();
    right.lo[node.axis()] = node.split();
    sahPass(tree, node.leftChild(), left, params, cost);
    sahPass(tree, node.leftChild() + 1, right, params, cost);
}

}  // namespace

KdTree buildKdTree(const std::vector<Triangle>& triangles, const KdBuildParams& params) {
    const auto t0 = std::chrono::steady_clock::now();
    if (triangles.size() > 0xFFFFFFFFull)
        throw std::runtime_error("kdtree: more than 2^32 triangles");
    KdTree tree;
    EventVector events;
    uint32_t count = 0;
    for (size_t i = 0; i < triangles.size(); ++i) {
        const Triangle& t = triangles[i];
        if (!finiteTriangle(t)) continue;  // can never be hit; loaders reject these anyway
        Aabb b;
        for (const glm::vec3& p : t.p) b.extend(p);
        tree.bounds.extend(b);
        ++count;
    }
    int limit = params.max_depth;
    if (limit <= 0)
        limit = int(std::lround(8.0 + 1.3 * std::log2(double(std::max<uint32_t>(count, 1)))));
    limit = std::min(limit, kHardDepthLimit);

    // Subtrees of fewer triangles than the cutoff are built serially inside one task; the
    // layout does not depend on the cutoff or on the thread count.
    const uint32_t cutoff = std::max<uint32_t>(4096, count / 64);
    uint32_t max_depth = 0;
    auto build = [&] {
        events = sortedRootEvents(triangles, count);
        KdBuilder builder(triangles, params, limit, cutoff);
        const std::unique_ptr<Part> root = builder.buildPart(events, count, tree.bounds, 0);
        max_depth = PartFlattener(tree).flatten(*root);
    };
    if (params.threads > 0) tbb::task_arena(params.threads).execute(build);
    else build();

    computeKdTreeStats(tree, triangles.size(), uint32_t(limit), max_depth, params);
    tree.stats.build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return tree;
}

KdTree buildKdTreeOverBoxes(const std::vector<Aabb>& boxes, KdBuildParams params) {
    // Without perfect splits the builder knows a primitive only by its bounds and clips it
    // to a cell as bounds ∩ cell, which for a box is its exact part in the cell; so a box
    // enters as the flat "triangle" (lo, hi, lo) whose bounds it is.
    params.perfect_splits = false;
    std::vector<Triangle> proxies(boxes.size());
    for (size_t i = 0; i < boxes.size(); ++i) {
        const Aabb& b = boxes[i];
        Triangle& t = proxies[i];
        const bool usable = !b.empty() && isFinite(b.lo) && isFinite(b.hi);
        t.p[0] = t.p[2] = usable ? b.lo : glm::vec3(kInfinity);  // non-finite: left out
        t.p[1] = usable ? b.hi : glm::vec3(kInfinity);
    }
    return buildKdTree(proxies, params);
}

void computeKdTreeStats(KdTree& tree, size_t triangle_count, uint32_t depth_limit,
                        uint32_t max_depth, const KdBuildParams& params) {
    KdBuildStats& s = tree.stats;
    s = KdBuildStats{};
    s.triangles = triangle_count;
    s.nodes = tree.nodes.size();
    for (const KdNode& n : tree.nodes) {
        if (n.isLeaf()) {
            ++s.leaves;
            if (n.triangleCount() == 0) ++s.empty_leaves;
        } else {
            ++s.inner_nodes;
        }
    }
    s.max_depth = max_depth;
    s.depth_limit = depth_limit;
    s.references = tree.tri_ids.size();
    const uint64_t full = s.leaves - s.empty_leaves;
    s.avg_triangles_per_leaf = full ? double(s.references) / double(full) : 0.0;
    s.references_per_triangle = s.triangles ? double(s.references) / double(s.triangles) : 0.0;
    const double root_sa = surfaceArea(tree.bounds);
    if (tree.bounds.empty()) {
        s.sah_cost = 0.0;
    } else if (root_sa > 0.0 && std::isfinite(root_sa)) {
        double cost = 0.0;
        sahPass(tree, 0, tree.bounds, params, cost);
        s.sah_cost = cost / root_sa;
    } else {
        // A root cell without area (all triangles on a line or a point): every ray that
        // reaches it tests every reference.
        s.sah_cost = params.intersect_cost * double(s.references);
    }
}

uint32_t validateKdTree(const KdTree& tree, size_t triangle_count) {
    const size_t n = tree.nodes.size();
    if (n == 0) throw std::runtime_error("the tree has no root node");
    for (const uint32_t id : tree.tri_ids)
        if (id >= triangle_count)
            throw std::runtime_error("a leaf lists triangle " + std::to_string(id) + " of " +
                                     std::to_string(triangle_count));
    std::vector<uint8_t> seen(n, 0);
    std::vector<std::pair<uint32_t, uint32_t>> stack{{0u, 0u}};  // (node, depth)
    uint32_t deepest = 0;
    while (!stack.empty()) {
        const auto [index, depth] = stack.back();
        stack.pop_back();
        if (seen[index]++) throw std::runtime_error("node " + std::to_string(index) + " is reached twice");
        if (depth > uint32_t(kHardDepthLimit))
            throw std::runtime_error("a leaf deeper than " + std::to_string(kHardDepthLimit));
        const KdNode& node = tree.nodes[index];
        if (node.isLeaf()) {
            if (uint64_t(node.firstTriangle()) + node.triangleCount() > tree.tri_ids.size())
                throw std::runtime_error("leaf " + std::to_string(index) + " lists past the end");
            deepest = std::max(deepest, depth);
            continue;
        }
        const uint64_t left = node.leftChild();
        if (left <= index || left + 1 >= n)
            throw std::runtime_error("node " + std::to_string(index) + " has children out of order or range");
        stack.push_back({uint32_t(left + 1), depth + 1});
        stack.push_back({uint32_t(left), depth + 1});
    }
    for (size_t i = 0; i < n; ++i)
        if (!seen[i]) throw std::runtime_error("node " + std::to_string(i) + " is unreachable");
    return deepest;
}

}  // namespace rtsim

namespace rtsim {

uint64_t kdTreeDigest(const KdTree& tree) {
    ContentHash h;
    h.array(tree.nodes).array(tree.tri_ids);
    h.bytes(&tree.bounds.lo, sizeof(tree.bounds.lo)).bytes(&tree.bounds.hi, sizeof(tree.bounds.hi));
    return h.value();
}

}  // namespace rtsim
