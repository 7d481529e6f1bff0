// Result folders that cannot be written: a full disk (a file-size limit, and where this test
// may mount one, a tiny tmpfs) and a read-only folder give a clear error naming the file, exit
// status 2, and no result that looks complete: no stats.json / golden.json (the files written
// last, which say a run finished), no temporary files left behind.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "support/test_support.h"

namespace fs = std::filesystem;

namespace rtsim {
namespace {

using test::makeTempDir;
using test::rtsimBinary;
using test::runShell;

/// The files under `dir` whose name marks an unfinished write (produceFileAtomic's temporaries).
std::vector<std::string> temporaries(const std::string& dir) {
    std::vector<std::string> out;
    if (!fs::exists(dir)) return out;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.path().filename().string().rfind(".tmp-", 0) == 0) out.push_back(e.path().string());
    return out;
}

void expectCleanRefusal(const test::RunResult& r, const std::string& out, const std::string& finished,
                        const std::string& why) {
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(out), std::string::npos) << "the error names no file: " << r.output;
    EXPECT_FALSE(fs::exists(out + "/" + finished)) << r.output;
    EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
}

TEST(WriteFailure, FullDiskIsAClearErrorAndNoFinishedResult) {
    // A file-size limit of 16 KiB with SIGXFSZ ignored: every write past it fails with EFBIG,
    // as a full disk fails with ENOSPC.
    const std::string dir = makeTempDir("write_full");
    for (const auto& [cmd, finished] : {std::pair<std::string, std::string>{"run", "stats.json"},
                                        {"golden", "golden.json"}}) {
        const std::string out = dir + "/" + cmd;
        const auto r = runShell("bash -c \"trap '' XFSZ; ulimit -f 16; exec " + rtsimBinary() + " " + cmd +
                                " cornell --width 256 --height 256 --no-cache --out " + out + "\"");
        expectCleanRefusal(r, out, finished, "File too large");
    }
}

/// Mount a tmpfs of `options` at `dir` (root only; false where mounting is not permitted).
bool mountTmpfs(const std::string& dir, const std::string& options) {
    if (geteuid() != 0) return false;
    return runShell("mount -t tmpfs -o " + options + " rtsim-test " + dir).status == 0;
}

TEST(WriteFailure, ReadOnlyAndFullFileSystems) {
    const std::string dir = makeTempDir("write_fs");
    const std::string ro = dir + "/ro", small = dir + "/small";
    fs::create_directories(ro);
    fs::create_directories(small);
    const bool mounted_ro = mountTmpfs(ro, "ro,size=1m");
    if (!mounted_ro && geteuid() == 0) GTEST_SKIP() << "cannot mount a tmpfs here (no CAP_SYS_ADMIN)";
    if (!mounted_ro) fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    const auto r_ro = runShell(rtsimBinary() + " run cornell --width 16 --height 16 --no-cache --out " + ro + "/out");
    expectCleanRefusal(r_ro, ro + "/out", "stats.json", "cannot create output directory");
    if (mounted_ro) {
        runShell("umount " + ro);
        // A 48 KiB file system: the chip's images of a 256 x 256 frame do not fit.
        ASSERT_TRUE(mountTmpfs(small, "size=48k"));
        const auto r_full = runShell(rtsimBinary() + " run cornell --width 256 --height 256 --no-cache --out " +
                                     small + "/out");
        expectCleanRefusal(r_full, small + "/out", "stats.json", "No space left on device");
        runShell("umount " + small);
    } else {
        fs::permissions(ro, fs::perms::owner_all);
    }
}

}  // namespace
}  // namespace rtsim
