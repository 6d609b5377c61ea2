// Streaming filtering through a cascade of second-order sections (scipy.signal.sosfilt).
#pragma once

#include "sensorflow/dsp/sos.hpp"

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace sensorflow::dsp {

/// Direct-form II transposed state [z0, z1] of one section, scipy's `zi` layout.
using SectionState = std::array<double, 2>;

/// Steady-state state for a unit step input, section by section: scipy.signal.sosfilt_zi(sos).
/// Multiply by the first sample to start a filter without a transient.
std::vector<SectionState> sosfilt_zi(const Sos& sos);

/// A cascade of biquads filtering a stream span by span. The output equals scipy's
/// sosfilt(sos, x, zi=...) on the concatenated input to rounding, and it is bit-identical however
/// the input is cut into spans.
///
/// Numerics: per section, y[n] = ((b0 x[n] + b1 x[n-1]) + q) - a1 y[n-1] with
/// q = b2 x[n-2] - a2 y[n-2]. It is the transposed direct form II reassociated so that, of the
/// loop-carried dependency, only one multiply and one subtract remain per sample (the textbook
/// order has three or four operations there). A state set from DF-II-T values
/// (reset_steady_state(), set_state()) is consumed exactly by the first sample, which runs the
/// textbook recurrence. Sections are processed sample-major in groups of up to four with their
/// state in local variables for the whole span, so that the groups' recurrences overlap in the
/// pipeline.
class SosFilter {
public:
    /// Throws FilterDesignError if validate_sos(sos) fails.
    explicit SosFilter(Sos sos);

    const Sos& sos() const { return sos_; }
    std::size_t section_count() const { return sos_.size(); }

    /// Initial rest: all state zero.
    void reset();
    /// State of a filter that has seen the constant `x0` forever: sosfilt_zi(sos) * x0.
    void reset_steady_state(double x0);
    /// Arbitrary DF-II-T state, one entry per section (scipy's zi). Throws FilterDesignError if
    /// the size differs from section_count().
    void set_state(std::span<const SectionState> zi);
    /// Current DF-II-T state (scipy's zf after the samples processed so far).
    std::vector<SectionState> state() const;

    /// Filters `in` into `out` (same size; `out` may be the very same memory as `in`).
    void process(std::span<const double> in, std::span<double> out);

    /// Filters channel c's `in[c]` into `out[c]` through `filters[c]`, all of one design and all
    /// spans of one size, in one sample-major pass over the channels, so that their recurrences
    /// overlap in the pipeline (three axes cost little more than one). Each channel's result is
    /// bit-identical to filters[c]->process(in[c], out[c]).
    static void process_together(std::span<SosFilter* const> filters,
                                 std::span<const std::span<const double>> in,
                                 std::span<const std::span<double>> out);

private:
    struct Coefficients {
        double b0, b1, b2, a1, a2;
    };
    /// Per section: previous input, previous output, and b2 x[n-2] - a2 y[n-2].
    struct Delays {
        double x1 = 0.0, y1 = 0.0, q = 0.0;
    };

    void consume_transposed_state(double& sample);

    Sos sos_;
    std::vector<Coefficients> coefficients_;
    std::vector<Delays> delays_;
    /// DF-II-T state waiting for the first sample; empty once consumed.
    std::vector<SectionState> pending_transposed_;
};

} // namespace sensorflow::dsp
