#include "sensorflow/dsp/sos_filter.hpp"

#include "sensorflow/dsp/filter_design_error.hpp"

#include <algorithm>
#include <string>

namespace sensorflow::dsp {

std::vector<SectionState> sosfilt_zi(const Sos& sos) {
    validate_sos(sos);
    std::vector<SectionState> zi(sos.size());
    double scale = 1.0;
    for (std::size_t i = 0; i < sos.size(); ++i) {
        const auto [b0, b1, b2, a0, a1, a2] = sos[i];
        // scipy lfilter_zi solves (I - A^T) zi = b[1:] - a[1:] b0 for the companion matrix A;
        // for one section that 2x2 system has this closed form.
        const double r0 = b1 - a1 * b0;
        const double r1 = b2 - a2 * b0;
        const double z0 = (r0 + r1) / (1.0 + a1 + a2);
        zi[i] = {scale * z0, scale * (r1 - a2 * z0)};
        scale *= (b0 + b1 + b2) / (a0 + a1 + a2); // the section's DC gain feeds the next one
    }
    return zi;
}

namespace {

/// Runs `Group` consecutive sections from `in` into `out` (possibly the same memory),
/// sample-major, with coefficients and delays copied to locals for the whole span (the compiler
/// keeps them in registers).
template <std::size_t Group, class Coefficients, class Delays>
void run_group(const Coefficients* c, Delays* d, const double* in, double* out, std::size_t n) {
    double b0[Group], b1[Group], b2[Group], a1[Group], a2[Group];
    double x1[Group], y1[Group], q[Group];
    for (std::size_t k = 0; k < Group; ++k) {
        b0[k] = c[k].b0;
        b1[k] = c[k].b1;
        b2[k] = c[k].b2;
        a1[k] = c[k].a1;
        a2[k] = c[k].a2;
        x1[k] = d[k].x1;
        y1[k] = d[k].y1;
        q[k] = d[k].q;
    }
    for (std::size_t i = 0; i < n; ++i) {
        double x = in[i];
        for (std::size_t k = 0; k < Group; ++k) {
            // Only "- a1 * y1" depends on the previous output; the rest is ready in advance.
            const double y = ((b0[k] * x + b1[k] * x1[k]) + q[k]) - a1[k] * y1[k];
            q[k] = b2[k] * x1[k] - a2[k] * y1[k];
            x1[k] = x;
            y1[k] = y;
            x = y;
        }
        out[i] = x;
    }
    for (std::size_t k = 0; k < Group; ++k) {
        d[k].x1 = x1[k];
        d[k].y1 = y1[k];
        d[k].q = q[k];
    }
}

// Channels x Sections recurrences, sample-major: the same arithmetic as run_group, channel by
// channel, with every state in a local.
template <std::size_t Channels, std::size_t Sections, class Coefficients, class Delays>
void run_channels(const Coefficients* c, Delays* const* d, const double* const* in,
                  double* const* out, std::size_t n) {
    double b0[Sections], b1[Sections], b2[Sections], a1[Sections], a2[Sections];
    double x1[Channels][Sections], y1[Channels][Sections], q[Channels][Sections];
    for (std::size_t k = 0; k < Sections; ++k) {
        b0[k] = c[k].b0;
        b1[k] = c[k].b1;
        b2[k] = c[k].b2;
        a1[k] = c[k].a1;
        a2[k] = c[k].a2;
        for (std::size_t ch = 0; ch < Channels; ++ch) {
            x1[ch][k] = d[ch][k].x1;
            y1[ch][k] = d[ch][k].y1;
            q[ch][k] = d[ch][k].q;
        }
    }
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t ch = 0; ch < Channels; ++ch) {
            double x = in[ch][i];
            for (std::size_t k = 0; k < Sections; ++k) {
                const double y = ((b0[k] * x + b1[k] * x1[ch][k]) + q[ch][k]) - a1[k] * y1[ch][k];
                q[ch][k] = b2[k] * x1[ch][k] - a2[k] * y1[ch][k];
                x1[ch][k] = x;
                y1[ch][k] = y;
                x = y;
            }
            out[ch][i] = x;
        }
    for (std::size_t k = 0; k < Sections; ++k)
        for (std::size_t ch = 0; ch < Channels; ++ch) {
            d[ch][k].x1 = x1[ch][k];
            d[ch][k].y1 = y1[ch][k];
            d[ch][k].q = q[ch][k];
        }
}

} // namespace

SosFilter::SosFilter(Sos sos)
    : sos_(std::move(sos)) {
    validate_sos(sos_);
    coefficients_.reserve(sos_.size());
    for (const SosSection& s : sos_) coefficients_.push_back({s[0], s[1], s[2], s[4], s[5]});
    delays_.resize(sos_.size());
}

void SosFilter::reset() {
    std::fill(delays_.begin(), delays_.end(), Delays{});
    pending_transposed_.clear();
}

