// Ray/triangle intersection tests, selectable by name. Implementations: triangle_test_*.h.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace rtsim {

enum class TriangleTestKind : uint32_t {
    Watertight = 0,      ///< Woop, Benthin, Wald, JCGT 2013 (the default)
    MollerTrumbore = 1,  ///< Möller & Trumbore 1997
    UnitTriangle = 2,    ///< SaarCOR-style: affine transform to the unit triangle
};

inline const char* triangleTestName(TriangleTestKind k) {
    switch (k) {
        case TriangleTestKind::Watertight: return "watertight";
        case TriangleTestKind::MollerTrumbore: return "moller-trumbore";
        case TriangleTestKind::UnitTriangle: return "unit-triangle";
    }
    return "?";
}

inline std::optional<TriangleTestKind> parseTriangleTest(const std::string& s) {
    if (s == "watertight") return TriangleTestKind::Watertight;
    if (s == "moller-trumbore" || s == "mt") return TriangleTestKind::MollerTrumbore;
    if (s == "unit-triangle" || s == "unit") return TriangleTestKind::UnitTriangle;
    return std::nullopt;
}

}  // namespace rtsim
