#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "scene/scene_validate.h"
#include "scene/tessellate.h"
#include "scene/triangulate.h"
#include "support/test_support.h"

namespace rtsim {
namespace {

using Tris = std::vector<std::array<uint32_t, 3>>;

double polygonArea(const std::vector<glm::vec3>& poly) {
    return 0.5 * glm::length(newellNormal(poly));
}

double triangulatedArea(const std::vector<glm::vec3>& poly, const Tris& tris) {
    double sum = 0.0;
    for (const auto& t : tris)
        sum += 0.5 * glm::length(glm::cross(glm::dvec3(poly[t[1]]) - glm::dvec3(poly[t[0]]),
                                            glm::dvec3(poly[t[2]]) - glm::dvec3(poly[t[0]])));
    return sum;
}

/// Every triangle is wound like the polygon (no flipped, i.e. folded-over, triangles).
void expectSameWinding(const std::vector<glm::vec3>& poly, const Tris& tris) {
    glm::dvec3 n = newellNormal(poly);
    for (const auto& t : tris) {
        glm::dvec3 c = glm::cross(glm::dvec3(poly[t[1]]) - glm::dvec3(poly[t[0]]),
                                  glm::dvec3(poly[t[2]]) - glm::dvec3(poly[t[0]]));
        EXPECT_GE(glm::dot(c, n), 0.0);
    }
}

/// 2D triangles (projected on the polygon's plane) whose interiors overlap, by the separating
/// axis test with a tolerance that lets shared edges and vertices touch.
int overlappingPairs(const std::vector<glm::vec3>& poly, const Tris& tris) {
    glm::dvec3 n = glm::normalize(newellNormal(poly));
    glm::dvec3 u = glm::normalize(
        glm::cross(n, std::fabs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
    glm::dvec3 v = glm::cross(n, u);
    std::vector<std::array<glm::dvec2, 3>> t2;
    double extent = 0.0;
    for (const auto& t : tris) {
        std::array<glm::dvec2, 3> q;
        for (int k = 0; k < 3; ++k) {
            glm::dvec3 p(poly[t[size_t(k)]]);
            q[size_t(k)] = glm::dvec2(glm::dot(p, u), glm::dot(p, v));
            extent = std::fmax(extent, glm::length(q[size_t(k)]));
        }
        t2.push_back(q);
    }
    const double eps = 1e-6 * extent;
    auto separated = [&](const std::array<glm::dvec2, 3>& a, const std::array<glm::dvec2, 3>& b) {
        for (const auto* tri : {&a, &b})
            for (int e = 0; e < 3; ++e) {
                glm::dvec2 d = (*tri)[size_t((e + 1) % 3)] - (*tri)[size_t(e)];
                glm::dvec2 axis = glm::normalize(glm::dvec2(-d.y, d.x));
                double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
                for (const auto& p : a)
                    amin = std::fmin(amin, glm::dot(p, axis)),
                    amax = std::fmax(amax, glm::dot(p, axis));
                for (const auto& p : b)
                    bmin = std::fmin(bmin, glm::dot(p, axis)),
                    bmax = std::fmax(bmax, glm::dot(p, axis));
                if (amax <= bmin + eps || bmax <= amin + eps) return true;
            }
        return false;
    };
    int count = 0;
    for (size_t i = 0; i < t2.size(); ++i)
        for (size_t j = i + 1; j < t2.size(); ++j)
            if (!separated(t2[i], t2[j])) ++count;
    return count;
}

TEST(LoaderTriangulate, ConcavePolygonKeepsItsArea) {
    // A comb-like concave polygon in a tilted plane: a fan from vertex 0 would cover the gaps.
    std::vector<glm::vec2> outline = {{0, 0}, {5, 0}, {5, 3}, {4, 3}, {4, 1}, {3, 1},
                                      {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
    double shoelace = 0.0;
    for (size_t i = 0; i < outline.size(); ++i) {
        glm::vec2 a = outline[i], b = outline[(i + 1) % outline.size()];
        shoelace += 0.5 * (double(a.x) * b.y - double(b.x) * a.y);
    }
    ASSERT_NEAR(shoelace, 11.0, 1e-12);  // 15 minus two 1 x 2 notches
    glm::vec3 ex = glm::normalize(glm::vec3(1, 1, 0)), ey = glm::normalize(glm::vec3(-1, 1, 2));
    for (bool reversed : {false, true}) {
        std::vector<glm::vec3> poly;
        for (const glm::vec2& p : outline)
            poly.push_back(glm::vec3(7, -2, 3) + p.x * ex + p.y * ey);
        if (reversed) std::reverse(poly.begin(), poly.end());
        Tris tris = triangulatePolygon(poly);
        EXPECT_EQ(tris.size(), outline.size() - 2);
        EXPECT_NEAR(triangulatedArea(poly, tris), 11.0, 1e-4);
        EXPECT_NEAR(polygonArea(poly), 11.0, 1e-4);
        expectSameWinding(poly, tris);
        EXPECT_EQ(overlappingPairs(poly, tris), 0);
    }
}

TEST(LoaderTriangulate, CollinearAndRepeatedVerticesAddNoTriangles) {
    std::vector<glm::vec3> square = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0},
                                     {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
    Tris tris = triangulatePolygon(square);
    EXPECT_NEAR(triangulatedArea(square, tris), 4.0, 1e-6);
    for (const auto& t : tris) {
        Triangle tri;
        for (int k = 0; k < 3; ++k) tri.p[k] = square[t[size_t(k)]];
        EXPECT_FALSE(isDegenerate(tri));
    }
}

TEST(LoaderTriangulate, GarbagePolygonsTerminate) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> d(-1.0f, 1.0f);
    for (int i = 0; i < 200; ++i) {
        std::vector<glm::vec3> poly(size_t(3 + i % 40));
        for (auto& p : poly) p = glm::vec3(d(rng), d(rng), i % 3 == 0 ? 0.0f : d(rng) * 0.01f);
        Tris tris = triangulatePolygon(poly);
        EXPECT_LE(tris.size(), poly.size() - 2);
        for (const auto& t : tris)
            for (uint32_t k : t) EXPECT_LT(k, poly.size());
    }
    EXPECT_TRUE(triangulatePolygon({{0, 0, 0}, {1, 1, 1}}).empty());
}

TEST(LoaderTriangulate, GearsConcaveFacesTriangulateWithoutOverlap) {
    std::ifstream in(test::sharedScene("nff/gears.nff"));
    ASSERT_TRUE(in);
    std::string tok;
    int concave = 0;
    while (in >> tok) {
        if (tok != "p") continue;
        int n = 0;
        in >> n;
        std::vector<glm::vec3> poly(static_cast<size_t>(n));
        for (auto& p : poly) in >> p.x >> p.y >> p.z;
        if (n <= 4) continue;
        ++concave;
        Tris tris = triangulatePolygon(poly);
        EXPECT_EQ(tris.size(), size_t(n - 2));
        double area = polygonArea(poly);
        EXPECT_NEAR(triangulatedArea(poly, tris), area, 1e-4 * area);
        expectSameWinding(poly, tris);
        EXPECT_EQ(overlappingPairs(poly, tris), 0) << "face " << concave;
    }
    EXPECT_EQ(concave, 128);
}

TEST(LoaderTessellate, IcosphereAndConeCountsAndOrientation) {
    for (int level = 0; level <= 3; ++level) {
        std::vector<Triangle> s;
        appendIcosphere(s, glm::vec3(1, 2, 3), 2.0f, level, 0);
        ASSERT_EQ(s.size(), icosphereTriangleCount(level));
        EXPECT_EQ(s.size(), size_t(20) << (2 * level));
        for (const Triangle& t : s) {
            glm::vec3 c = (t.p[0] + t.p[1] + t.p[2]) / 3.0f - glm::vec3(1, 2, 3);
            EXPECT_GT(glm::dot(faceNormal(t), c), 0.0f);  // outward winding
            EXPECT_NEAR(glm::length(t.p[0] - glm::vec3(1, 2, 3)), 2.0f, 1e-5f);
        }
        std::vector<Triangle> c;
        appendCone(c, glm::vec3(0), 1.0f, glm::vec3(0, 0, 2), 0.5f, level, 0);
        EXPECT_EQ(c.size(), size_t(2 * coneSegmentCount(level)));
        EXPECT_EQ(coneSegmentCount(level), 8 << level);
        for (const Triangle& t : c) {
            glm::vec3 m = (t.p[0] + t.p[1] + t.p[2]) / 3.0f;
            EXPECT_GT(glm::dot(faceNormal(t), glm::vec3(m.x, m.y, 0)), 0.0f);
            EXPECT_GT(glm::dot(t.n[0], faceNormal(t)), 0.5f);
        }
        std::vector<Triangle> apex;
        appendCone(apex, glm::vec3(0), 1.0f, glm::vec3(0, 0, 2), 0.0f, level, 0);
        EXPECT_EQ(apex.size(), size_t(coneSegmentCount(level)));  // no slivers at the apex
    }
}

}  // namespace
}  // namespace rtsim