void SosFilter::reset_steady_state(double x0) {
    std::vector<SectionState> zi = sosfilt_zi(sos_);
    for (SectionState& z : zi) z = {z[0] * x0, z[1] * x0};
    set_state(zi);
}

void SosFilter::set_state(std::span<const SectionState> zi) {
    if (zi.size() != sos_.size())
        throw FilterDesignError("zi", "state has " + std::to_string(zi.size()) +
                                          " sections, the filter " + std::to_string(sos_.size()));
    std::fill(delays_.begin(), delays_.end(), Delays{});
    pending_transposed_.assign(zi.begin(), zi.end());
}

std::vector<SectionState> SosFilter::state() const {
    if (!pending_transposed_.empty()) return pending_transposed_;
    std::vector<SectionState> zi(sos_.size());
    for (std::size_t k = 0; k < sos_.size(); ++k) {
        const Coefficients& c = coefficients_[k];
        const Delays& d = delays_[k];
        zi[k] = {(c.b1 * d.x1 + d.q) - c.a1 * d.y1, c.b2 * d.x1 - c.a2 * d.y1};
    }
    return zi;
}

void SosFilter::consume_transposed_state(double& sample) {
    // The textbook DF-II-T step uses the given state exactly; afterwards the state is known in
    // this filter's own form: previous input, previous output, and the old z1 as q.
    double x = sample;
    for (std::size_t k = 0; k < sos_.size(); ++k) {
        const Coefficients& c = coefficients_[k];
        const double y = c.b0 * x + pending_transposed_[k][0];
        delays_[k] = {x, y, pending_transposed_[k][1]};
        x = y;
    }
    sample = x;
    pending_transposed_.clear();
}

void SosFilter::process(std::span<const double> in, std::span<double> out) {
    if (in.size() != out.size())
        throw std::invalid_argument("SosFilter::process: input and output sizes differ");
    if (in.empty()) return;
    const double* from = in.data();
    double* data = out.data();
    std::size_t n = out.size();
    if (!pending_transposed_.empty()) {
        double first = from[0];
        consume_transposed_state(first);
        data[0] = first;
        ++from;
        ++data;
        --n;
    }
    // Groups of up to four sections: enough independent recurrences to fill the pipeline
    // without spilling the locals out of the sixteen vector registers. The first group reads
    // the input, the others work in place on the output.
    std::size_t k = 0;
    const std::size_t sections = sos_.size();
    while (k < sections) {
        const std::size_t left = sections - k;
        const Coefficients* c = coefficients_.data() + k;
        Delays* d = delays_.data() + k;
        const double* src = k == 0 ? from : data;
        if (left >= 4) {
            run_group<4>(c, d, src, data, n);
            k += 4;
        } else if (left == 3) {
            run_group<3>(c, d, src, data, n);
            k += 3;
        } else if (left == 2) {
            run_group<2>(c, d, src, data, n);
            k += 2;
        } else {
            run_group<1>(c, d, src, data, n);
            k += 1;
        }
    }
}

void SosFilter::process_together(std::span<SosFilter* const> filters,
                                 std::span<const std::span<const double>> in,
                                 std::span<const std::span<double>> out) {
    const std::size_t channels = filters.size();
    const std::size_t sections = channels ? filters[0]->sos_.size() : 0;
    bool together = channels >= 2 && channels <= 4 && (sections == 1 || sections == 2);
    for (std::size_t ch = 0; ch < channels && together; ++ch)
        together = filters[ch]->pending_transposed_.empty() &&
                   filters[ch]->sos_ == filters[0]->sos_ && in[ch].size() == in[0].size() &&
                   out[ch].size() == in[0].size();
    if (!together) { // more channels or sections than registers: one channel at a time
        for (std::size_t ch = 0; ch < channels; ++ch) filters[ch]->process(in[ch], out[ch]);
        return;
    }
    const double* ins[4];
    double* outs[4];
    Delays* delays[4];
    for (std::size_t ch = 0; ch < channels; ++ch) {
        ins[ch] = in[ch].data();
        outs[ch] = out[ch].data();
        delays[ch] = filters[ch]->delays_.data();
    }
    const Coefficients* c = filters[0]->coefficients_.data();
    const std::size_t n = in[0].size();
    const std::size_t kind = channels * 10 + sections;
    switch (kind) {
    case 21:
        run_channels<2, 1>(c, delays, ins, outs, n);
        break;
    case 22:
        run_channels<2, 2>(c, delays, ins, outs, n);
        break;
    case 31:
        run_channels<3, 1>(c, delays, ins, outs, n);
        break;
    case 32:
        run_channels<3, 2>(c, delays, ins, outs, n);
        break;
    case 41:
        run_channels<4, 1>(c, delays, ins, outs, n);
        break;
    default:
        run_channels<4, 2>(c, delays, ins, outs, n);
        break;
    }
}

} // namespace sensorflow::dsp
