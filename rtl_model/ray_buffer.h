// The pipeline's ray buffer: the on-chip SRAM holding the rays of every packet in flight
// (threads x lanes), written by the traversal unit when it accepts a packet and read by the
// intersection unit for each job. Functional storage only: the reading unit's pipeline models
// the read latency.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "datapath/intersect_triangle.h"
#include "datapath/ray.h"
#include "rtl_model/payloads.h"

namespace rtsim::rtl {

class RayBuffer {
public:
    /// `threads` packet slots of `lanes` rays each (lanes <= kMaxPacketLanes).
    RayBuffer(int threads, int lanes) : threads_(threads), lanes_(lanes) {
        if (threads < 1 || lanes < 1 || lanes > kMaxPacketLanes)
            throw std::invalid_argument("RayBuffer: expected threads >= 1 and 1 <= lanes <= " +
                                        std::to_string(kMaxPacketLanes));
        rays_.resize(size_t(threads) * size_t(lanes));
        valid_.assign(rays_.size(), false);
    }

    int threads() const { return threads_; }
    int lanes() const { return lanes_; }

    /// Store lane `lane` of thread `thread` (the ray must be traceable: datapath isTraceable);
    /// the per-ray constants of the triangle tests are computed here, once per ray.
    void write(int thread, int lane, const Ray& ray) {
        size_t i = index(thread, lane);
        rays_[i] = prepareRay(ray);
        valid_[i] = true;
    }
    /// Mark a thread's lanes free (its packet left the pipeline).
    void release(int thread) {
        for (int l = 0; l < lanes_; ++l) valid_[index(thread, l)] = false;
    }
    bool valid(int thread, int lane) const { return valid_[index(thread, lane)]; }
    /// The prepared ray of a lane; a logic_error if the lane holds no ray.
    const PreparedRay& ray(int thread, int lane) const {
        size_t i = index(thread, lane);
        if (!valid_[i])
            throw std::logic_error("RayBuffer: thread " + std::to_string(thread) + " lane " +
                                   std::to_string(lane) + " holds no ray");
        return rays_[i];
    }

private:
    size_t index(int thread, int lane) const {
        if (thread < 0 || thread >= threads_ || lane < 0 || lane >= lanes_)
            throw std::out_of_range("RayBuffer: thread " + std::to_string(thread) + " lane " +
                                    std::to_string(lane) + " out of range");
        return size_t(thread) * size_t(lanes_) + size_t(lane);
    }
    int threads_, lanes_;
    std::vector<PreparedRay> rays_;
    std::vector<bool> valid_;
};

}  // namespace rtsim::rtl
