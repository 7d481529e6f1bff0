// Helper of the configuration tests: every `KEY=VALUE` of a list must be refused by a
// registry with a ConfigError; the check of each error's text is the caller's.
#pragma once

#include <functional>
#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "rtl_model/params.h"

namespace rtsim::test {

/// Sets each of `sets` on `reg`; one that is accepted is a test failure, and for one refused
/// `check(key, message)` runs with the key (the text before '=') and the error's text.
inline void forEachRefusal(rtl::ParamRegistry& reg, std::initializer_list<const char*> sets,
                           const std::function<void(const std::string&, const std::string&)>& check) {
    for (const char* set : sets) {
        try {
            reg.set(set);
            ADD_FAILURE() << set << " accepted";
        } catch (const rtl::ConfigError& e) {
            const std::string s(set);
            check(s.substr(0, s.find('=')), e.what());
        }
    }
}

/// Each of `sets` is refused with an error that names its key.
inline void expectEachRefusedNamingItsKey(rtl::ParamRegistry& reg,
                                          std::initializer_list<const char*> sets) {
    forEachRefusal(reg, sets, [](const std::string& key, const std::string& what) {
        EXPECT_NE(what.find(key), std::string::npos) << what;
    });
}

}  // namespace rtsim::test
