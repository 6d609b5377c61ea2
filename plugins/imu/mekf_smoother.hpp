// `mekf_smoother`: the Rauch-Tung-Striebel smoother of mekf_attitude for recorded data, in the
// multiplicative form (Markley and Crassidis 2014, sec. 6.4): the forward filter's estimates,
// predictions and transitions go to a scratch file (bounded memory), and after the last sample a
// backward pass corrects each step with what came after it:
//
//   C_k    = P_k Phi_k+1^T P_k+1|k^-1
//   d_k+1  = (rotation vector of q_k+1|k^-1 (x) q^s_k+1,  b^s_k+1 - b_k+1|k)
//   (a, db) = C_k d_k+1,   q^s_k = q_k (x) exp(a),   b^s_k = b_k + db
//   P^s_k  = P_k + C_k (P^s_k+1 - P_k+1|k) C_k^T
//
// The outputs (those of mekf_attitude, smoothed) come after the end of the input.
#pragma once

#include "mekf_attitude.hpp"

#include <sensorflow/estimation/spill_file.hpp>

#include <array>
#include <memory>

namespace sensorflow::imu {

class MekfSmoother final : public Block {
public:
    static BlockSpec spec() {
        return mekf_spec(BlockSpec("mekf_smoother",
                                   "The RTS smoother of mekf_attitude for recorded data: each "
                                   "attitude from the samples before and after it, with its "
                                   "standard deviation; output after the end of the input "
                                   "(forward states kept in a scratch file)."))
            .independent_inputs()
            .on_missing(MissingPolicy::bridge,
                        "as mekf_attitude: a missing gyro sample is bridged with the last valid "
                        "rate, a missing accelerometer or magnetometer sample is not used");
    }
    void start(StartContext& ctx) override {
        setup_ = MekfSetup::read(ctx, "mekf_smoother");
        filter_.emplace(setup_.settings, setup_.has_mag);
        for (std::size_t port = 0; port < ctx.output_count(); ++port)
            for (std::size_t c = 0; c < ctx.output_channels(port); ++c)
                ctx.output(port, c).length.reset();
        if (!ctx.dry_run()) {
            forward_ = std::make_unique<estimation::SpillFile>(ctx.scratch_dir(), forward_size);
            smoothed_ = std::make_unique<estimation::SpillFile>(ctx.scratch_dir(), smoothed_size);
        }
    }
    void process(ProcessContext& ctx) override {
        if (!backward_done_) {
            std::size_t n = ctx.in(0).size();
            for (std::size_t port = 1; port < 3; ++port)
                if (port < 2 || setup_.has_mag) n = std::min(n, ctx.in(port).size());
            record_.clear();
            for (std::size_t i = 0; i < n; ++i) {
                filter_->step(setup_.time(ctx, i), setup_.vector(ctx, 0, i) * setup_.rate_scale,
                              setup_.vector(ctx, 1, i), setup_.vector(ctx, 2, i));
                append_forward(setup_.time(ctx, i));
            }
            if (!record_.empty()) forward_->append(n, record_.data());
            for (std::size_t port = 0; port < (setup_.has_mag ? 3u : 2u); ++port)
                ctx.consume(port, n);
            bool all_given = true;
            for (std::size_t port = 0; port < 3; ++port)
                all_given =
                    all_given && (ctx.in(port).size() == n || (port == 2 && !setup_.has_mag));
            if (!ctx.end_of_input() || !all_given) return;
            smooth();
            backward_done_ = true;
        }
        drain(ctx);
    }

private:
    using Matrix6 = MekfFilter::Matrix6;
    // t, started, q (4), b (3), P (36), then the prediction into this step: q (4), b (3),
    // P (36), Phi (36).
    static constexpr std::size_t forward_size = 2 + 7 + 36 + 7 + 36 + 36;
    // t, started, q (4), b (3), standard deviations about the level axes (3).
    static constexpr std::size_t smoothed_size = 2 + 7 + 3;

