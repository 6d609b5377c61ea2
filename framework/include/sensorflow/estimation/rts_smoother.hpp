// Rauch-Tung-Striebel smoother over a whole recording, in bounded memory.
//
// The forward pass is the ordinary filter; per sample it spills [t, x_k|k, P_k|k, x_k|k-1, P_k|k-1]
// to a scratch file. smooth() then reads the records back from the end in blocks of
// `block_samples`, runs the backward recursion
//     C_k = P_k|k Phi_{k+1}' P_{k+1|k}^-1            (an LDLT solve, no inverse)
//     x_k|N = x_k|k + C_k (x_{k+1|N} - x_{k+1|k})
//     P_k|N = P_k|k + C_k (P_{k+1|N} - P_{k+1|k}) C_k'
// and writes the smoothed means and covariances to a second scratch file, which read() serves in
// any order. Memory is a few blocks of records whatever the recording length; disk is
// (3 n + 2 n^2 + 1) doubles per sample. Phi_{k+1} is recomputed from the stored timestamps (through
// the same discretization cache), so irregular streams smooth correctly.
#pragma once

#include "sensorflow/estimation/kalman_filter.hpp"
#include "sensorflow/estimation/spill_file.hpp"

#include <filesystem>
#include <optional>
#include <vector>

namespace sensorflow::estimation {

struct SmootherOptions {
    std::filesystem::path
        scratch_folder{};             ///< where the scratch files go (empty: system temp folder)
    std::size_t block_samples = 4096; ///< records held in memory at a time
};

class RtsSmoother {
public:
    RtsSmoother(const Model& model, const FilterOptions& filter_options = {},
                SmootherOptions options = {})
        : filter_(make_filter(model, filter_options))
        , filter_options_(filter_options)
        , options_(std::move(options))
        , n_(model.state_size())
        , forward_(options_.scratch_folder, 1 + 2 * n_ + 2 * n_ * n_) {
        if (options_.block_samples == 0) throw ConfigError("the smoother's block size must be > 0");
        const std::size_t b = options_.block_samples;
        filtered_x_.resize(b * n_);
        filtered_p_.resize(b * n_ * n_);
        predicted_x_.resize(b * n_);
        predicted_p_.resize(b * n_ * n_);
        records_.resize(b * forward_.record_doubles());
    }

    /// Forward pass over the next samples (as Filter::run); `filtered` receives the filter's
    /// outputs if the caller wants them too.
    void push(std::span<const double> z, std::span<const double> timestamps = {},
              const FilterOutputs& filtered = {}) {
        if (smoothed_) throw std::logic_error("RtsSmoother::push after smooth()");
        const std::size_t m = filter_->measurement_size();
        const std::size_t count = z.size() / m;
        if (!timestamps.empty() && timestamps.size() != count)
            throw std::invalid_argument("smoother got " + std::to_string(timestamps.size()) +
                                        " timestamps for " + std::to_string(count) + " samples");
        for (std::size_t first = 0; first < count; first += options_.block_samples) {
            const std::size_t c = std::min(options_.block_samples, count - first);
            FilterOutputs out = slice(filtered, first, c);
            out.state = std::span(filtered_x_).first(c * n_);
            out.covariance = std::span(filtered_p_).first(c * n_ * n_);
            out.predicted_state = std::span(predicted_x_).first(c * n_);
            out.predicted_covariance = std::span(predicted_p_).first(c * n_ * n_);
            const auto ts = timestamps.empty() ? timestamps : timestamps.subspan(first, c);
            filter_->run(z.subspan(first * m, c * m), out, ts);
            copy_back(filtered, out, first, c);
            const std::size_t rec = forward_.record_doubles();
            for (std::size_t k = 0; k < c; ++k) {
                double* r = records_.data() + k * rec;
                const std::size_t sample = forward_.size() + k;
                *r++ = ts.empty()
                           ? filter_options_.t0 + static_cast<double>(sample) * filter_options_.dt
                           : ts[k];
                r = std::copy_n(filtered_x_.data() + k * n_, n_, r);
                r = std::copy_n(filtered_p_.data() + k * n_ * n_, n_ * n_, r);
                r = std::copy_n(predicted_x_.data() + k * n_, n_, r);
                std::copy_n(predicted_p_.data() + k * n_ * n_, n_ * n_, r);
            }
            forward_.append(c, records_.data());
            timestamped_ = timestamped_ || !timestamps.empty();
        }
    }

