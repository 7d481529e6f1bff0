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

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

/// An event's code: its type in the top two bits, its triangle below (so at most 2^30
/// triangles).
constexpr int kTypeShift = 30;
constexpr uint32_t kTriMask = (uint32_t(1) << kTypeShift) - 1;
constexpr uint32_t kFirstPlanarCode = uint32_t(kPlanar) << kTypeShift;  ///< codes below: ends
constexpr uint32_t kFirstStartCode = uint32_t(kStart) << kTypeShift;    ///< codes from: starts

/// One sweep event, in 8 bytes: where a triangle's clipped bounds start, end, or lie flat on
/// an axis. The axis is not stored: a node keeps its events axis by axis (NodeEvents).
/// Ordering by (pos, code) orders by position, then type, then triangle.
struct Event {
    float pos;
    uint32_t code;  ///< type << kTypeShift | triangle
    Event() {}  // left uninitialised: buffers are sized first and then written
    Event(float p, uint32_t tri, uint8_t type) : pos(p), code(uint32_t(type) << kTypeShift | tri) {}
    uint32_t tri() const { return code & kTriMask; }
    uint8_t type() const { return uint8_t(code >> kTypeShift); }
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

/// The order of one axis's events: position, then type (end < planar < start), then triangle.
bool eventLess(const Event& a, const Event& b) {
    return a.pos < b.pos || (a.pos == b.pos && a.code < b.code);
}

/// A node's events, axis after axis, each axis's sorted by eventLess: axis a's are
/// [begin[a], begin[a + 1]) of `events`.
struct NodeEvents {
    EventVector events;
    size_t begin[4] = {0, 0, 0, 0};
};

enum Side : uint8_t { kBoth = 0, kLeftOnly = 1, kRightOnly = 2 };

double surfaceArea(const Aabb& b) {
    double ex = double(b.hi.x) - double(b.lo.x);
    double ey = double(b.hi.y) - double(b.lo.y);
    double ez = double(b.hi.z) - double(b.lo.z);
    return 2.0 * (ex * ey + ey * ez + ez * ex);
}

/// Append the events of one triangle's clipped bounds to each axis's list (positions
/// normalised: -0 -> +0).
void appendEvents(const Aabb& b, uint32_t tri, EventVector out[3]) {
    for (int a = 0; a < 3; ++a) {
        float lo = b.lo[a] + 0.0f;
        float hi = b.hi[a] + 0.0f;
        if (lo == hi) {
            out[a].push_back({lo, tri, kPlanar});
        } else {
            out[a].push_back({lo, tri, kStart});
            out[a].push_back({hi, tri, kEnd});
        }
    }
}

/// The events of one position in a sorted axis: how many, and how many of them are ends and
/// ends or planars (which come first in the sorted order).
struct EventGroup {
    uint32_t size = 0, ends = 0, ends_and_planars = 0;
};

/// Every event buffer holds this many events past its last one, initialised, so that
/// scanGroup may load eight events from any event on.
constexpr size_t kEventPad = 8;

/// Make `v` hold its first `n` events and the padding after them.
void padEvents(EventVector& v, size_t n) {
    v.resize(n + kEventPad);
    std::fill(v.begin() + std::ptrdiff_t(n), v.end(), Event(0.0f, 0, kEnd));
}

/// Count on from ev[i] while the position stays ev[i]'s (and before `end`).
inline void scanGroupScalar(const Event* ev, size_t i, size_t end, EventGroup& g) {
    const float p = ev[i].pos;
    do {
        const uint32_t code = ev[i].code;
        g.ends += code < kFirstPlanarCode;
        g.ends_and_planars += code < kFirstStartCode;
        ++g.size;
        ++i;
    } while (i < end && ev[i].pos == p);
}

/// The group of events at ev[i]'s position, from ev[i] on (i < end; the buffer is padded,
/// kEventPad). Groups are short (on a grid a few triangles share a coordinate) and of varying
/// length, so a loop that ends at the group's end mispredicts once a group: eight events are
/// compared at once instead, and the counts read off the masks (ends, then planars, lead the
/// group).
inline EventGroup scanGroup(const Event* ev, size_t i, size_t end) {
    EventGroup g;
#if defined(__SSE2__)
    static_assert(sizeof(Event) == 8, "two events in 16 bytes");
    static_assert(kEventPad >= 8, "eight events are loaded");
    {
        const __m128 p = _mm_set1_ps(ev[i].pos);
        unsigned same = 0, ends = 0, ends_and_planars = 0;
#pragma GCC unroll 2
        for (int half = 0; half < 2; ++half) {
            const float* f = reinterpret_cast<const float*>(ev + i + 4 * half);
            const __m128 a = _mm_loadu_ps(f);      // pos0 code0 pos1 code1
            const __m128 b = _mm_loadu_ps(f + 4);  // pos2 code2 pos3 code3
            const __m128 pos = _mm_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
            const __m128i code = _mm_castps_si128(_mm_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
            const __m128i type = _mm_srli_epi32(code, kTypeShift);
            const int shift = 4 * half;
            same |= unsigned(_mm_movemask_ps(_mm_cmpeq_ps(pos, p))) << shift;
            ends |= unsigned(_mm_movemask_ps(
                        _mm_castsi128_ps(_mm_cmpeq_epi32(type, _mm_setzero_si128()))))
                    << shift;
            // kStart is the only type with the top bit set.
            ends_and_planars |= (~unsigned(_mm_movemask_ps(_mm_castsi128_ps(code))) & 0xFu)
                                << shift;
        }
        same &= (1u << std::min<size_t>(end - i, 8)) - 1;  // not past the axis's events
        const uint32_t size = uint32_t(__builtin_ctz(~same));  // same's bit 0 is set
        g.size = size;
        g.ends = std::min(size, uint32_t(__builtin_ctz(~ends)));
        g.ends_and_planars = std::min(size, uint32_t(__builtin_ctz(~ends_and_planars)));
        if (size < 8) return g;
        if (end - i == 8 || ev[i + 8].pos != ev[i].pos) return g;
        EventGroup rest;
        scanGroupScalar(ev, i + 8, end, rest);
        g.size += rest.size;
        g.ends += rest.ends;
        g.ends_and_planars += rest.ends_and_planars;
        return g;
    }
#else
    scanGroupScalar(ev, i, end, g);
    return g;
#endif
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
    std::vector<uint32_t> both;       ///< splitEvents: the straddling triangles, in order
    std::vector<Aabb> boxes;          ///< splitEvents: their clipped bounds in the parent
    EventVector new_left[3], new_right[3];  ///< splitEvents: their events in each child, by axis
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
    std::unique_ptr<Part> buildPart(NodeEvents& events, uint32_t n, const Aabb& cell, int depth) {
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
            pool_.release(scratch_.local().spares, events.events);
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
        NodeEvents events_left, events_right;
        uint32_t n_left = 0, n_right = 0;
        Aabb left_cell, right_cell;
    };

    /// The best plane of a node: the first candidate, in (axis, position) order, of least
    /// cost strictly below the leaf's. The axes are swept in parallel in large nodes; the
    /// result is the same.
    SplitChoice findPlane(const NodeEvents& events, uint32_t n, const Aabb& cell,
                          bool parallel) const {
        SplitChoice leaf;
        leaf.cost = params_.intersect_cost * double(n) * surfaceArea(cell);
        const Event* ev = events.events.data();
        const size_t* bounds = events.begin;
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
        const double kt_sa = params_.traversal_cost * sa;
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
            const EventGroup g = scanGroup(ev, i, end);
            i += g.size;
            const uint32_t p_end = g.ends;
            const uint32_t p_planar = g.ends_and_planars - g.ends;
            const uint32_t p_start = g.size - g.ends_and_planars;
            nr -= p_planar + p_end;
            // The cost is computed at every position and the plane's being inside the cell
            // tested with it: positions outside are frequent and irregular (clipped bounds
            // end on the cell), a branch on them would mispredict.
            const double sl = cap + side * (double(p) - double(lo));
            const double sr = cap + side * (double(hi) - double(p));
            auto cost = [&](uint32_t cl, uint32_t cr) {
                const double c = kt_sa + ki * (sl * double(cl) + sr * double(cr));
                return c * ((cl == 0) | (cr == 0) ? lambda : 1.0);
            };
            const double c_left = cost(nl + p_planar, nr);
            // Planar events are rare on most scenes: the second placement only with them.
            const double c_right = p_planar ? cost(nl, nr + p_planar) : c_left;
            const bool planar_left = c_left <= c_right;
            const double c = planar_left ? c_left : c_right;
            if ((lo < p) & (p < hi) & (c < best.cost))
                best = SplitChoice{true, axis, p, planar_left, c, begin, end};
            nl += p_start + p_planar;
        }
    }

    /// A leaf listing the node's triangles (each has one start or planar event on axis 0).
    void makeLeaf(Subtree& out, uint32_t index, const NodeEvents& events, int depth) {
        const size_t first = out.tri_ids.size();
        for (size_t i = events.begin[0]; i < events.begin[1]; ++i)
            if (events.events[i].code >= kFirstPlanarCode) out.tri_ids.push_back(events.events[i].tri());
        std::sort(out.tri_ids.begin() + first, out.tri_ids.end());
        const size_t count = out.tri_ids.size() - first;
        if (count > kKdMaxPayload || first > 0xFFFFFFFFu)
            throw std::runtime_error("kdtree: leaf list too large for the 8-byte node format");
        out.nodes[index] = KdNode::makeLeaf(uint32_t(count), uint32_t(first));
        out.max_depth = std::max(out.max_depth, uint32_t(depth));
    }

    void buildSerial(Subtree& out, NodeEvents& events, uint32_t n, const Aabb& cell, int depth) {
        out.nodes.emplace_back();
        buildNode(scratch_.local(), out, 0, events, n, cell, depth);
    }

    /// One node of a serial subtree and, recursively, its descendants, on this thread's
    /// scratch `local` (looked up once per subtree, not per node).
    void buildNode(Scratch& local, Subtree& out, uint32_t index, NodeEvents& events, uint32_t n,
                   const Aabb& cell, int depth) {
        SplitChoice split;
        if (n > 0 && depth < depth_limit_) split = findPlane(events, n, cell, false);
        Children c;
        if (!split.found) {
            makeLeaf(out, index, events, depth);
            pool_.release(local.spares, events.events);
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
    void splitEvents(Scratch& scratch, NodeEvents& events, const SplitChoice& split,
                     const Aabb& cell, Children& c) {
        scratch.ensure(tris_.size());
        uint8_t* side = scratch.side.data();
        uint32_t* slot = scratch.slot.data();
        const Event* ev = events.events.data();
        const int k = split.axis;
        const float p = split.pos;
        // Classify from the split axis's events alone: every triangle has a start and an end
        // (start first in the sorted order) or one planar event there. A triangle whose end
        // is at or before the plane started before it (left only), one whose start is at or
        // after it ends after it (right only): so the one-sided triangles are counted here.
        uint32_t n_left = 0, n_right = 0;
        for (size_t i = split.axis_begin; i < split.axis_end; ++i) {
            const Event e = ev[i];
            const uint8_t type = e.type();
            if (type == kStart) {
                const bool right = e.pos >= p;
                side[e.tri()] = right ? kRightOnly : kBoth;
                n_right += right;
            } else if (type == kEnd) {
                if (e.pos <= p) {
                    side[e.tri()] = kLeftOnly;
                    ++n_left;
                }
            } else {
                const bool left = e.pos < p || (e.pos == p && split.planar_left);
                side[e.tri()] = left ? kLeftOnly : kRightOnly;
                n_left += left;
                n_right += !left;
            }
        }
        // One pass: the one-sided events go, still sorted, straight into the children's
        // buffers (sized for the worst case, all of the parent's); the clipped bounds of the
        // straddling triangles are recovered from their events (axis 0 comes first: it
        // assigns the slot).
        const size_t m = events.begin[3];
        c.events_left.events = pool_.acquire(scratch.spares, m + kEventPad);
        c.events_right.events = pool_.acquire(scratch.spares, m + kEventPad);
        c.events_left.events.resize(m);
        c.events_right.events.resize(m);
        Event* const base_l = c.events_left.events.data();
        Event* const base_r = c.events_right.events.data();
        Event* out_l = base_l;
        Event* out_r = base_r;
        std::vector<Aabb>& boxes = scratch.boxes;
        std::vector<uint32_t>& both = scratch.both;
        boxes.clear();
        both.clear();
        static_assert(kLeftOnly == 1 && kRightOnly == 2, "the cursors move by the side's bits");
        for (int a = 0; a < 3; ++a) {
            c.events_left.begin[a] = size_t(out_l - base_l);
            c.events_right.begin[a] = size_t(out_r - base_r);
            const size_t axis_end = events.begin[a + 1];
            for (size_t i = events.begin[a]; i < axis_end; ++i) {
                // The event moves as one 8-byte word, loaded as such: copied as the struct,
                // its two fields were moved apart (0.19 G more instructions on terrain:708).
                uint64_t word;
                std::memcpy(&word, ev + i, sizeof word);
                const Event e = ev[i];
                const uint32_t tri = e.tri();
                const uint8_t s = side[tri];
                if (s != kBoth) {
                    // A one-sided event is written to both buffers, and only its side's
                    // cursor moves on: no branch on the side.
                    std::memcpy(static_cast<void*>(out_l), &word, sizeof word);
                    std::memcpy(static_cast<void*>(out_r), &word, sizeof word);
                    out_l += s & 1;
                    out_r += s >> 1;
                    continue;
                }
                const uint8_t type = e.type();
                if (a == 0 && type != kEnd) {
                    slot[tri] = uint32_t(both.size());
                    both.push_back(tri);
                    boxes.emplace_back();
                }
                Aabb& b = boxes[slot[tri]];
                if (type != kEnd) b.lo[a] = e.pos;
                if (type != kStart) b.hi[a] = e.pos;
            }
        }
        c.events_left.begin[3] = size_t(out_l - base_l);
        c.events_right.begin[3] = size_t(out_r - base_r);
        c.n_left = n_left;
        c.n_right = n_right;
        pool_.release(scratch.spares, events.events);  // the parent's events are no longer needed
        c.left_cell = cell;
        c.right_cell = cell;
        c.left_cell.hi[k] = p;
        c.right_cell.lo[k] = p;
        EventVector* new_left = scratch.new_left;
        EventVector* new_right = scratch.new_right;
        for (int a = 0; a < 3; ++a) {
            new_left[a].clear();
            new_right[a].clear();
        }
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
        for (int a = 0; a < 3; ++a) {
            std::sort(new_left[a].begin(), new_left[a].end(), eventLess);
            std::sort(new_right[a].begin(), new_right[a].end(), eventLess);
        }
        mergeFromBack(c.events_left, new_left);
        mergeFromBack(c.events_right, new_right);
    }

    /// `v` holds each axis's kept events, sorted, in [v.begin[a], v.begin[a + 1]): merge each
    /// axis's `added` (sorted) in, from the back and the last axis first, so that nothing is
    /// moved twice and no event is overwritten before it is read.
    static void mergeFromBack(NodeEvents& v, const EventVector added[3]) {
        const size_t kept = v.begin[3];
        size_t shift = added[0].size() + added[1].size() + added[2].size();
        padEvents(v.events, kept + shift);
        if (shift == 0) return;  // no triangle straddles the plane (most nodes)
        Event* d = v.events.data();
        for (int a = 2; a >= 0; --a) {
            const EventVector& add = added[a];
            shift -= add.size();  // the events added to the axes before a
            const size_t first = v.begin[a];
            size_t i = v.begin[a + 1], j = add.size(), k = v.begin[a + 1] + shift + add.size();
            v.begin[a + 1] = k;
            while (j > 0) {
                if (i > first && eventLess(add[j - 1], d[i - 1])) d[--k] = d[--i];
                else d[--k] = add[--j];
            }
            if (shift > 0) std::copy_backward(d + first, d + i, d + k);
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

/// Stable LSD radix sort of one axis's events by position (digits of 11, 11 and 10 bits, all
/// counted in one pass). Events enter ordered by (type, triangle), so equal positions keep
/// that order: the result is the order of eventLess.
void radixSortAxis(Event* ev, size_t n) {
    if (n == 0) return;
    constexpr int kDigits = 3;
    constexpr int kShift[kDigits] = {0, 11, 22};
    constexpr uint32_t kMask[kDigits] = {0x7FF, 0x7FF, 0x3FF};
    constexpr size_t kBuckets = 2048;
    std::vector<size_t> counts(kDigits * kBuckets, 0);
    for (size_t i = 0; i < n; ++i) {
        const uint32_t key = positionKey(ev[i]);
        for (int d = 0; d < kDigits; ++d) ++counts[d * kBuckets + ((key >> kShift[d]) & kMask[d])];
    }
    EventVector buffer;
    Event* from = ev;
    Event* to = nullptr;
    for (int d = 0; d < kDigits; ++d) {
        size_t* count = counts.data() + d * kBuckets;
        if (count[(positionKey(from[0]) >> kShift[d]) & kMask[d]] == n) continue;  // one value
        if (!to) {
            buffer.resize(n);
            to = buffer.data();
        }
        size_t sum = 0;
        for (size_t b = 0; b < kBuckets; ++b) {
            const size_t k = count[b];
            count[b] = sum;
            sum += k;
        }
        for (size_t i = 0; i < n; ++i)
            to[count[(positionKey(from[i]) >> kShift[d]) & kMask[d]]++] = from[i];
        std::swap(from, to);
    }
    if (from != ev) std::copy(from, from + n, ev);
}

/// The root's events over the finite triangles (finite[i] says which), sorted by eventLess:
/// each axis's slice generated in (type, triangle) order and radix-sorted by position, the axes
/// in parallel.
NodeEvents sortedRootEvents(const std::vector<Triangle>& triangles,
                            const std::vector<uint8_t>& finite, uint32_t count) {
    // Each axis's slice of the result: two events per triangle, one if it is flat there.
    size_t flat[3] = {0, 0, 0};
    for (size_t i = 0; i < triangles.size(); ++i) {
        if (!finite[i]) continue;
        const Triangle& t = triangles[i];
        for (int a = 0; a < 3; ++a) flat[a] += t.p[0][a] == t.p[1][a] && t.p[1][a] == t.p[2][a];
    }
    NodeEvents root;
    size_t* begin = root.begin;
    for (int a = 0; a < 3; ++a) begin[a + 1] = begin[a] + 2 * size_t(count) - flat[a];
    padEvents(root.events, begin[3]);
    EventVector& events = root.events;
    auto make = [&](int a) {
        // Ends, then planars, then starts, each in triangle order: one pass writing to the
        // three runs, whose lengths are known.
        Event* end_out = events.data() + begin[a];
        Event* planar_out = end_out + (size_t(count) - flat[a]);
        Event* start_out = planar_out + flat[a];
        for (size_t i = 0; i < triangles.size(); ++i) {
            if (!finite[i]) continue;
            const Triangle& t = triangles[i];
            const float lo = std::min({t.p[0][a], t.p[1][a], t.p[2][a]}) + 0.0f;
            const float hi = std::max({t.p[0][a], t.p[1][a], t.p[2][a]}) + 0.0f;
            if (lo == hi) {
                *planar_out++ = Event(lo, uint32_t(i), kPlanar);
            } else {
                *end_out++ = Event(hi, uint32_t(i), kEnd);
                *start_out++ = Event(lo, uint32_t(i), kStart);
            }
        }
        radixSortAxis(events.data() + begin[a], begin[a + 1] - begin[a]);
    };
    tbb::parallel_invoke([&] { make(0); }, [&] { make(1); }, [&] { make(2); });
    return root;
}

/// Expected cost per ray of the finished tree (plain SAH: no empty-space factor), from a pass
/// over its nodes with the cells recomputed from the split planes: depth first, a node before
/// its left subtree and that before its right (the order of the sum), with an explicit stack
/// (a cache hit runs this pass too, so it is kept cheap).
double sahPass(const KdTree& tree, const KdBuildParams& params) {
    struct Item {
        uint32_t index;
        Aabb cell;
    };
    std::vector<Item> stack;
    stack.reserve(2 * size_t(kHardDepthLimit) + 2);
    stack.push_back({0, tree.bounds});
    double cost = 0.0;
    while (!stack.empty()) {
        const Item item = stack.back();
        stack.pop_back();
        const KdNode& node = tree.nodes[item.index];
        const double sa = surfaceArea(item.cell);
        if (node.isLeaf()) {
            cost += params.intersect_cost * double(node.triangleCount()) * sa;
            continue;
        }
        cost += params.traversal_cost * sa;
        Item left{node.leftChild(), item.cell}, right{node.leftChild() + 1, item.cell};
        left.cell.hi[node.axis()] = node.split();
        right.cell.lo[node.axis()] = node.split();
        stack.push_back(right);
        stack.push_back(left);
    }
    return cost;
}

}  // namespace

KdTree buildKdTree(const std::vector<Triangle>& triangles, const KdBuildParams& params) {
    const auto t0 = std::chrono::steady_clock::now();
    if (triangles.size() > size_t(kTriMask) + 1)
        throw std::runtime_error("kdtree: more than 2^30 triangles");
    KdTree tree;
    NodeEvents events;
    uint32_t count = 0;
    std::vector<uint8_t> finite(triangles.size());
    for (size_t i = 0; i < triangles.size(); ++i) {
        const Triangle& t = triangles[i];
        finite[i] = finiteTriangle(t);
        if (!finite[i]) continue;  // can never be hit; loaders reject these anyway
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
        events = sortedRootEvents(triangles, finite, count);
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

double kdBuildBytesPerTriangle() { return 3 * 6 * double(sizeof(Event)); }

double kdBuildScratchBytesPerTriangle() {
    return double(sizeof(decltype(Scratch::side)::value_type) +
                  sizeof(decltype(Scratch::slot)::value_type));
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
        s.sah_cost = sahPass(tree, params) / root_sa;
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
