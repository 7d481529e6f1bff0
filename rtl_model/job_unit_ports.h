// The ports of a unit that takes jobs, reads memory for each and returns one result per job:
// the intersection unit (triangle tests) and the transformation unit (ray transforms). The
// unit's header says what its jobs, results and memory reads are; this is the one binding of
// the four channels and the one check that they are bound.
#pragma once

#include <stdexcept>
#include <string>

#include "rtl_model/channel.h"
#include "rtl_model/payloads.h"

namespace rtsim::rtl {

template <class Job, class Result>
struct JobUnitPorts {
    /// Jobs in (at most one taken per cycle).
    Channel<Job>* job_in = nullptr;
    /// One result out per job.
    Channel<Result>* result_out = nullptr;
    /// The jobs' memory reads (within one line each), to the unit's cache port.
    Channel<MemRequest>* mem_req_out = nullptr;
    /// Their data (write acknowledgements are not expected).
    Channel<MemResponse>* mem_resp_in = nullptr;

    /// Bind the four channels.
    void bind(Channel<Job>& jobs, Channel<Result>& results, Channel<MemRequest>& mem_req,
              Channel<MemResponse>& mem_resp) {
        job_in = &jobs;
        result_out = &results;
        mem_req_out = &mem_req;
        mem_resp_in = &mem_resp;
    }

  protected:
    /// Throws std::logic_error naming `unit` unless every channel is bound.
    void checkBound(const char* unit) const {
        if (!job_in || !result_out || !mem_req_out || !mem_resp_in)
            throw std::logic_error(std::string(unit) + ": channels not bound");
    }
};

}  // namespace rtsim::rtl
