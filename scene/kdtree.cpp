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
#include <stdexcept>
#include <string>

#include "scene/kdtree_clip.h"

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
};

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
void appendEvents(const Aabb& b, uint32_t tri, std::vector<Event>& out) {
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
};

class KdBuilder {
public:
    KdBuilder(const std::vector<Triangle>& tris, const KdBuildParams& params, KdTree& tree)
        : tris_(tris), params_(params), tree_(tree), side_(tris.size(), kBoth),
          box_(tris.size()) {}

    void build(std::vector<Event>& events, uint32_t count, const Aabb& cell, int depth_limit) {
        depth_limit_ = depth_limit;
        tree_.nodes.clear();
        tree_.nodes.emplace_back();
        buildNode(0, events, count, cell, 0);
    }

    uint32_t maxDepth() const { return max_depth_; }

private:
    SplitChoice findPlane(const std::vector<Event>& events, uint32_t n, const Aabb& cell) const {
        SplitChoice best;
        const double sa = surfaceArea(cell);
        const double kt = params_.traversal_cost;
        const double ki = params_.intersect_cost;
        const double lambda = params_.empty_bonus;
        best.cost = ki * double(n) * sa;  // the leaf: a split must beat it strictly
        size_t i = 0;
        const size_t m = events.size();
        while (i < m) {
            const int axis = events[i].axis;
            uint32_t nl = 0, nr = n;
            const float lo = cell.lo[axis], hi = cell.hi[axis];
            // Child areas as a function of the plane: 2 (e1 e2 + (e1 + e2) * length).
            const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
            const double e1 = double(cell.hi[a1]) - double(cell.lo[a1]);
            const double e2 = double(cell.hi[a2]) - double(cell.lo[a2]);
            const double cap = 2.0 * e1 * e2, side = 2.0 * (e1 + e2);
            while (i < m && events[i].axis == axis) {
                const float p = events[i].pos;
                uint32_t p_end = 0, p_planar = 0, p_start = 0;
                while (i < m && events[i].axis == axis && events[i].pos == p &&
                       events[i].type == kEnd) {
                    ++p_end;
                    ++i;
                }
                while (i < m && events[i].axis == axis && events[i].pos == p &&
                       events[i].type == kPlanar) {
                    ++p_planar;
                    ++i;
                }
                while (i < m && events[i].axis == axis && events[i].pos == p &&
                       events[i].type == kStart) {
                    ++p_start;
                    ++i;
                }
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
                    }
                }
                nl += p_start + p_planar;
            }
        }
        return best;
    }

    void makeLeaf(uint32_t index, const std::vector<Event>& events, int depth) {
        const size_t first = tree_.tri_ids.size();
        for (const Event& e : events)
            if (e.axis == 0 && e.type != kEnd) tree_.tri_ids.push_back(e.tri);
        std::sort(tree_.tri_ids.begin() + first, tree_.tri_ids.end());
        const size_t count = tree_.tri_ids.size() - first;
        if (count > kKdMaxPayload || first > 0xFFFFFFFFu)
            throw std::runtime_error("kdtree: leaf list too large for the 8-byte node format");
        tree_.nodes[index] = KdNode::makeLeaf(uint32_t(count), uint32_t(first));
        max_depth_ = std::max(max_depth_, uint32_t(depth));
    }

    void buildNode(uint32_t index, std::vector<Event>& events, uint32_t n, const Aabb& cell,
                   int depth) {
        SplitChoice split;
        if (n > 0 && depth < depth_limit_) split = findPlane(events, n, cell);
        if (!split.found) {
            makeLeaf(index, events, depth);
            return;
        }
        const int k = split.axis;
        const float p = split.pos;
        // Classify: every triangle starts as straddling, one pass over the split axis.
        for (const Event& e : events) side_[e.tri] = kBoth;
        for (const Event& e : events) {
            if (e.axis != k) continue;
            if (e.type == kEnd && e.pos <= p) side_[e.tri] = kLeftOnly;
            else if (e.type == kStart && e.pos >= p) side_[e.tri] = kRightOnly;
            else if (e.type == kPlanar) {
                if (e.pos < p || (e.pos == p && split.planar_left)) side_[e.tri] = kLeftOnly;
                else side_[e.tri] = kRightOnly;
            }
        }
        // Split the sorted events of one-sided triangles, recover the clipped bounds of the
        // straddling ones from their events.
        std::vector<Event> left_only, right_only;
        left_only.reserve(events.size());
        right_only.reserve(events.size());
        std::vector<uint32_t> both;
        uint32_t n_left = 0, n_right = 0;
        for (const Event& e : events) {
            const Side s = Side(side_[e.tri]);
            if (s == kLeftOnly) {
                left_only.push_back(e);
                if (e.axis == 0 && e.type != kEnd) ++n_left;
            } else if (s == kRightOnly) {
                right_only.push_back(e);
                if (e.axis == 0 && e.type != kEnd) ++n_right;
            } else {
                Aabb& b = box_[e.tri];
                if (e.type != kEnd) b.lo[e.axis] = e.pos;
                if (e.type != kStart) b.hi[e.axis] = e.pos;
                if (e.axis == 0 && e.type != kEnd) both.push_back(e.tri);
            }
        }
        std::vector<Event>().swap(events);  // the parent's events are no longer needed
        Aabb left_cell = cell, right_cell = cell;
        left_cell.hi[k] = p;
        right_cell.lo[k] = p;
        std::vector<Event> new_left, new_right;
        for (uint32_t t : both) {
            const Aabb& b = box_[t];
            Aabb bl, br;
            if (params_.perfect_splits) {
                const Triangle& tri = tris_[t];
                bl = intersectBoxes(clipTriangleToBox(tri.p[0], tri.p[1], tri.p[2], left_cell), b);
                br = intersectBoxes(clipTriangleToBox(tri.p[0], tri.p[1], tri.p[2], right_cell), b);
                if (bl.empty() && br.empty()) {
                    // Only possible through rounding on a sliver: keep it on both sides.
                    bl = intersectBoxes(b, left_cell);
                    br = intersectBoxes(b, right_cell);
                }
            } else {
                bl = intersectBoxes(b, left_cell);
                br = intersectBoxes(b, right_cell);
            }
            if (!bl.empty()) {
                appendEvents(bl, t, new_left);
                ++n_left;
            }
            if (!br.empty()) {
                appendEvents(br, t, new_right);
                ++n_right;
            }
        }
        std::sort(new_left.begin(), new_left.end(), eventLess);
        std::sort(new_right.begin(), new_right.end(), eventLess);
        std::vector<Event> events_left(left_only.size() + new_left.size());
        std::merge(left_only.begin(), left_only.end(), new_left.begin(), new_left.end(),
                   events_left.begin(), eventLess);
        std::vector<Event>().swap(left_only);
        std::vector<Event>().swap(new_left);
        std::vector<Event> events_right(right_only.size() + new_right.size());
        std::merge(right_only.begin(), right_only.end(), new_right.begin(), new_right.end(),
                   events_right.begin(), eventLess);
        std::vector<Event>().swap(right_only);
        std::vector<Event>().swap(new_right);

        const size_t left_index = tree_.nodes.size();
        if (left_index + 1 > kKdMaxPayload)
            throw std::runtime_error("kdtree: more nodes than the 8-byte node format addresses");
        tree_.nodes.emplace_back();
        tree_.nodes.emplace_back();
        tree_.nodes[index] = KdNode::makeInner(k, p, uint32_t(left_index));
        buildNode(uint32_t(left_index), events_left, n_left, left_cell, depth + 1);
        buildNode(uint32_t(left_index + 1), events_right, n_right, right_cell, depth + 1);
    }

    static Aabb intersectBoxes(const Aabb& a, const Aabb& b) {
        Aabb r;
        r.lo = glm::max(a.lo, b.lo);
        r.hi = glm::min(a.hi, b.hi);
        return r.empty() ? Aabb{} : r;
    }

    const std::vector<Triangle>& tris_;
    const KdBuildParams& params_;
    KdTree& tree_;
    std::vector<uint8_t> side_;  ///< per triangle: classification in the current node
    std::vector<Aabb> box_;      ///< per triangle: clipped bounds in the current node
    int depth_limit_ = 0;
    uint32_t max_depth_ = 0;
};

