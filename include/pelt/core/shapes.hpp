// pelt/core/shapes.hpp - analytic primitives used by the anatomy (eyeballs
// and markers are spheres, muscles are capsule chains) and by the BVH.
#ifndef PELT_CORE_SHAPES_HPP
#define PELT_CORE_SHAPES_HPP

#include "pelt/core/config.hpp"

#include <glm/vec3.hpp>

PELT_NAMESPACE_BEGIN

struct sphere {
    glm::vec3 center{0.0f};
    float radius = 0.0f;
};

/// All points within `radius` of the segment a-b.
struct capsule {
    glm::vec3 a{0.0f};
    glm::vec3 b{0.0f};
    float radius = 0.0f;
};

PELT_NAMESPACE_END

#endif  // PELT_CORE_SHAPES_HPP
