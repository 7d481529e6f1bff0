// Closed meshes with exactly shared vertices, for the watertightness checks (the hard-case
// suite, golden/hard_cases.h, and the tests).
#pragma once

#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace rtsim {

/// The surface of the cube center + [-half, half]^3, each face an n x n grid of quads split
/// into two triangles (alternating diagonals, so that both diagonal directions occur). Every
/// vertex is computed from its integer lattice coordinates by one expression, so vertices
/// shared by faces are bit-identical. 12 n^2 triangles, wound outward.
inline std::vector<Triangle> makeSubdividedCube(const glm::vec3& center, float half, int n) {
    auto lattice = [&](int i, int j, int k) {
        return center + half * (glm::vec3(float(i), float(j), float(k)) * (2.0f / float(n)) -
                                glm::vec3(1.0f));
    };
    std::vector<Triangle> out;
    // For each axis and side, (a, b) run over the face; c is fixed at 0 or n.
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side)
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b) {
                    auto vert = [&](int da, int db) {
                        int c[3];
                        c[axis] = side * n;
                        c[(axis + 1) % 3] = a + da;
                        c[(axis + 2) % 3] = b + db;
                        return lattice(c[0], c[1], c[2]);
                    };
                    glm::vec3 q00 = vert(0, 0), q10 = vert(1, 0), q11 = vert(1, 1),
                              q01 = vert(0, 1);
                    Triangle t1, t2;
                    if ((a + b) % 2 == 0) {
                        t1.p[0] = q00;
                        t1.p[1] = q10;
                        t1.p[2] = q11;
                        t2.p[0] = q00;
                        t2.p[1] = q11;
                        t2.p[2] = q01;
                    } else {
                        t1.p[0] = q00;
                        t1.p[1] = q10;
                        t1.p[2] = q01;
                        t2.p[0] = q10;
                        t2.p[1] = q11;
                        t2.p[2] = q01;
                    }
                    if (side == 0) {  // turn the winding outward on the low side
                        std::swap(t1.p[1], t1.p[2]);
                        std::swap(t2.p[1], t2.p[2]);
                    }
                    for (Triangle* t : {&t1, &t2}) {
                        glm::vec3 ng =
                            glm::normalize(glm::cross(t->p[1] - t->p[0], t->p[2] - t->p[0]));
                        for (glm::vec3& nn : t->n) nn = ng;
                        out.push_back(*t);
                    }
                }
    return out;
}

/// Points on the shared edges and vertices of makeSubdividedCube(center, half, n): every
/// lattice vertex of the surface, and the midpoints of every grid edge and quad diagonal.
inline std::vector<glm::vec3> cubeEdgeTargets(const std::vector<Triangle>& cube) {
    std::vector<glm::vec3> out;
    for (const Triangle& t : cube)
        for (int e = 0; e < 3; ++e) {
            out.push_back(t.p[e]);
            out.push_back(0.5f * (t.p[e] + t.p[(e + 1) % 3]));
        }
    return out;
}

}  // namespace rtsim
