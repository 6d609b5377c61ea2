// `psd`: the power spectral density of a recording by Welch's method (welch.hpp), written as a
// CSV of frequency, density (unit^2/Hz, one-sided) and amplitude density (unit/sqrt(Hz)), with
// the noise read off it:
//   white level      the median density over `white_band_hz` (default: fs/20 .. fs/4, above
//                    the slow terms and below a prefilter's or the ADC's roll-off); for a rate
//                    signal the angle random walk N = sqrt(level / 2) (unit/sqrt(Hz)): white
//                    noise of variance s^2 at fs has the one-sided density 2 s^2 / fs and the
//                    Allan variance s^2 / (fs tau) = N^2 / tau
//   1/f corner       going down from the band, the first frequency at which the density,
//                    smoothed over an eighth of a decade, reaches twice the white level (the
//                    flicker or random-walk noise's corner); none when it never does.
#pragma once

#include "welch.hpp"

#include <sensorflow/sdk.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::spectral {

class PsdSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("psd",
                         "Power spectral density by Welch's method (scipy.signal.welch's "
                         "estimate: one-sided density in unit^2/Hz, mean of the segments' "
                         "periodograms), the amplitude density, and the white-noise level and "
                         "1/f corner read off it; writes a CSV. Memory: one segment.")
            .on_missing(MissingPolicy::skip,
                        "a segment holding a missing sample is left out (counted)")
            .input("in", "the signal, uniformly sampled")
            .uniform_rate_only()
            .param(ParamSpec::output_file("path", "CSV to write: frequency_hz, psd, asd").require())
            .param(ParamSpec::integer("segment_samples", "samples per segment (nperseg); the "
                                                         "resolution is fs / segment_samples")
                       .default_to(4096)
                       .at_least(8))
            .param(ParamSpec::real("overlap", "overlap of consecutive segments, as a fraction")
                       .default_to(0.5)
                       .at_least(0.0)
                       .below(1.0))
            .param(ParamSpec::string("window", "window of each segment (scipy's periodic form)")
                       .default_to("hann")
                       .one_of({"hann", "hamming", "blackman", "boxcar"}))
            .param(ParamSpec::string("detrend", "removed from each segment first")
                       .default_to("constant")
                       .one_of({"constant", "linear", "none"}))
            .param(ParamSpec::reals("white_band_hz", "band [low, high] whose median density is "
                                                     "the white level (default fs/20 .. fs/4)"));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        rate_ = ctx.input(0).sample_rate_hz;
        unit_ = ctx.input(0).unit;
        stream_ = ctx.input(0).name;
        name_ = ctx.instance_name();
        segment_ = static_cast<std::size_t>(p.integer("segment_samples"));
        // scipy: noverlap = floor(overlap * nperseg) when given as a count; here the fraction
        // is rounded down the same way.
        overlap_ =
            static_cast<std::size_t>(std::floor(p.real("overlap") * static_cast<double>(segment_)));
        if (const auto& n = ctx.input(0).length; n && *n < segment_)
            p.fail("segment_samples",
                   "the recording has " + std::to_string(*n) + " samples, fewer than one segment",
                   "lower segment_samples");
        band_ = {rate_ / 20.0, rate_ / 4.0};
        if (p.has("white_band_hz")) {
            const auto b = p.reals("white_band_hz");
            if (b.size() != 2 || !(b[0] >= 0.0) || !(b[1] > b[0]) || b[1] > rate_ / 2.0)
                p.fail("white_band_hz", "give [low, high] with 0 <= low < high <= fs/2 (" +
                                            detail::format_real(rate_ / 2.0) + " Hz)");
            band_ = {b[0], b[1]};
        }
        const std::string w = p.string("window"), d = p.string("detrend");
        window_ = w == "hann"       ? Window::hann
                  : w == "hamming"  ? Window::hamming
                  : w == "blackman" ? Window::blackman
                                    : Window::boxcar;
        detrend_ = d == "constant" ? Detrend::constant
                   : d == "linear" ? Detrend::linear
                                   : Detrend::none;
        file_.reset(p.string("path"));
        OutputFile::check_writable(file_.target(), p.where("path"));
        if (!ctx.dry_run())
            welch_ = std::make_unique<WelchEstimator>(segment_, overlap_, window_, detrend_);
    }

    void process(ProcessContext& ctx) override {
        for (double v : ctx.in(0)) {
            if (!is_missing(v) && !std::isfinite(v))
                throw DataError("psd: an infinite sample in '" + stream_ + "'; nothing written");
            welch_->push(v);
        }
    }

    void finish(FinishContext& ctx) override {
        const std::string who = "psd '" + name_ + "'";
        if (welch_->segments() == 0)
            throw DataError(who + ": no complete segment of " + std::to_string(segment_) +
                            " samples without a missing one (" +
                            std::to_string(welch_->skipped_segments()) +
                            " held one); nothing written");
        const std::vector<double> p = welch_->density(rate_);
        const double df = rate_ / static_cast<double>(segment_);
        std::string s = "frequency_hz,psd,asd\n";
        for (std::size_t k = 0; k < p.size(); ++k)
            s += detail::format_real(static_cast<double>(k) * df) + "," +
                 detail::format_real(p[k]) + "," + detail::format_real(std::sqrt(p[k])) + "\n";
        file_.write(s);
        ctx.publish(file_);

        std::vector<double> band;
        for (std::size_t k = 1; k < p.size(); ++k) {
            const double f = static_cast<double>(k) * df;
            if (f >= band_[0] && f <= band_[1]) band.push_back(p[k]);
        }
        const std::string u = unit_.empty() ? "u" : unit_;
        ctx.report("segments", static_cast<double>(welch_->segments()));
        ctx.report("skipped_segments", static_cast<double>(welch_->skipped_segments()));
        ctx.report("resolution_hz", df, "Hz");
        ctx.print(who + ": Welch PSD of '" + stream_ + "' from " +
                  std::to_string(welch_->segments()) + " segments of " + std::to_string(segment_) +
                  " samples (" + std::to_string(overlap_) + " overlapping), resolution " +
                  detail::format_real(df) + " Hz; written to " +
                  file_.target().filename().string());
        if (band.empty()) {
            ctx.print(who + ": no frequency bin in the white band; no noise level read off");
            return;
        }
        std::nth_element(band.begin(), band.begin() + static_cast<std::ptrdiff_t>(band.size() / 2),
                         band.end());
        const double white = band[band.size() / 2];
        const double density = std::sqrt(white / 2.0);
        ctx.report("white_psd", white, "(" + u + ")^2/Hz");
        ctx.report("noise_density", density, u + "/sqrt(Hz)");
        std::string line = "white level " + detail::format_real(white) + " (" + u + ")^2/Hz over " +
                           detail::format_real(band_[0]) + " .. " + detail::format_real(band_[1]) +
                           " Hz: noise density " + detail::format_real(density) + " " + u +
                           "/sqrt(Hz)";
        // The corner: smooth over 1/8 decade, walk down from the band.
        std::optional<double> corner;
        for (std::size_t k = static_cast<std::size_t>(band_[0] / df); k >= 1; --k) {
            const double f = static_cast<double>(k) * df;
            const double lo = f / std::pow(10.0, 1.0 / 16.0), hi = f * std::pow(10.0, 1.0 / 16.0);
            double sum = 0.0;
            std::size_t count = 0;
            for (std::size_t j = std::max<std::size_t>(1, static_cast<std::size_t>(lo / df));
                 j < p.size() && static_cast<double>(j) * df <= hi; ++j) {
                sum += p[j];
                ++count;
            }
            if (count > 0 && sum / static_cast<double>(count) >= 2.0 * white) {
                corner = f;
                break;
            }
        }
        if (corner) {
            ctx.report("corner_hz", *corner, "Hz");
            line += "; 1/f corner " + detail::format_real(*corner) + " Hz";
        } else {
            line += "; no 1/f corner above " + detail::format_real(df) + " Hz";
        }
        ctx.print(who + ": " + line);
    }

private:
    double rate_ = 1.0;
    std::string unit_, stream_, name_;
    std::size_t segment_ = 4096, overlap_ = 2048;
    std::vector<double> band_;
    Window window_ = Window::hann;
    Detrend detrend_ = Detrend::constant;
    OutputFile file_;
    std::unique_ptr<WelchEstimator> welch_;
};

} // namespace sensorflow::spectral
