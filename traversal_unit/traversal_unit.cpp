// The traversal unit's clocked behaviour (see the contract in traversal_unit.h).
#include "traversal_unit/traversal_unit.h"
#include "traversal_unit/traversal_timing.h"

#include <algorithm>
#include <stdexcept>

#include "datapath/chip_formats.h"
#include "rtl_model/params.h"
#include "rtl_model/stats.h"

namespace rtsim::tu {

namespace {

int lowestLane(uint64_t m) {
    return __builtin_ctzll(m);
}

}  // namespace

TraversalUnit::TraversalUnit(sc_core::sc_module_name name, const TraversalUnitConfig& cfg,
                             rtl::RayBuffer& rays)
    : sc_core::sc_module(name),
      clk("clk"),
      cfg_(rtl::validated(cfg, std::string(basename()))),
      rays_(rays),
      threads_(cfg_.threads),
      precision_(chipTraversalPrecision(cfg_.format, cfg_.intersection_format)),
      stack_(std::string(basename()), cfg_.threads, cfg_.stack_depth) {
    if (cfg_.two_level) {
        if (precision_)
            throw std::invalid_argument(std::string(this->name()) +
                                        ": two-level scenes are traversed in float only");
        levels_.resize(cfg_.threads);
    }
    if (precision_) {
        format_lanes_.resize(cfg_.threads);
        for (FormatLanes& f : format_lanes_) f.precision = *precision_;
    }
    if (rays_.threads() < int(cfg_.threads) || rays_.lanes() < int(cfg_.lanes))
        throw std::invalid_argument(std::string(this->name()) +
                                    ": the ray buffer is smaller than threads x lanes");
    rtl::perCycleActivity(*this, stats_);
    perCycle(&cycle_);
    SC_METHOD(tick);
    sensitive << clk.pos();
    dont_initialize();
}

void TraversalUnit::bind(rtl::Channel<rtl::RayPacket>& packets,
                         rtl::Channel<rtl::PacketResult>& results,
                         rtl::Channel<rtl::LeafRequest>& leaves,
                         rtl::Channel<rtl::IntersectionResult>& hits,
                         rtl::Channel<rtl::MemRequest>& node_req,
                         rtl::Channel<rtl::MemResponse>& node_resp) {
    packet_in = &packets;
    result_out = &results;
    leaf_out = &leaves;
    hit_in = &hits;
    node_req_out = &node_req;
    node_resp_in = &node_resp;
}

bool TraversalUnit::idle() const {
    for (const Thread& th : threads_)
        if (th.state != State::Free) return false;
    return true;
}

void TraversalUnit::tick() {
    if (!packet_in || !result_out || !leaf_out || !hit_in || !node_req_out || !node_resp_in ||
        (cfg_.two_level && (!transform_out || !transform_in)))
        throw std::logic_error(std::string(name()) + ": channels not bound");
    ++stats_.cycles;
    busy_ = false;
    acted_ = false;
    output_blocked_ = false;
    takeNodeResponses();
    takeResults();
    if (cfg_.two_level) takeTransformResults();
    startStep();
    doActions();
    output();
    accept();
    sendRequests();
    account();
    ++cycle_;
}

void TraversalUnit::takeNodeResponses() {
    while (node_resp_in->canPop()) {
        rtl::MemResponse r = node_resp_in->pop();
        if (r.tag >= threads_.size() || threads_[r.tag].state != State::WaitNode)
            throw std::logic_error(std::string(name()) + ": node response with unknown tag " +
                                   std::to_string(r.tag));
        Thread& th = threads_[r.tag];
        if (r.write || r.size != 8 || r.addr != nodeAddr(int(r.tag), walkOf(int(r.tag)).at().node))
            throw std::logic_error(std::string(name()) + ": node response does not match");
        th.node_data = decodeKdNode(r.data.data());
        th.state = State::WaitStep;
        step_queue_.push_back(int(r.tag));
        ++progress_;
    }
}

void TraversalUnit::takeResults() {
    while (hit_in->canPop()) {
        rtl::IntersectionResult r = hit_in->pop();
        if (r.thread >= threads_.size() || threads_[r.thread].state != State::WaitLeaf ||
            threads_[r.thread].pending == 0 || (r.lane_mask & ~threads_[r.thread].leaf_mask) ||
            (r.hit_mask & ~r.lane_mask))
            throw std::logic_error(std::string(name()) + ": unexpected result for thread " +
                                   std::to_string(r.thread));
        Thread& th = threads_[r.thread];
        ++stats_.intersection_results;
        ++progress_;
        walkOf(int(r.thread)).takeResult(r.hit_mask, r.candidates);
        if (--th.pending == 0) {
            th.state = State::PopDue;
            th.action_cycle = cycle_ + 1;
            next_action_ = std::min(next_action_, th.action_cycle);
        }
    }
}

void TraversalUnit::startStep() {
    if (step_queue_.empty()) return;
    const int t = step_queue_.front();
    step_queue_.pop_front();
    step(t);
    busy_ = true;
    acted_ = true;
    ++progress_;
    step_busy_until_ = std::max(step_busy_until_, cycle_ + cfg_.step_latency);
}

void TraversalUnit::step(int t) {
    Thread& th = threads_[size_t(t)];
    const KdNode& n = th.node_data;
    th.state = State::Stepping;
    th.action_cycle = cycle_ + stepToAction(cfg_);
    next_action_ = std::min(next_action_, th.action_cycle);
    const bool top = cfg_.two_level && !levels_[size_t(t)].in_object;  // the top-level tree
    PacketWalk& walk = walkOf(t);
    if (n.isLeaf()) {
        const bool empty = n.triangleCount() == 0;
        if (top) {  // a leaf of instances: enter them, or pop
            ++(empty ? stats_.top_level_empty_leaves : stats_.top_level_leaves);
            th.action = empty ? Action::Pop : Action::Instances;
        } else if (empty) {
            ++stats_.empty_leaves_visited;
            th.action = Action::Pop;
        } else {
            ++stats_.leaves_visited;
            stats_.lane_leaf_visits += uint64_t(rtl::laneCount(walk.at().mask));
            th.action = Action::LeafRequest;
        }
        return;
    }
    if (top) {
        ++stats_.top_level_steps;
    } else {
        ++stats_.traversal_steps;
        stats_.lane_steps += uint64_t(rtl::laneCount(walk.at().mask));
    }
    const PacketStep s =
        precision_ ? walk.stepInFormat(n, format_lanes_[size_t(t)]) : walk.step(n);
    if (s.push) {
        stack_.push(unsigned(t), s.deferred);
        syncStackStats();
    }
    th.action = s.descend ? Action::NodeRequest : Action::Pop;
}

void TraversalUnit::doActions() {
    if (cycle_ < next_action_) return;  // no thread's action is due
    uint64_t next = kNoAction;
    for (size_t i = 0; i < threads_.size(); ++i) {
        Thread& th = threads_[i];
        const int t = int(i);
        if (th.state == State::PopDue && th.action_cycle <= cycle_) {
            acted_ = true;
            pop(t);
        } else if (th.state == State::Stepping && th.action_cycle <= cycle_) {
            acted_ = true;
            switch (th.action) {
                case Action::NodeRequest:
                    requestNode(t);
                    break;
                case Action::Pop:
                    pop(t);
                    break;
                case Action::LeafRequest: {
                    rtl::LeafRequest q;
                    q.thread = uint16_t(t);
                    q.first = th.node_data.firstTriangle();
                    q.count = th.node_data.triangleCount();
                    q.lane_mask = walkOf(t).at().mask;
                    q.tag = uint32_t(t);
                    if (cfg_.two_level) {
                        q.record_base = levels_[i].record_base;
                        q.id_base = levels_[i].id_base;
                    }
                    leaf_queue_.push_back(q);
                    th.state = State::WaitLeaf;
                    th.pending = q.count;
                    th.leaf_mask = q.lane_mask;
                    break;
                }
                case Action::Instances: {
                    Level& lv = levels_[i];
                    lv.leaf_first = th.node_data.firstTriangle();
                    lv.leaf_count = th.node_data.triangleCount();
                    lv.leaf_next = 0;
                    lv.leaf_lanes = th.walk.at().mask;
                    enterNextInstance(t);
                    break;
                }
            }
        }
        if ((th.state == State::Stepping || th.state == State::PopDue) && th.action_cycle > cycle_)
            next = std::min(next, th.action_cycle);
    }
    next_action_ = next;
}

void TraversalUnit::pop(int t) {
    const unsigned ut = unsigned(t);
    const bool in_object = !levels_.empty() && levels_[size_t(t)].in_object;
    const unsigned base = in_object ? levels_[size_t(t)].stack_base : 0;
    const bool next = walkOf(t).pop([&] { return stack_.size(ut) > base; },
                                  [&] {
                                      const StackEntry e = stack_.pop(ut);
                                      syncStackStats();
                                      return e;
                                  },
                                  stats_.early_terminated_lanes,
                                  precision_ ? &format_lanes_[size_t(t)] : nullptr);
    if (next)
        requestNode(t);
    else if (in_object)
        leaveObject(t);
    else
        finish(t);
}

void TraversalUnit::enterNextInstance(int t) {
    Thread& th = threads_[size_t(t)];
    Level& lv = levels_[size_t(t)];
    const uint64_t lanes = lv.leaf_lanes & th.walk.active;  // any-hit: occluded lanes stay out
    if (lv.leaf_next == lv.leaf_count || lanes == 0) {
        pop(t);  // the top-level walk goes on
        return;
    }
    rtl::TransformJob job;
    job.thread = uint16_t(t);
    job.list_index = lv.leaf_first + lv.leaf_next++;
    job.lane_mask = lanes;
    for (uint64_t m = lanes; m; m &= m - 1) {
        const size_t l = size_t(lowestLane(m));
        job.rays[l] = lv.world[l];
    }
    transform_queue_.push_back(job);
    th.state = State::WaitTransform;
    ++stats_.instance_visits;
    stats_.lane_instance_visits += rtl::laneCount(lanes);
}

void TraversalUnit::takeTransformResults() {
    while (transform_in->canPop()) {
        const rtl::TransformResult& r = transform_in->front();
        if (r.thread >= threads_.size() || threads_[r.thread].state != State::WaitTransform)
            throw std::logic_error(std::string(name()) + ": transform result for thread " +
                                   std::to_string(r.thread) + " that waits for none");
        const int t = int(r.thread);
        Thread& th = threads_[size_t(t)];
        Level& lv = levels_[size_t(t)];
        rtl::RayPacket p;
        p.id = th.packet_id;
        p.kind = th.kind;
        const uint64_t lanes = r.record.node_count ? r.lane_mask : 0;  // an empty object: none
        for (uint64_t m = lanes; m; m &= m - 1) {
            const size_t l = size_t(lowestLane(m));
            p.rays[l] = r.rays[l];
            if (isTraceable(r.rays[l])) p.lane_mask |= uint64_t(1) << l;
        }
        const Aabb bounds{r.record.bounds_lo, r.record.bounds_hi};
        const uint64_t traceable = lv.object.begin(p, bounds, r.record.root_node);
        lv.object.best = th.walk.best;  // the lanes' best hits so far bound the object walk
        for (uint64_t m = traceable; m; m &= m - 1) {
            const int l = lowestLane(m);
            rays_.write(t, l, p.rays[size_t(l)]);
        }
        lv.in_object = true;
        lv.stack_base = stack_.size(unsigned(t));
        lv.instance = r.instance;
        lv.record_base = r.record.record_base;
        lv.id_base = r.record.first_triangle;
        transform_in->pop();
        ++progress_;
        if (lv.object.active)
            requestNode(t);
        else
            leaveObject(t);  // no lane enters the object's root cell
    }
}

void TraversalUnit::leaveObject(int t) {
    Thread& th = threads_[size_t(t)];
    Level& lv = levels_[size_t(t)];
    const PacketWalk& obj = lv.object;
    for (uint64_t m = obj.lane_mask; m; m &= m - 1) {
        const size_t l = size_t(lowestLane(m));
        if (obj.best[l].prim == th.walk.best[l].prim) continue;  // no hit in this instance
        th.walk.best[l] = obj.best[l];
        lv.hit_instance[l] = lv.instance;
        if (th.walk.any_hit) th.walk.active &= ~(uint64_t(1) << l);
    }
    stack_.truncate(unsigned(t), lv.stack_base);  // an occluded packet's entries are dropped
    lv.in_object = false;
    enterNextInstance(t);
}

void TraversalUnit::finish(int t) {
    Thread& th = threads_[size_t(t)];
    th.state = State::Done;
    th.action_cycle = cycle_;
    ++done_threads_;
    th.done_seq = done_seq_++;
}

void TraversalUnit::output() {
    if (done_threads_ == 0) return;
    int best = -1;
    for (size_t i = 0; i < threads_.size(); ++i) {
        const Thread& th = threads_[i];
        if (th.state == State::Done && th.action_cycle < cycle_ &&
            (best < 0 || th.done_seq < threads_[size_t(best)].done_seq))
            best = int(i);
    }
    if (best < 0) return;
    if (!result_out->canPush()) {
        output_blocked_ = true;
        return;
    }
    Thread& th = threads_[size_t(best)];
    rtl::PacketResult r = th.walk.result(th.packet_id, th.kind);
    if (cfg_.two_level) r.instance = levels_[size_t(best)].hit_instance;
    result_out->push(r);
    ++stats_.results;
    busy_ = true;
    ++progress_;
    rays_.release(best);
    stack_.clear(unsigned(best));
    th.state = State::Free;
    --done_threads_;
}

void TraversalUnit::accept() {
    if (!packet_in->canPop()) return;
    int t = -1;
    for (size_t i = 0; i < threads_.size(); ++i)
        if (threads_[i].state == State::Free) {
            t = int(i);
            break;
        }
    if (t < 0) {
        ++stats_.slots_full_cycles;
        return;
    }
    const rtl::RayPacket& p = packet_in->front();
    if (cfg_.lanes < 64 && (p.lane_mask >> cfg_.lanes) != 0)
        throw std::logic_error(std::string(name()) + ": packet " + std::to_string(p.id) +
                               " uses lanes beyond " + std::to_string(cfg_.lanes));
    if (accept_observer_) accept_observer_(cycle_, p);
    Thread& th = threads_[size_t(t)];
    th = Thread{};
    th.packet_id = p.id;
    th.kind = p.kind;
    const uint64_t traceable =
        precision_ ? th.walk.beginInFormat(p, cfg_.root_bounds, format_lanes_[size_t(t)])
                   : th.walk.begin(p, cfg_.root_bounds);
    // The intersection unit reads a flattened walk's rays as accepted; a two-level walk's leaves
    // are an object's, whose rays are written when the instance is entered (the world rays
    // wait in the thread's level state).
    if (!cfg_.two_level) {
        for (uint64_t m = traceable; m; m &= m - 1) {
            const int l = lowestLane(m);
            rays_.write(t, l, p.rays[size_t(l)]);
        }
    } else {
        Level& lv = levels_[size_t(t)];
        lv.in_object = false;
        for (uint64_t m = traceable; m; m &= m - 1) {
            const size_t l = size_t(lowestLane(m));
            lv.world[l] = p.rays[l];
            lv.hit_instance[l] = 0;
        }
    }
    packet_in->pop();
    ++stats_.packets;
    stats_.rays += uint64_t(rtl::laneCount(th.walk.lane_mask));
    ++progress_;
    if (th.walk.active)
        requestNode(t);
    else
        finish(t);  // no lane enters the tree: the result leaves next cycle
}

void TraversalUnit::requestNode(int t) {
    threads_[size_t(t)].state = State::WaitNode;
    node_queue_.push_back(t);
}

void TraversalUnit::sendRequests() {
    bool waited = false;
    while (!node_queue_.empty()) {
        if (!node_req_out->canPush()) {
            waited = true;
            break;
        }
        const int t = node_queue_.front();
        node_queue_.pop_front();
        rtl::MemRequest q;
        q.addr = nodeAddr(t, walkOf(t).at().node);
        q.size = 8;
        q.tag = uint32_t(t);
        node_req_out->push(q);
        ++stats_.node_requests;
        stats_.node_bytes_requested += 8;
    }
    if (rtl::sendWhileRoom(leaf_queue_, *leaf_out)) waited = true;
    if (cfg_.two_level && rtl::sendWhileRoom(transform_queue_, *transform_out)) waited = true;
    if (waited) ++stats_.request_full_cycles;
}

void TraversalUnit::account() {
    stats_.countCycle(busy_ || cycle_ < step_busy_until_, output_blocked_,
                      [this] { return !idle(); });
}

uint64_t TraversalUnit::quietCycles() const {
    // Every change but a thread's due action and a step is a channel operation (which wakes
    // the unit); so after an edge without either, the next edges repeat it until one of the
    // cycles the threads wait for, or the end of the step datapath's busy time.
    if (acted_ || !step_queue_.empty()) return 0;
    // A condition that flips at cycle T (the first edge it holds or stops holding in) matters
    // if T is the next edge or later (cycle_ is the next edge's cycle). A thread's due action
    // (next_action_, every action then being later than the edge just run) is one; a result
    // finished now leaves next edge, but finishing is an action or follows a packet's accept
    // (a channel operation), so it never ends a quiet edge.
    rtl::NextFlip flip(cycle_);
    flip.at(step_busy_until_);  // busy while cycle_ < step_busy_until_
    if (next_action_ != kNoAction) flip.at(next_action_);  // acts once action_cycle <= cycle_
    return flip.quietCycles();
}

void TraversalUnit::syncStackStats() {
    const rtl::StackCounters& c = stack_.counters();
    stats_.stack_pushes = c.pushes;
    stats_.stack_pops = c.pops;
    stats_.max_stack_depth = c.max_depth_used;
}

std::string TraversalUnit::describe() const {
    std::string out;
    for (size_t i = 0; i < threads_.size(); ++i) {
        const Thread& th = threads_[i];
        if (th.state == State::Free) continue;
        std::string line = "thread " + std::to_string(i) + " packet " +
                           std::to_string(th.packet_id) + " (" + rtl::rayKindName(th.kind) + ", " +
                           std::to_string(rtl::laneCount(walkOf(int(i)).at().mask)) +
                           " lanes at node " + std::to_string(walkOf(int(i)).at().node) +
                           (cfg_.two_level ? (levels_[i].in_object
                                                  ? " of instance " +
                                                        std::to_string(levels_[i].instance)
                                                  : std::string(" of the top level"))
                                           : std::string()) +
                           ", stack " +
                           std::to_string(stack_.size(unsigned(i))) + "): ";
        const bool queued =
            std::find(node_queue_.begin(), node_queue_.end(), int(i)) != node_queue_.end();
        switch (th.state) {
            case State::WaitNode:
                line += "waiting node " + std::to_string(walkOf(int(i)).at().node) +
                        (queued ? " (request not sent: node_req_out full)" : "");
                break;
            case State::WaitStep:
                line += "node taken, waiting for the step datapath";
                break;
            case State::Stepping:
                line += "stepping (action at cycle " + std::to_string(th.action_cycle) + ")";
                break;
            case State::WaitLeaf:
                line += "waiting " + std::to_string(th.pending) + " leaf results";
                break;
            case State::PopDue:
                line += "leaf done, stack pop due";
                break;
            case State::WaitTransform:
                line += "waiting for the transformation unit";
                break;
            case State::Done:
                line += "result waiting for output";
                break;
            case State::Free:
                break;
        }
        out += line + "\n";
    }
    return out;
}

void TraversalUnit::registerStats(rtl::StatsRegistry& reg, const std::string& prefix) const {
    registerTraversalUnitStats(reg, prefix, stats_, cfg_.lanes, cfg_.two_level);
}

}  // namespace rtsim::tu