    /// Runs the backward pass. After it, read() gives smoothed states.
    void smooth() {
        if (smoothed_) return;
        const std::size_t total = forward_.size();
        smoothed_.emplace(options_.scratch_folder, n_ + n_ * n_);
        if (total == 0) return;
        const auto n = static_cast<Eigen::Index>(n_);
        DiscretizationCache cache(filter_->model(), filter_options_.cache_size);
        Vector xs(n), xs_next(n), xp_next(n), xf(n), dx(n);
        Matrix ps(n, n), ps_next(n, n), pp_next(n, n), pf(n, n), gain(n, n), gain_t(n, n),
            tmp(n, n), dp(n, n);
        Eigen::LDLT<Matrix> ldlt(n);
        double t_next = 0.0;
        const std::size_t rec = forward_.record_doubles(), out_rec = n_ + n_ * n_;
        std::vector<double> out(options_.block_samples * out_rec);
        const std::size_t blocks = (total + options_.block_samples - 1) / options_.block_samples;
        for (std::size_t b = blocks; b-- > 0;) {
            const std::size_t first = b * options_.block_samples;
            const std::size_t c = std::min(options_.block_samples, total - first);
            forward_.read(first, c, records_.data());
            for (std::size_t k = c; k-- > 0;) {
                const double* r = records_.data() + k * rec;
                const double t = r[0];
                xf = Eigen::Map<const Vector>(r + 1, n);
                pf = Eigen::Map<const Matrix>(r + 1 + n_, n, n);
                if (first + k + 1 == total) {
                    xs = xf;
                    ps = pf;
                } else {
                    const double dt = timestamped_ ? t_next - t : filter_options_.dt;
                    const Matrix& phi = cache.get(dt).phi;
                    tmp.noalias() = phi * pf; // Phi P_k|k = (C_k P_{k+1|k})'
                    ldlt.compute(pp_next);
                    gain_t = ldlt.solve(tmp);
                    gain = gain_t.transpose();
                    dx = xs_next - xp_next;
                    xs = xf;
                    xs.noalias() += gain * dx;
                    dp = ps_next - pp_next;
                    tmp.noalias() = gain * dp;
                    ps = pf;
                    ps.noalias() += tmp * gain_t;
                    symmetrize(ps);
                }
                double* o = out.data() + k * out_rec;
                std::copy_n(xs.data(), n_, o);
                std::copy_n(ps.data(), n_ * n_, o + n_);
                xs_next = xs;
                ps_next = ps;
                xp_next = Eigen::Map<const Vector>(r + 1 + n_ + n_ * n_, n);
                pp_next = Eigen::Map<const Matrix>(r + 1 + 2 * n_ + n_ * n_, n, n);
                t_next = t;
            }
            smoothed_->write(first, c, out.data());
        }
    }

    std::size_t samples() const { return forward_.size(); }
    std::size_t state_size() const { return n_; }

    /// Smoothed means (n per sample) and, if `covariance` is not empty, covariances (n*n per
    /// sample), for the samples first, first + 1, ... (as many as `mean` holds).
    void read(std::size_t first, std::span<double> mean, std::span<double> covariance = {}) {
        if (!smoothed_) throw std::logic_error("RtsSmoother::read before smooth()");
        const std::size_t count = mean.size() / n_;
        if (!covariance.empty() && covariance.size() < count * n_ * n_)
            throw std::invalid_argument("smoother covariance output too small");
        const std::size_t rec = n_ + n_ * n_;
        for (std::size_t done = 0; done < count;) {
            const std::size_t c = std::min(options_.block_samples, count - done);
            std::vector<double>& buffer = records_; // large enough: forward records are longer
            smoothed_->read(first + done, c, buffer.data());
            for (std::size_t k = 0; k < c; ++k) {
                const double* r = buffer.data() + k * rec;
                std::copy_n(r, n_, mean.data() + (done + k) * n_);
                if (!covariance.empty())
                    std::copy_n(r + n_, n_ * n_, covariance.data() + (done + k) * n_ * n_);
            }
            done += c;
        }
    }

private:
    static std::span<double> part(std::span<double> s, std::size_t first, std::size_t count,
                                  std::size_t per) {
        return s.empty() ? s : s.subspan(first * per, count * per);
    }
    FilterOutputs slice(const FilterOutputs& o, std::size_t first, std::size_t c) const {
        const std::size_t m = filter_->measurement_size();
        FilterOutputs s;
        s.state_std = part(o.state_std, first, c, n_);
        s.innovation = part(o.innovation, first, c, m);
        s.innovation_variance = part(o.innovation_variance, first, c, m);
        s.nis = part(o.nis, first, c, 1);
        s.log_likelihood = part(o.log_likelihood, first, c, 1);
        s.signal = part(o.signal, first, c, m);
        s.signal_std = part(o.signal_std, first, c, m);
        return s;
    }
    void copy_back(const FilterOutputs& dst, const FilterOutputs& src, std::size_t first,
                   std::size_t c) const {
        auto copy = [&](std::span<double> to, std::span<const double> from, std::size_t per) {
            if (!to.empty()) std::copy_n(from.data(), c * per, to.data() + first * per);
        };
        copy(dst.state, src.state, n_);
        copy(dst.covariance, src.covariance, n_ * n_);
        copy(dst.predicted_state, src.predicted_state, n_);
        copy(dst.predicted_covariance, src.predicted_covariance, n_ * n_);
    }

    std::unique_ptr<Filter> filter_;
    FilterOptions filter_options_;
    SmootherOptions options_;
    std::size_t n_;
    SpillFile forward_;
    std::optional<SpillFile> smoothed_;
    std::vector<double> filtered_x_, filtered_p_, predicted_x_, predicted_p_, records_;
    bool timestamped_ = false;
};

} // namespace sensorflow::estimation