bool finiteTriangle(const Triangle& t) {
    for (const glm::vec3& p : t.p)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
    return true;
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
    std::vector<Event> events;
    uint32_t count = 0;
    for (size_t i = 0; i < triangles.size(); ++i) {
        const Triangle& t = triangles[i];
        if (!finiteTriangle(t)) continue;  // can never be hit; loaders reject these anyway
        Aabb b;
        for (const glm::vec3& p : t.p) b.extend(p);
        tree.bounds.extend(b);
        ++count;
    }
    events.reserve(size_t(count) * 6);
    for (size_t i = 0; i < triangles.size(); ++i) {
        const Triangle& t = triangles[i];
        if (!finiteTriangle(t)) continue;
        Aabb b;
        for (const glm::vec3& p : t.p) b.extend(p);
        appendEvents(b, uint32_t(i), events);
    }
    std::sort(events.begin(), events.end(), eventLess);

    int limit = params.max_depth;
    if (limit <= 0)
        limit = int(std::lround(8.0 + 1.3 * std::log2(double(std::max<uint32_t>(count, 1)))));
    limit = std::min(limit, kHardDepthLimit);

    KdBuilder builder(triangles, params, tree);
    builder.build(events, count, tree.bounds, limit);

    KdBuildStats& s = tree.stats;
    s.triangles = triangles.size();
    s.nodes = tree.nodes.size();
    for (const KdNode& n : tree.nodes) {
        if (n.isLeaf()) {
            ++s.leaves;
            if (n.triangleCount() == 0) ++s.empty_leaves;
        } else {
            ++s.inner_nodes;
        }
    }
    s.max_depth = builder.maxDepth();
    s.depth_limit = uint32_t(limit);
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
    s.build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return tree;
}

}  // namespace rtsim
