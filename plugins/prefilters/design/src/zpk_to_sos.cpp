// scipy.signal.zpk2sos with pairing='nearest', step by step: the section a pole lands in, and the
// zero it is paired with, decide the sections' coefficients, so any deviation from scipy's
// choices (tie-breaking included) would show as a different, equally valid, cascade.
#include "zpk.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace sensorflow::dsp::detail {
namespace {

bool is_real(const Complex& c) {
    return c.imag() == 0.0;
}

/// scipy _cplxreal + concatenate: one member of each conjugate pair (positive imaginary part,
/// averaged with its partner) followed by the real values, each group in scipy's order.
std::vector<Complex> one_of_each_conjugate_pair(std::vector<Complex> values) {
    const double tol = 100.0 * std::numeric_limits<double>::epsilon();
    std::stable_sort(values.begin(), values.end(), [](const Complex& a, const Complex& b) {
        if (a.real() != b.real()) return a.real() < b.real();
        return std::abs(a.imag()) < std::abs(b.imag());
    });
    std::vector<Complex> reals, upper, lower;
    for (const Complex& v : values) {
        if (std::abs(v.imag()) <= tol * std::abs(v))
            reals.emplace_back(v.real(), 0.0);
        else if (v.imag() > 0.0)
            upper.push_back(v);
        else
            lower.push_back(v);
    }
    if (upper.size() != lower.size())
        throw std::logic_error("complex root without its conjugate in a real filter");

    // Runs of (nearly) equal real part are sorted by |imag| so that partners line up.
    const auto by_abs_imag = [](const Complex& a, const Complex& b) {
        return std::abs(a.imag()) < std::abs(b.imag());
    };
    std::size_t start = 0;
    while (start < upper.size()) {
        std::size_t stop = start;
        while (stop + 1 < upper.size() &&
               upper[stop + 1].real() - upper[stop].real() <= tol * std::abs(upper[stop]))
            ++stop;
        if (stop > start) {
            std::stable_sort(upper.begin() + start, upper.begin() + stop + 1, by_abs_imag);
            std::stable_sort(lower.begin() + start, lower.begin() + stop + 1, by_abs_imag);
        }
        start = stop + 1;
    }

    std::vector<Complex> out;
    out.reserve(upper.size() + reals.size());
    for (std::size_t i = 0; i < upper.size(); ++i) {
        if (std::abs(upper[i] - std::conj(lower[i])) > tol * std::abs(lower[i]))
            throw std::logic_error("complex root without its conjugate in a real filter");
        const Complex mean = upper[i] + std::conj(lower[i]);
        out.emplace_back(mean.real() / 2.0, mean.imag() / 2.0);
    }
    out.insert(out.end(), reals.begin(), reals.end());
    return out;
}

/// Digital "worst" pole: closest to the unit circle; first one on ties, as numpy's argmin.
std::size_t index_of_worst(const std::vector<Complex>& poles,
                           const std::vector<std::size_t>& among) {
    std::size_t best = among.front();
    double best_distance = std::abs(1.0 - std::abs(poles[best]));
    for (std::size_t i : among) {
        const double d = std::abs(1.0 - std::abs(poles[i]));
        if (d < best_distance) {
            best = i;
            best_distance = d;
        }
    }
    return best;
}

enum class Kind { real, complex, any };

/// scipy _nearest_real_complex_idx: stable argsort by distance, first of the wanted kind.
std::size_t index_of_nearest(const std::vector<Complex>& from, const Complex& to, Kind kind) {
    std::vector<std::size_t> order(from.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return std::abs(from[a] - to) < std::abs(from[b] - to);
    });
    for (std::size_t i : order) {
        if (kind == Kind::any || (kind == Kind::real) == is_real(from[i])) return i;
    }
    throw std::logic_error("zpk2sos: no zero of the required kind left to pair");
}

Complex take(std::vector<Complex>& values, std::size_t index) {
    const Complex v = values[index];
    values.erase(values.begin() + static_cast<std::ptrdiff_t>(index));
    return v;
}

