#pragma once
// Scalar helpers shared by the law kernels. The kernels are templated on the scalar T so that
// fit/ can pass ceres::Jet through them; this header must not include Ceres, so the value of a
// Jet is read through its public member `a` (duck typing), not through a Ceres type.
#include <cmath>
#include <numbers>
#include <type_traits>

namespace densa::laws {

inline constexpr double kPi = std::numbers::pi;

// True for a plain number, or a dual number that carries no derivative (a held parameter).
template <class T>
bool is_constant(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return true;
  } else {
    return x.v.isZero();
  }
}

// Plain double value of a scalar: the value itself for arithmetic types, the `a` part of a
// dual number (ceres::Jet) otherwise. Used for branching and step control, never for results.
template <class T>
constexpr double scalar_of(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<double>(x);
  } else {
    return scalar_of(x.a);
  }
}

}  // namespace densa::laws
