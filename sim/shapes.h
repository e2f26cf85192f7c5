// The seven block shapes of the benchmark cases, built from their published dimensions.
//
// Every shape is a prism 0.045 m tall whose origin is the centre of its bounding box. The
// footprint (the outline seen along the shape's own z) is a polygon; collision uses convex
// parts (one for the convex shapes, a compound for the concave arch), rendering a triangle mesh.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sim {

enum class ShapeType { Cube, Rect, HalfCube, Triangle, Cylinder, Concave, HalfCylinder };

constexpr int kNumShapes = 7;

/// The case-file name of a shape without ".urdf" ("cube", "half-cube", ...).
const char* shapeName(ShapeType type);

/// Parses a shape name, with or without ".urdf"; nullopt when unknown.
std::optional<ShapeType> parseShapeName(const std::string& name);

/// All valid shape names, comma separated (for error messages).
std::string validShapeNames();

using Vec2 = std::array<double, 2>;
using Polygon = std::vector<Vec2>;  // counter-clockwise

/// A triangle mesh in the shape frame (origin at the bounding-box centre), outward CCW faces.
struct Mesh {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<int, 3>> triangles;
};

/// Geometry and mass properties of one shape, in its own frame.
struct ShapeGeometry {
  ShapeType type = ShapeType::Cube;
  double height = 0.045;              ///< extent along the shape's z, metres
  Polygon outline;                    ///< footprint outline (CCW), metres
  std::vector<Polygon> convex_parts;  ///< convex pieces whose union is the footprint (render)
  std::vector<Polygon> collision_parts;  ///< coarser pieces for physics (same as convex_parts
                                         ///< except for the concave arch)
  bool is_box = false;                ///< a plain box: half_extents describe it exactly
  bool is_cylinder = false;           ///< a round cylinder of radius `radius` about z
  std::array<double, 3> half_extents{};  ///< bounding-box half sizes, metres
  double radius = 0.0;                ///< cylinder radius, metres (is_cylinder only)
  double area = 0.0;                  ///< exact footprint area, m^2
  Vec2 centroid{};                    ///< footprint centroid (the centre of mass in x, y)
  /// Inertia about the centre of mass along the shape axes, per kg of mass (m^2).
  std::array<double, 3> unit_inertia{};
  Mesh mesh;                          ///< render mesh
};

/// The geometry of a shape (built once, shared, thread-safe).
const ShapeGeometry& shapeGeometry(ShapeType type);

/// Area of a simple CCW polygon (shoelace), m^2.
double polygonArea(const Polygon& poly);

}  // namespace sim
