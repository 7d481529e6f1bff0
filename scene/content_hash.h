// A 64-bit content hash over bytes, used to key and verify cached kd-trees (sim/run/
// kdtree_cache.h) and to compare trees built with different thread counts. Not a
// cryptographic hash: it detects accidental corruption and distinguishes inputs, it does not
// resist a forger. Fast (8 bytes per step) and the same on every little-endian machine.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace rtsim {

/// An incremental hash: feed bytes, words and strings in order, read value().
class ContentHash {
public:
    explicit ContentHash(uint64_t seed = 0x9E3779B97F4A7C15ull) : a_(seed), b_(~seed) {}

    ContentHash& bytes(const void* data, size_t n) {
        const auto* p = static_cast<const uint8_t*>(data);
        size_t i = 0;
        for (; i + 8 <= n; i += 8) {
            uint64_t w;
            std::memcpy(&w, p + i, 8);
            step(w);
        }
        uint64_t tail = 0;
        if (n > i) std::memcpy(&tail, p + i, n - i);
        step(tail ^ (uint64_t(n - i) << 56));
        return word(n);
    }
    ContentHash& word(uint64_t w) {
        step(w);
        return *this;
    }
    ContentHash& text(const std::string& s) { return bytes(s.data(), s.size()); }
    template <class T>
    ContentHash& array(const std::vector<T>& v) {
        return bytes(v.data(), v.size() * sizeof(T));
    }

    uint64_t value() const {
        uint64_t h = a_ ^ rotl(b_, 29);
        h ^= h >> 33;
        h *= 0xFF51AFD7ED558CCDull;
        h ^= h >> 33;
        h *= 0xC4CEB9FE1A85EC53ull;
        h ^= h >> 33;
        return h;
    }

private:
    static uint64_t rotl(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
    void step(uint64_t w) {
        a_ = rotl(a_ ^ w, 31) * 0x9E3779B97F4A7C15ull;
        b_ = rotl(b_ + w, 27) * 0xC2B2AE3D27D4EB4Full + a_;
    }
    uint64_t a_, b_;
};

}  // namespace rtsim
