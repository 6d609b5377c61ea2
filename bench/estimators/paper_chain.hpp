// The paper's chain written by hand, as a programmer would for one known configuration: a
// 4th-order low-pass (two biquads), the temperature correction a = (a_m - b(T)) / k0 with b a
// polynomial in T - T_ref, and the pseudo-model EKF of figure 4 (section 4: state [k, b1, b2, a],
// the 2-state ARMA offset, z = k a + b1, a' = (z_prev - b1) / k). Two versions of the EKF: the
// textbook one on fixed-size Eigen matrices, and one in scalars that drops what the structure
// makes zero (the known sensitivity's row of P, H's zero, the Jacobian's zeros). Both fused
// loops take one sample through all three stages before the next.
#pragma once

#include "common/bench_harness.hpp"
#include "common/designed_sections.hpp"

#include <sensorflow/estimation/model.hpp>
#include <sensorflow/estimation/pseudo_model_ekf.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace sensorflow::bench {

/// The pseudo-model EKF for the figure 4 model, state [k, b1, b2, a].
struct EkfModel {
    Eigen::Matrix2d phi;
    Eigen::Matrix4d q, p0;
    Eigen::Vector4d x0;
    double r = 0.0;
    /// The signal's process noise when no previous measurement exists (the first sample): the
    /// random walk a' = a, whose noise includes the measurement's, R / k^2.
    double q_a_first = 0.0;
};

inline EkfModel ekf_model(const estimation::Model& offset, double dt, double sensitivity,
                          double q_a, double r, double a_variance) {
    estimation::Matrix phi(2, 2), q(2, 2);
    offset.transition(dt, phi, q);
    EkfModel m;
    m.phi = phi;
    m.q.setZero();
    m.q.block<2, 2>(1, 1) = q;
    m.q(3, 3) = q_a;
    m.p0.setZero();
    m.p0.block<2, 2>(1, 1) = offset.initial_covariance(dt);
    m.p0(3, 3) = a_variance;
    m.x0 << sensitivity, 0.0, 0.0, 0.0;
    m.r = r;
    m.q_a_first = q_a + r / (sensitivity * sensitivity);
    return m;
}

/// The textbook EKF on Eigen's fixed-size matrices: F P F' + Q, then the Joseph form.
class EigenEkf {
public:
    explicit EigenEkf(const EkfModel& m)
        : m_(m)
        , x_(m.x0)
        , p_(m.p0) {}

    double step(double zk) {
        Eigen::Matrix4d f = Eigen::Matrix4d::Zero();
        f(0, 0) = 1.0;
        f.block<2, 2>(1, 1) = m_.phi;
        Eigen::Vector4d next;
        next(0) = x_(0);
        next.segment<2>(1) = m_.phi * x_.segment<2>(1);
        Eigen::Matrix4d q = m_.q;
        if (have_prev_) {
            next(3) = (z_prev_ - x_(1)) / x_(0);
            f(3, 0) = -(z_prev_ - x_(1)) / (x_(0) * x_(0));
            f(3, 1) = -1.0 / x_(0);
        } else {
            next(3) = x_(3);
            f(3, 3) = 1.0;
            q(3, 3) = m_.q_a_first;
        }
        x_ = next;
        p_ = f * p_ * f.transpose() + q;

        const Eigen::RowVector4d h(x_(3), 1.0, 0.0, x_(0));
        const Eigen::Vector4d ph = p_ * h.transpose();
        const double s = h.dot(ph) + m_.r;
        const Eigen::Vector4d k = ph / s;
        x_ += k * (zk - (x_(0) * x_(3) + x_(1)));
        const Eigen::Matrix4d ikh = Eigen::Matrix4d::Identity() - k * h;
        p_ = ikh * p_ * ikh.transpose() + m_.r * k * k.transpose();
        z_prev_ = zk;
        have_prev_ = true;
        return x_(3);
    }

private:
    EkfModel m_;
    Eigen::Vector4d x_;
    Eigen::Matrix4d p_;
    double z_prev_ = 0.0;
    bool have_prev_ = false;
};

/// The same filter in scalars, for a known constant sensitivity k: the state is [b1, b2, a] (k's
/// row of P stays zero), H = [1, 0, k], and the prediction's Jacobian is [[Phi, 0], [-1/k, 0,
/// 0]]: every product with a structural zero is left out, P is kept as its 6 distinct entries
/// and the update is the rank-one form P - (P H')(P H')' / S.
class ScalarEkf {
public:
    explicit ScalarEkf(const EkfModel& m)
        : k_(m.x0(0))
        , inv_k_(1.0 / m.x0(0))
        , r_(m.r)
        , f11_(m.phi(0, 0))
        , f12_(m.phi(0, 1))
        , f21_(m.phi(1, 0))
        , f22_(m.phi(1, 1))
        , q11_(m.q(1, 1))
        , q12_(m.q(1, 2))
        , q22_(m.q(2, 2))
        , q_a_(m.q(3, 3))
        , q_a_first_(m.q_a_first)
        , b1_(m.x0(1))
        , b2_(m.x0(2))
        , a_(m.x0(3))
        , p11_(m.p0(1, 1))
        , p12_(m.p0(1, 2))
        , p13_(m.p0(1, 3))
        , p22_(m.p0(2, 2))
        , p23_(m.p0(2, 3))
        , p33_(m.p0(3, 3)) {}