    void append_forward(double t) {
        const MekfFilter& f = *filter_;
        const auto& pred = f.predicted();
        record_.push_back(t);
        record_.push_back(f.started() ? 1.0 : 0.0);
        put(f.attitude(), f.bias(), f.covariance());
        put(pred.q, pred.bias, pred.covariance);
        record_.insert(record_.end(), pred.transition.data(), pred.transition.data() + 36);
    }
    void put(const Eigen::Quaterniond& q, const Eigen::Vector3d& b, const Matrix6& p) {
        record_.insert(record_.end(), {q.w(), q.x(), q.y(), q.z(), b.x(), b.y(), b.z()});
        record_.insert(record_.end(), p.data(), p.data() + 36);
    }
    struct State {
        Eigen::Quaterniond q;
        Eigen::Vector3d b;
        Matrix6 p;
    };
    static State get(const double* r) {
        State s{Eigen::Quaterniond(r[0], r[1], r[2], r[3]), {r[4], r[5], r[6]}, {}};
        s.p = Eigen::Map<const Matrix6>(r + 7);
        return s;
    }

    void smooth() {
        const std::size_t n = forward_->size();
        std::array<double, forward_size> next{}, current{};
        std::array<double, smoothed_size> out{};
        State smoothed{};
        bool have_next = false;
        for (std::size_t k = n; k-- > 0;) {
            forward_->read(k, 1, current.data());
            const bool started = current[1] != 0.0;
            State filtered = get(current.data() + 2);
            if (!started) {
                smoothed = filtered;
            } else if (!have_next) {
                smoothed = filtered; // the last step: the filter's own estimate
            } else {
                const State predicted = get(next.data() + 2 + 43);
                const Matrix6 phi = Eigen::Map<const Matrix6>(next.data() + 2 + 86);
                const Matrix6 c =
                    predicted.p.ldlt().solve(phi * filtered.p).transpose(); // P phi^T P_pred^-1
                Eigen::Quaterniond difference = predicted.q.conjugate() * smoothed.q;
                if (difference.w() < 0) difference.coeffs() = -difference.coeffs();
                const Eigen::AngleAxisd angle_axis(difference);
                Eigen::Matrix<double, 6, 1> d;
                d.head<3>() = angle_axis.angle() * angle_axis.axis();
                d.tail<3>() = smoothed.b - predicted.b;
                const Eigen::Matrix<double, 6, 1> x = c * d;
                const Eigen::Vector3d a = x.head<3>();
                Eigen::Quaterniond q = filtered.q;
                if (a.norm() > 0)
                    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a.norm(), a.normalized()));
                q.normalize();
                const Matrix6 p = filtered.p + c * (smoothed.p - predicted.p) * c.transpose();
                smoothed = {q, filtered.b + x.tail<3>(), p};
            }
            have_next = started;
            next = current;
            const Eigen::Vector3d std_level = MekfFilter::level_std(smoothed.q, smoothed.p);
            out = {current[0],     current[1],     smoothed.q.w(), smoothed.q.x(),
                   smoothed.q.y(), smoothed.q.z(), smoothed.b.x(), smoothed.b.y(),
                   smoothed.b.z(), std_level.x(),  std_level.y(),  std_level.z()};
            smoothed_->write(k, 1, out.data());
        }
    }

    void drain(ProcessContext& ctx) {
        constexpr double deg = 180.0 / std::numbers::pi;
        const std::size_t room = ctx.out(0).size();
        const std::size_t count = std::min<std::size_t>(room, smoothed_->size() - drained_);
        block_.resize(count * smoothed_size);
        if (count > 0) smoothed_->read(drained_, count, block_.data());
        for (std::size_t i = 0; i < count; ++i) {
            const double* r = block_.data() + i * smoothed_size;
            const bool started = r[1] != 0.0;
            const Eigen::Quaterniond q(r[2], r[3], r[4], r[5]);
            write_attitude(ctx, 0, 1, 2, i, started ? &q : nullptr, yaw_, have_yaw_);
            write_bias_and_std(ctx, i, started,
                               Eigen::Vector3d(r[6], r[7], r[8]) / setup_.rate_scale,
                               Eigen::Vector3d(r[9], r[10], r[11]) * deg);
            if (!setup_.clock.uniform)
                for (std::size_t port = 0; port < 5; ++port) ctx.out_time(port)[i] = r[0];
        }
        drained_ += count;
        ctx.produce_all(count);
        if (drained_ == smoothed_->size()) ctx.finish_stream();
    }

    MekfSetup setup_;
    std::optional<MekfFilter> filter_;
    std::unique_ptr<estimation::SpillFile> forward_, smoothed_;
    std::vector<double> record_, block_;
    std::size_t drained_ = 0;
    bool backward_done_ = false, have_yaw_ = false;
    double yaw_ = 0.0;
};

} // namespace sensorflow::imu
