// `rtsim plot` on a small results.csv: line, bar and Pareto PNGs, and errors naming the column.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace fs = std::filesystem;
using rtsim::test::makeTempDir;
using rtsim::test::runRtsim;

namespace {

/// A results.csv as `rtsim sweep` writes it: two swept keys, one failed run (not plotted).
std::string writeResults(const std::string& dir) {
    const std::string path = dir + "/results.csv";
    std::ofstream(path)
        << "index,status,exit_status,scene,caches.node.size_kib,caches.node.ways,frame.fps,"
           "area.cache_kib\n"
           "0,ok,0,cornell,4,1,1000,40\n"
           "1,ok,0,cornell,4,2,1100,40\n"
           "2,ok,0,cornell,8,1,1500,44\n"
           "3,ok,0,cornell,8,2,1400,44\n"
           "4,failed,3,cornell,16,1,,\n"
           "5,ok,0,cornell,16,2,1450,52\n";
    return path;
}

bool isPng(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    return in && std::string(magic + 1, 3) == "PNG" && fs::file_size(path) > 1000;
}

TEST(SweepPlot, LineBarAndParetoPngs) {
    const std::string dir = makeTempDir("sweep_plot");
    const std::string csv = writeResults(dir);
    auto r = runRtsim("plot " + csv + " --x caches.node.size_kib --y frame.fps "
                      "--by caches.node.ways --out " + dir + "/line.png");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(isPng(dir + "/line.png"));
    r = runRtsim("plot " + csv + " --kind bar --x caches.node.size_kib --y frame.fps --out " +
                 dir + "/bar.png");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(isPng(dir + "/bar.png"));
    r = runRtsim("plot " + csv + " --kind pareto --out " + dir + "/pareto.png");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(isPng(dir + "/pareto.png"));
    // Runs 2 (44 KiB, 1500 fps) and 1 (40 KiB, 1100 fps) are the front; 3 and 5 are dominated
    // by 2, run 0 by run 1.
    EXPECT_NE(r.output.find("Pareto front: 2 of 5 runs: run 1, run 2"), std::string::npos)
        << r.output;
}

TEST(SweepPlot, UnknownColumnIsNamed) {
    const std::string dir = makeTempDir("sweep_plot_bad");
    const std::string csv = writeResults(dir);
    auto r = runRtsim("plot " + csv + " --x caches.node.sise_kib --y frame.fps --out " + dir +
                      "/x.png");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--x column 'caches.node.sise_kib' is not in the file"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir + "/x.png"));
    r = runRtsim("plot " + dir + "/none.csv --x a --y b --out " + dir + "/x.png");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("none.csv: cannot read"), std::string::npos) << r.output;
}

}  // namespace
