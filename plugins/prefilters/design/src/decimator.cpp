#include "sensorflow/dsp/decimator.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"
#include "sensorflow/dsp/fir_design.hpp"
#include "sensorflow/dsp/iir_design.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace sensorflow::dsp {
namespace {

constexpr std::size_t iir_block_samples = 1024;

void check_factor(int factor) {
    if (factor < 2)
        throw FilterDesignError("factor", "decimation factor must be at least 2, got " +
                                              std::to_string(factor));
}

} // namespace

Decimator::Decimator(int factor, std::variant<SosFilter, FirFilter> filter)
    : factor_(factor)
    , filter_(std::move(filter)) {
    if (std::holds_alternative<SosFilter>(filter_)) scratch_.resize(iir_block_samples);
}

Decimator Decimator::chebyshev(int factor, int order) {
    check_factor(factor);
    // scipy: cheby1(n, 0.05, 0.8 / q) on the normalised axis, i.e. a nominal rate of 2.
    return Decimator(
        factor, SosFilter(design_chebyshev1(Band::lowpass, order, 0.05, 0.8 / factor, 0.0, 2.0)));
}

Decimator Decimator::fir(int factor, std::optional<int> order) {
    check_factor(factor);
    const int n = order.value_or(20 * factor); // scipy: half length 10 q on each side
    if (n < 1)
        throw FilterDesignError("order",
                                "FIR decimator order must be at least 1, got " + std::to_string(n));
    return Decimator(
        factor, FirFilter(design_fir_lowpass(static_cast<std::size_t>(n) + 1, 1.0 / factor, 2.0)));
}

std::size_t Decimator::output_count(std::size_t input_count) const {
    // Kept inputs have global index = 0 mod q; the next one is (q - phase) mod q inputs away.
    const std::size_t q = static_cast<std::size_t>(factor_);
    const std::size_t first = (q - phase_) % q;
    return input_count > first ? (input_count - first + q - 1) / q : 0;
}

std::size_t Decimator::process(std::span<const double> in, std::span<double> out) {
    const std::size_t count = output_count(in.size());
    if (out.size() < count)
        throw std::invalid_argument("Decimator::process: output span holds " +
                                    std::to_string(out.size()) + " samples, " +
                                    std::to_string(count) + " needed");
    const std::size_t q = static_cast<std::size_t>(factor_);
    std::size_t written = 0;
    if (auto* fir = std::get_if<FirFilter>(&filter_)) {
        std::size_t phase = phase_;
        for (double x : in) {
            fir->push(x);
            if (phase == 0) out[written++] = fir->output();
            phase = phase + 1 == q ? 0 : phase + 1;
        }
        phase_ = phase;
        return written;
    }
    auto& iir = std::get<SosFilter>(filter_);
    while (!in.empty()) {
        const std::size_t n = std::min(in.size(), scratch_.size());
        const std::span<double> block = std::span(scratch_).first(n);
        iir.process(in.first(n), block);
        std::size_t i = (q - phase_) % q;
        for (; i < n; i += q) out[written++] = block[i];
        phase_ = (phase_ + n) % q;
        in = in.subspan(n);
    }
    return written;
}

void Decimator::restart_steady_state(double x0) {
    if (auto* fir = std::get_if<FirFilter>(&filter_))
        fir->fill(x0);
    else
        std::get<SosFilter>(filter_).reset_steady_state(x0);
}

void Decimator::reset() {
    phase_ = 0;
    std::visit([](auto& filter) { filter.reset(); }, filter_);
}

} // namespace sensorflow::dsp
