// The ring-buffer queue units keep their internal queues in (rtl_model/fifo.h), checked
// against std::deque on random operation sequences, and its misuse errors.
#include "rtl_model/fifo.h"

#include <gtest/gtest.h>

#include <deque>
#include <random>
#include <stdexcept>
#include <string>

namespace rtsim::rtl {
namespace {

TEST(Fifo, KeepsOrderAcrossWrapAndGrowth) {
    Fifo<int> q;
    EXPECT_TRUE(q.empty());
    for (int i = 0; i < 3; ++i) q.push_back(i);
    q.pop_front();  // head moves: the next pushes wrap around the 4-slot buffer
    for (int i = 3; i < 10; ++i) q.push_back(i);  // grows twice while wrapped
    ASSERT_EQ(q.size(), 9u);
    for (size_t i = 0; i < q.size(); ++i) EXPECT_EQ(q[i], int(i) + 1);
    EXPECT_EQ(q.front(), 1);
    EXPECT_EQ(q.back(), 9);
}

TEST(Fifo, MatchesDequeOnRandomOperations) {
    std::mt19937 rng(7);
    Fifo<std::string> q;
    std::deque<std::string> ref;
    for (int step = 0; step < 20000; ++step) {
        const unsigned op = rng() % 7;
        if (op < 4 || ref.empty()) {
            const std::string v = std::to_string(step);
            q.push_back(v);
            ref.push_back(v);
        } else if (op < 6) {
            q.pop_front();
            ref.pop_front();
        } else {
            q.pop_back();
            ref.pop_back();
        }
        ASSERT_EQ(q.size(), ref.size());
        if (!ref.empty()) {
            ASSERT_EQ(q.front(), ref.front());
            ASSERT_EQ(q.back(), ref.back());
            const size_t i = rng() % ref.size();
            ASSERT_EQ(q[i], ref[i]);
        }
    }
    for (size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(q[i], ref[i]);
}

TEST(Fifo, MisuseThrows) {
    Fifo<int> q;
    EXPECT_THROW(q.pop_front(), std::logic_error);
    EXPECT_THROW(q.pop_back(), std::logic_error);
}

}  // namespace
}  // namespace rtsim::rtl
