// The ray transform of two-level scenes (datapath/affine_transform.h): its float operations in
// the documented order, the identity passing rays through untouched (signed zeros included),
// normals by the inverse transpose, and hit distances preserved across the transform.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "datapath/affine_transform.h"

namespace rtsim {
namespace {

AffineTransform fromMat(const glm::dmat4& m) {
    AffineTransform a;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) a.m[r][c] = float(m[c][r]);
    return a;
}

bool sameBits(const glm::vec3& a, const glm::vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(AffineTransform, IdentityIsRecognisedAndPassesRaysUnchanged) {
    AffineTransform id;
    EXPECT_TRUE(id.isIdentity());
    AffineTransform t = id;
    t.m[1][3] = 1e-30f;
    EXPECT_FALSE(t.isIdentity());
    Ray r = makeRay(glm::vec3(-0.0f, 1.0f, 2.0f), glm::vec3(-0.0f, 0.0f, -1.0f), 0.5f, 9.0f);
    const Ray out = transformRay(id, true, r);
    EXPECT_TRUE(sameBits(out.org, r.org));
    EXPECT_TRUE(sameBits(out.dir, r.dir));  // -0 stays -0: the traversal order follows the sign
    EXPECT_EQ(out.tmin, r.tmin);
    EXPECT_EQ(out.tmax, r.tmax);
}

TEST(AffineTransform, OperationsInTheDocumentedOrder) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    for (int i = 0; i < 1000; ++i) {
        AffineTransform a;
        for (auto& row : a.m)
            for (float& x : row) x = u(rng);
        const glm::vec3 p(u(rng), u(rng), u(rng));
        const glm::vec3 q = transformPoint(a, p);
        const glm::vec3 v = transformVector(a, p);
        const glm::vec3 n = transformNormal(a, p);
        for (int r = 0; r < 3; ++r) {
            volatile float s = a.m[r][0] * p.x;  // volatile: no contraction into an FMA
            s = s + a.m[r][1] * p.y;
            s = s + a.m[r][2] * p.z;
            EXPECT_EQ((&v.x)[r], float(s));
            s = s + a.m[r][3];
            EXPECT_EQ((&q.x)[r], float(s));
            volatile float c = a.m[0][r] * p.x;
            c = c + a.m[1][r] * p.y;
            c = c + a.m[2][r] * p.z;
            EXPECT_EQ((&n.x)[r], float(c));
        }
    }
}

TEST(AffineTransform, NormalsStayPerpendicularAndDistancesArePreserved) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    for (int i = 0; i < 200; ++i) {
        glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(u(rng), u(rng), u(rng) * 100.0));
        m = glm::rotate(m, u(rng), glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)) + 1e-3));
        m = glm::scale(m, glm::dvec3(0.2 + std::fabs(u(rng)), -(0.2 + std::fabs(u(rng))), 3.0));
        const AffineTransform to_world = fromMat(m);
        const AffineTransform to_object = fromMat(glm::inverse(m));
        // A plane through p0 with normal n in object space, and a tangent t of it.
        const glm::vec3 n = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + 1e-3f);
        const glm::vec3 t = glm::normalize(glm::cross(n, glm::vec3(0.3f, 0.5f, 0.7f)));
        const glm::vec3 nw = glm::normalize(transformNormal(to_object, n));
        const glm::vec3 tw = glm::normalize(transformVector(to_world, t));
        EXPECT_NEAR(glm::dot(nw, tw), 0.0f, 1e-5f);
        // A world ray and its object-space copy reach the same point at the same t.
        const Ray w = makeRay(glm::vec3(u(rng), u(rng), u(rng)), glm::vec3(u(rng), u(rng), 1.0f));
        const Ray o = transformRay(to_object, false, w);
        for (float tt : {0.0f, 1.0f, 10.0f}) {
            const glm::vec3 back = transformPoint(to_world, o.org + tt * o.dir);
            const glm::vec3 direct = w.org + tt * w.dir;
            EXPECT_LT(glm::length(back - direct), 1e-4f * (1.0f + glm::length(direct)));
        }
    }
}

}  // namespace
}  // namespace rtsim