    double step(double zk) {
        // Predict: b' = Phi b, a' = (z_prev - b1) / k (or a on the first sample).
        const double u1 = f11_ * p11_ + f12_ * p12_, u2 = f11_ * p12_ + f12_ * p22_;
        const double v1 = f21_ * p11_ + f22_ * p12_, v2 = f21_ * p12_ + f22_ * p22_;
        const double b1 = f11_ * b1_ + f12_ * b2_, b2 = f21_ * b1_ + f22_ * b2_;
        if (have_prev_) {
            a_ = (z_prev_ - b1_) * inv_k_;
            p13_ = -u1 * inv_k_;
            p23_ = -v1 * inv_k_;
            p33_ = p11_ * inv_k_ * inv_k_ + q_a_;
        } else {
            const double p13 = f11_ * p13_ + f12_ * p23_, p23 = f21_ * p13_ + f22_ * p23_;
            p13_ = p13;
            p23_ = p23;
            p33_ += q_a_first_;
        }
        p11_ = u1 * f11_ + u2 * f12_ + q11_;
        p12_ = u1 * f21_ + u2 * f22_ + q12_;
        p22_ = v1 * f21_ + v2 * f22_ + q22_;
        b1_ = b1;
        b2_ = b2;
        // Update with H = [1, 0, k].
        const double g1 = p11_ + k_ * p13_, g2 = p12_ + k_ * p23_, g3 = p13_ + k_ * p33_;
        const double inv_s = 1.0 / (g1 + k_ * g3 + r_);
        const double gain = (zk - (k_ * a_ + b1_)) * inv_s;
        b1_ += g1 * gain;
        b2_ += g2 * gain;
        a_ += g3 * gain;
        const double h1 = g1 * inv_s, h2 = g2 * inv_s, h3 = g3 * inv_s;
        p11_ -= h1 * g1;
        p12_ -= h1 * g2;
        p13_ -= h1 * g3;
        p22_ -= h2 * g2;
        p23_ -= h2 * g3;
        p33_ -= h3 * g3;
        z_prev_ = zk;
        have_prev_ = true;
        return a_;
    }

private:
    double k_, inv_k_, r_, f11_, f12_, f21_, f22_, q11_, q12_, q22_, q_a_, q_a_first_;
    double b1_, b2_, a_, p11_, p12_, p13_, p22_, p23_, p33_;
    double z_prev_ = 0.0;
    bool have_prev_ = false;
};

/// The chain's deterministic stages: the low-pass as the butterworth block computes it (the
/// recurrence y = ((b0 x + b1 x1) + q) - a1 y1, q' = b2 x1 - a2 y1, from zero state) and the
/// temperature correction as temperature_correction computes it.
struct ChainStages {
    std::array<Biquad, 2> sections{};
    double t_ref = 0.0, inv_k0 = 1.0;
    std::vector<double> offset; ///< b_0, b_1, ...
};

/// The low-pass and the temperature correction on one sample, their state in locals of the
/// loop that owns this object.
class ChainFront {
public:
    explicit ChainFront(const ChainStages& stages)
        : st_(opaque(stages))
        , a_(st_.sections[0])
        , b_(st_.sections[1]) {}

    [[gnu::always_inline]] double step(double x, double temperature) {
        const double ya = ((a_.b0 * x + a_.b1 * x1a_) + qa_) - a_.a1 * y1a_;
        qa_ = a_.b2 * x1a_ - a_.a2 * y1a_;
        x1a_ = x;
        y1a_ = ya;
        const double yb = ((b_.b0 * ya + b_.b1 * x1b_) + qb_) - b_.a1 * y1b_;
        qb_ = b_.b2 * x1b_ - b_.a2 * y1b_;
        x1b_ = ya;
        y1b_ = yb;
        const double dt = temperature - st_.t_ref;
        double b = 0.0;
        for (std::size_t c = st_.offset.size(); c-- > 0;) b = b * dt + st_.offset[c];
        return (yb - b) * st_.inv_k0;
    }

private:
    ChainStages st_;
    Biquad a_, b_;
    double x1a_ = 0, y1a_ = 0, qa_ = 0, x1b_ = 0, y1b_ = 0, qb_ = 0;
};

/// One fused pass: low-pass, temperature correction and the EKF `Ekf` on each sample in turn,
/// chunk after chunk into `sink`.
template <class Ekf, class Sink>
void fused_chain(const ChainStages& stages, const EkfModel& model, std::span<const double> z,
                 std::span<const double> temperature, std::size_t chunk, Sink& sink) {
    ChainFront front(stages);
    Ekf ekf(opaque(model));
    std::vector<double> out(chunk);
    for (std::size_t done = 0; done < z.size();) {
        const std::size_t count = std::min(chunk, z.size() - done);
        for (std::size_t i = 0; i < count; ++i)
            out[i] = ekf.step(front.step(z[done + i], temperature[done + i]));
        sink(std::span<const double>(out.data(), count));
        done += count;
    }
}

/// The library's filter behind the hand-written low-pass and temperature correction: each chunk
/// of corrected samples goes to PseudoModelFilter::run, as the block passes its input on.
template <class Sink>
void chain_into_library(const ChainStages& stages, estimation::PseudoModelFilter& filter,
                        std::span<const double> z, std::span<const double> temperature,
                        std::size_t chunk, Sink& sink) {
    ChainFront front(stages);
    std::vector<double> corrected(chunk), out(chunk);
    for (std::size_t done = 0; done < z.size();) {
        const std::size_t count = std::min(chunk, z.size() - done);
        for (std::size_t i = 0; i < count; ++i)
            corrected[i] = front.step(z[done + i], temperature[done + i]);
        estimation::PseudoModelOutputs o;
        o.signal = std::span(out).first(count);
        filter.run(std::span<const double>(corrected.data(), count), o);
        sink(std::span<const double>(out.data(), count));
        done += count;
    }
}

} // namespace sensorflow::bench
