#pragma once
// Normal contact geometry as the law kernels see it: total overlap and reduced radius.
//
// Conventions (docs/physics.md): delta = R_i + R_j - |x_i - x_j| is the *total* overlap of the
// pair, R* = R_i R_j / (R_i + R_j). A frictionless rigid plane wall acts exactly like the
// particle's mirror image across the plane ("mirror rule"): a wall overlap delta_w is the pair
// contact with delta = 2 delta_w and R* = R/2, same material on both sides. Every law uses it.

namespace densa::laws {

template <class T>
struct ContactGeometry {
  T delta;   // total overlap [m], > 0 when in contact
  T r_star;  // reduced radius [m]
  // Radius entering the Harthong law, R = 2 R* (the paper's polydisperse rule).
  T harthong_radius() const { return T(2.0) * r_star; }
};

// Pair of spheres whose centres are `distance` apart.
template <class T>
ContactGeometry<T> pair_geometry(const T& radius_i, const T& radius_j, const T& distance) {
  return {radius_i + radius_j - distance, radius_i * radius_j / (radius_i + radius_j)};
}

// Sphere of `radius` whose centre is `gap` from a rigid plane: the mirror rule.
template <class T>
ContactGeometry<T> wall_geometry(const T& radius, const T& gap) {
  const T wall_overlap = radius - gap;
  return {T(2.0) * wall_overlap, T(0.5) * radius};
}

}  // namespace densa::laws

