#include "scene/animation.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/instances.h"
#include "scene/scene_validate.h"

namespace rtsim {

glm::dmat4 nodeLocalMatrix(const SceneNode& n) {
    if (n.has_matrix) return n.matrix;
    glm::dmat4 m(1.0);
    if (n.has_translation) m = glm::translate(m, n.translation);
    if (n.has_rotation) m = m * glm::mat4_cast(n.rotation / glm::length(n.rotation));
    if (n.has_scale) m = glm::scale(m, n.scale);
    return m;
}

double animationEnd(const Scene& scene) {
    double end = 0.0;
    for (const AnimationChannel& c : scene.animations)
        if (!c.times.empty()) end = std::max(end, c.times.back());
    return end;
}

glm::dvec4 sampleChannel(const AnimationChannel& c, double time) {
    const std::vector<double>& t = c.times;
    if (t.empty()) return glm::dvec4(0.0);
    if (!(time > t.front())) return c.values.front();
    if (time >= t.back()) return c.values.back();
    // The last key at or before `time`: keys k and k + 1 bracket it.
    const size_t k = size_t(std::upper_bound(t.begin(), t.end(), time) - t.begin()) - 1;
    const glm::dvec4& a = c.values[k];
    const glm::dvec4& b = c.values[k + 1];
    if (c.interpolation == Interpolation::Step || !(t[k + 1] > t[k])) return a;
    const double f = (time - t[k]) / (t[k + 1] - t[k]);
    if (c.path != AnimationPath::Rotation) return a + (b - a) * f;
    const glm::dquat qa(a.w, a.x, a.y, a.z), qb(b.w, b.x, b.y, b.z);
    glm::dquat q = glm::slerp(qa, glm::dot(qa, qb) < 0.0 ? -qb : qb, f);  // the shorter arc
    return glm::dvec4(q.x, q.y, q.z, q.w);
}

Scene poseScene(const Scene& scene, double time) {
    Scene posed = scene;
    if (scene.nodes.empty()) return posed;
    for (const AnimationChannel& c : scene.animations) {
        SceneNode& n = posed.nodes[c.node];
        const glm::dvec4 v = sampleChannel(c, time);
        n.has_matrix = false;  // glTF forbids a matrix on an animated node; the loader checks
        switch (c.path) {
            case AnimationPath::Translation:
                n.translation = glm::dvec3(v);
                n.has_translation = true;
                break;
            case AnimationPath::Rotation:
                n.rotation = glm::dquat(v.w, v.x, v.y, v.z);
                n.has_rotation = true;
                break;
            case AnimationPath::Scale:
                n.scale = glm::dvec3(v);
                n.has_scale = true;
                break;
        }
    }
    posed.triangles.clear();
    posed.instances.clear();
    std::vector<glm::dmat4> world(posed.nodes.size());
    for (size_t i = 0; i < posed.nodes.size(); ++i) {
        const SceneNode& n = posed.nodes[i];
        const glm::dmat4 parent = n.parent >= 0 ? world[size_t(n.parent)] : glm::dmat4(1.0);
        world[i] = parent * nodeLocalMatrix(n);
        if (n.object >= 0) placeObject(posed, uint32_t(n.object), world[i], n.name);
    }
    validateScene(posed, posed.name);
    return posed;
}

}  // namespace rtsim
