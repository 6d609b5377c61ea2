// Jacobians of user model functions by forward-mode automatic differentiation (Eigen's
// AutoDiffScalar with a fixed-size derivative vector: no allocation). The user writes the function
// once, generic in its scalar type:
//
//     auto h = [](const auto& x) {
//         using S = typename std::decay_t<decltype(x)>::Scalar;
//         return Eigen::Matrix<S, 1, 1>(x(0) * x(2) + x(1));      // a_m = k a + b
//     };
#pragma once

#include <Eigen/Dense>
#include <unsupported/Eigen/AutoDiff>

namespace sensorflow::estimation {

template <int N>
using AutoDiffScalar = Eigen::AutoDiffScalar<Eigen::Matrix<double, N, 1>>;

/// value = fn(x), jacobian = d fn / dx at x, for a fixed state size N.
template <int N, int Out, class Fn>
void autodiff_jacobian(Fn&& fn, const Eigen::Matrix<double, N, 1>& x,
                       Eigen::Matrix<double, Out, 1>& value,
                       Eigen::Matrix<double, Out, N>& jacobian) {
    static_assert(N != Eigen::Dynamic, "autodiff_jacobian needs a fixed state size");
    Eigen::Matrix<AutoDiffScalar<N>, N, 1> ax;
    for (int i = 0; i < N; ++i) {
        ax(i).value() = x(i);
        ax(i).derivatives() = Eigen::Matrix<double, N, 1>::Unit(i);
    }
    const Eigen::Matrix<AutoDiffScalar<N>, Out, 1> ay = fn(ax);
    value.resize(ay.rows());
    jacobian.resize(ay.rows(), N);
    for (Eigen::Index o = 0; o < ay.rows(); ++o) {
        value(o) = ay(o).value();
        jacobian.row(o) = ay(o).derivatives().transpose();
    }
}

} // namespace sensorflow::estimation