/// Monic polynomial coefficients [1, c1, c2] of up to two roots, right-aligned in three slots as
/// scipy's _single_zpksos does (one root -> [0, 1, -r], none -> [0, 0, 1]).
std::array<double, 3> monic(std::initializer_list<Complex> roots) {
    if (roots.size() == 0) return {0.0, 0.0, 1.0};
    const Complex r1 = *roots.begin();
    if (roots.size() == 1) return {0.0, 1.0, -r1.real()};
    const Complex r2 = *(roots.begin() + 1);
    if (!is_real(r1) || !is_real(r2)) // conjugate pair: numpy's poly gives exactly these
        return {1.0, -r1.real() + -r2.real(), r1.real() * r1.real() + r1.imag() * r1.imag()};
    return {1.0, -r2.real() + -r1.real(), r1.real() * r2.real()};
}

SosSection section(std::array<double, 3> b, std::array<double, 3> a) {
    return {b[0], b[1], b[2], a[0], a[1], a[2]};
}

std::size_t count_real(const std::vector<Complex>& values) {
    return static_cast<std::size_t>(std::count_if(values.begin(), values.end(), is_real));
}

} // namespace

Sos zpk_to_sos(const Zpk& digital) {
    std::vector<Complex> z = digital.zeros;
    std::vector<Complex> p = digital.poles;
    if (z.empty() && p.empty()) return {SosSection{digital.gain, 0.0, 0.0, 1.0, 0.0, 0.0}};

    if (p.size() < z.size()) p.resize(z.size(), Complex(0.0, 0.0));
    if (z.size() < p.size()) z.resize(p.size(), Complex(0.0, 0.0));
    const std::size_t n_sections = (p.size() + 1) / 2;
    if (p.size() % 2 == 1) { // 'nearest' pads an odd filter with a pole and a zero at the origin
        p.emplace_back(0.0, 0.0);
        z.emplace_back(0.0, 0.0);
    }
    z = one_of_each_conjugate_pair(std::move(z));
    p = one_of_each_conjugate_pair(std::move(p));

    Sos sos(n_sections, SosSection{});
    std::vector<std::size_t> all, reals;
    // The worst poles (closest to the unit circle) go last: fill from the back.
    for (std::size_t si = n_sections; si-- > 0;) {
        all.resize(p.size());
        std::iota(all.begin(), all.end(), std::size_t{0});
        const Complex p1 = take(p, index_of_worst(p, all));
        const std::size_t reals_left = count_real(p);

        if (is_real(p1) && reals_left == 0) {
            // Last remaining real pole: a first-order section padded with the origin.
            const Complex z1 = take(z, index_of_nearest(z, p1, Kind::real));
            sos[si] = section(monic({z1, Complex(0.0, 0.0)}), monic({p1, Complex(0.0, 0.0)}));
        } else if (p.size() + 1 == z.size() && !is_real(p1) && reals_left == 1 &&
                   count_real(z) == 1) {
            // One real pole and one real zero left for later: this pole must take complex zeros.
            const Complex z1 = take(z, index_of_nearest(z, p1, Kind::complex));
            sos[si] = section(monic({z1, std::conj(z1)}), monic({p1, std::conj(p1)}));
        } else {
            Complex p2 = std::conj(p1);
            if (is_real(p1)) {
                reals.clear();
                for (std::size_t i = 0; i < p.size(); ++i)
                    if (is_real(p[i])) reals.push_back(i);
                p2 = take(p, index_of_worst(p, reals));
            }
            if (z.empty()) {
                sos[si] = section(monic({}), monic({p1, p2}));
            } else {
                const Complex z1 = take(z, index_of_nearest(z, p1, Kind::any));
                if (!is_real(z1)) {
                    sos[si] = section(monic({z1, std::conj(z1)}), monic({p1, p2}));
                } else if (!z.empty()) {
                    const Complex z2 = take(z, index_of_nearest(z, p1, Kind::real));
                    sos[si] = section(monic({z1, z2}), monic({p1, p2}));
                } else {
                    sos[si] = section(monic({z1}), monic({p1, p2}));
                }
            }
        }
    }
    for (std::size_t i = 0; i < 3; ++i) sos[0][i] *= digital.gain;
    return sos;
}

} // namespace sensorflow::dsp::detail
