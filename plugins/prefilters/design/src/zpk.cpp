#include "zpk.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sensorflow::dsp::detail {
namespace {

std::size_t relative_degree(const Zpk& f) {
    if (f.zeros.size() > f.poles.size())
        throw std::logic_error("improper transfer function: more zeros than poles");
    return f.poles.size() - f.zeros.size();
}

Complex product_of_negated(const std::vector<Complex>& values) {
    Complex product(1.0, 0.0);
    for (const Complex& v : values) product *= -v;
    return product;
}

Complex product_of_offset(double offset, const std::vector<Complex>& values) {
    Complex product(1.0, 0.0);
    for (const Complex& v : values) product *= offset - v;
    return product;
}

/// Each root r of the scaled low-pass becomes r +- sqrt(r^2 - wo^2), all "+" roots first.
std::vector<Complex> split_around(const std::vector<Complex>& scaled, double wo) {
    std::vector<Complex> out;
    out.reserve(2 * scaled.size());
    const double wo_squared = std::pow(wo, 2.0);
    for (const Complex& r : scaled) out.push_back(r + std::sqrt(r * r - wo_squared));
    for (const Complex& r : scaled) out.push_back(r - std::sqrt(r * r - wo_squared));
    return out;
}

} // namespace

Complex numpy_divide(Complex numerator, Complex denominator) {
    const double ar = numerator.real(), ai = numerator.imag();
    const double br = denominator.real(), bi = denominator.imag();
    if (std::abs(br) >= std::abs(bi)) {
        if (br == 0.0 && bi == 0.0) return numerator / denominator; // inf or nan, as numpy
        const double rat = bi / br;
        const double scl = 1.0 / (br + bi * rat);
        return {(ar + ai * rat) * scl, (ai - ar * rat) * scl};
    }
    const double rat = br / bi;
    const double scl = 1.0 / (bi + br * rat);
    return {(ar * rat + ai) * scl, (ai * rat - ar) * scl};
}

Zpk butterworth_prototype(int order) {
    Zpk f;
    // scipy: p = -exp(1j * pi * m / (2 * N)); numpy divides that complex by 2N as a reciprocal.
    const double reciprocal = 1.0 / (2.0 * order);
    for (int m = -order + 1; m < order; m += 2) {
        const double theta = (std::numbers::pi * m) * reciprocal;
        f.poles.push_back(-std::exp(Complex(0.0, theta)));
    }
    f.gain = 1.0;
    return f;
}

Zpk chebyshev1_prototype(int order, double ripple_db) {
    Zpk f;
    const double eps = std::sqrt(std::pow(10.0, 0.1 * ripple_db) - 1.0);
    const double mu = 1.0 / order * std::asinh(1.0 / eps);
    for (int m = -order + 1; m < order; m += 2) {
        const double theta = std::numbers::pi * m / (2 * order);
        f.poles.push_back(-std::sinh(Complex(mu, theta)));
    }
    double k = product_of_negated(f.poles).real();
    if (order % 2 == 0) k = k / std::sqrt(1.0 + eps * eps); // even orders start at -ripple dB
    f.gain = k;
    return f;
}

Zpk lowpass_to_lowpass(const Zpk& prototype, double wo) {
    const std::size_t degree = relative_degree(prototype);
    Zpk f;
    for (const Complex& z : prototype.zeros) f.zeros.push_back(wo * z);
    for (const Complex& p : prototype.poles) f.poles.push_back(wo * p);
    f.gain = prototype.gain * std::pow(wo, static_cast<double>(degree));
    return f;
}

Zpk lowpass_to_highpass(const Zpk& prototype, double wo) {
    const std::size_t degree = relative_degree(prototype);
    Zpk f;
    for (const Complex& z : prototype.zeros) f.zeros.push_back(numpy_divide(wo, z));
    for (const Complex& p : prototype.poles) f.poles.push_back(numpy_divide(wo, p));
    f.zeros.insert(f.zeros.end(), degree, Complex(0.0, 0.0)); // zeros at infinity go to DC
    f.gain = prototype.gain *
             numpy_divide(product_of_negated(prototype.zeros), product_of_negated(prototype.poles))
                 .real();
    return f;
}

Zpk lowpass_to_bandpass(const Zpk& prototype, double wo, double bw) {
    const std::size_t degree = relative_degree(prototype);
    std::vector<Complex> zeros, poles;
    for (const Complex& z : prototype.zeros) zeros.push_back(z * bw / 2.0);
    for (const Complex& p : prototype.poles) poles.push_back(p * bw / 2.0);
    Zpk f;
    f.zeros = split_around(zeros, wo);
    f.poles = split_around(poles, wo);
    f.zeros.insert(f.zeros.end(), degree, Complex(0.0, 0.0)); // half the zeros at infinity to DC
    f.gain = prototype.gain * std::pow(bw, static_cast<double>(degree));
    return f;
}

Zpk lowpass_to_bandstop(const Zpk& prototype, double wo, double bw) {
    const std::size_t degree = relative_degree(prototype);
    std::vector<Complex> zeros, poles;
    for (const Complex& z : prototype.zeros) zeros.push_back(numpy_divide(bw / 2.0, z));
    for (const Complex& p : prototype.poles) poles.push_back(numpy_divide(bw / 2.0, p));
    Zpk f;
    f.zeros = split_around(zeros, wo);
    f.poles = split_around(poles, wo);
    // Zeros at infinity move to the centre of the stop band.
    f.zeros.insert(f.zeros.end(), degree, Complex(0.0, wo));
    f.zeros.insert(f.zeros.end(), degree, Complex(0.0, -wo));
    f.gain = prototype.gain *
             numpy_divide(product_of_negated(prototype.zeros), product_of_negated(prototype.poles))
                 .real();
    return f;
}

Zpk bilinear(const Zpk& analog, double fs) {
    const std::size_t degree = relative_degree(analog);
    const double fs2 = 2.0 * fs;
    Zpk f;
    for (const Complex& z : analog.zeros) f.zeros.push_back(numpy_divide(fs2 + z, fs2 - z));
    for (const Complex& p : analog.poles) f.poles.push_back(numpy_divide(fs2 + p, fs2 - p));
    f.zeros.insert(f.zeros.end(), degree, Complex(-1.0, 0.0)); // zeros at infinity to Nyquist
    f.gain = analog.gain * numpy_divide(product_of_offset(fs2, analog.zeros),
                                        product_of_offset(fs2, analog.poles))
                               .real();
    return f;
}

} // namespace sensorflow::dsp::detail
