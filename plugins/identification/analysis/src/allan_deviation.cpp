#include "sensorflow/identification/allan_deviation.hpp"

#include "sensorflow/errors.hpp"
#include "sensorflow/identification/data_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sensorflow::identification {
namespace {

// The phase (cumulative sum of the rate) as an unevaluated double-double hi + lo. At tau0 the
// differences of the phase are as small as single rate samples while the phase itself grows
// like sqrt(n) (or n) times them: plain doubles would lose 1e-10 of relative accuracy on hours
// of data. A difference of two double-doubles, (hi_b - hi_a) + (lo_b - lo_a), is accurate to
// ~eps relative to the difference itself: hi_b - hi_a is exact when the two are close
// (Sterbenz) and otherwise already as large as the phase. Unlike long double this keeps the
// inner loops in SSE doubles, 4-5 times faster.
struct Phase {
    std::vector<double> hi;
    // |lo| < ulp(hi) / 2, so single precision keeps it to ~1e-8 ulp of hi, far below what the
    // differences need; it cuts the memory traffic that bounds these loops by a quarter.
    std::vector<float> lo;
    std::size_t size() const { return hi.size(); }
    // x_b - x_a
    double difference(std::size_t b, std::size_t a) const {
        return (hi[b] - hi[a]) + (static_cast<double>(lo[b]) - static_cast<double>(lo[a]));
    }
};

Phase cumulative_phase(std::span<const double> rate) {
    // The mean goes first: the variances do not depend on it and the phase stays small.
    long double sum = 0.0L;
    for (double y : rate) sum += y;
    const auto mean = static_cast<double>(sum / static_cast<long double>(rate.size()));
    Phase x{std::vector<double>(rate.size() + 1), std::vector<float>(rate.size() + 1)};
    double hi = 0.0, lo = 0.0;
    x.hi[0] = x.lo[0] = 0.0;
    for (std::size_t i = 0; i < rate.size(); ++i) {
        const double y = rate[i] - mean;
        const double s = hi + y; // Knuth's two-sum: s + e == hi + y exactly
        const double v = s - hi;
        const double e = (hi - (s - v)) + (y - v);
        const double t = lo + e;
        hi = s + t; // renormalise so that |lo| stays below half an ulp of hi
        lo = t - (hi - s);
        x.hi[i + 1] = hi;
        x.lo[i + 1] = static_cast<float>(lo);
    }
    return x;
}

// Sum of squares with four independent accumulators: shorter dependency chain, and a smaller
// rounding error than one running sum.
template <class Term>
double sum_of_squares(std::size_t count, Term term) {
    double acc[4] = {0.0, 0.0, 0.0, 0.0};
    std::size_t i = 0;
    for (; i + 4 <= count; i += 4) {
        for (std::size_t k = 0; k < 4; ++k) {
            const double d = term(i + k);
            acc[k] += d * d;
        }
    }
    for (; i < count; ++i) {
        const double d = term(i);
        acc[0] += d * d;
    }
    return (acc[0] + acc[1]) + (acc[2] + acc[3]);
}

double overlapping_allan_variance(const Phase& x, std::size_t m) {
    const std::size_t terms = x.size() - 2 * m;
    const double sum = sum_of_squares(terms, [&](std::size_t i) {
        return x.difference(i + 2 * m, i + m) - x.difference(i + m, i);
    });
    const auto mm = static_cast<double>(m);
    return sum / (2.0 * mm * mm * static_cast<double>(terms));
}

double modified_allan_variance(const Phase& x, std::size_t m) {
    auto second_difference = [&](std::size_t i) {
        return x.difference(i + 2 * m, i + m) - x.difference(i + m, i);
    };
    const std::size_t terms = x.size() - 3 * m + 1;
    // Sliding window sum of m second differences. Each slide adds one rounding error of the
    // size of a second difference; Kahan compensation keeps n of them from accumulating.
    double window = 0.0, compensation = 0.0;
    auto add = [&](double value) {
        const double y = value - compensation;
        const double t = window + y;
        compensation = (t - window) - y;
        window = t;
    };
    for (std::size_t i = 0; i < m; ++i) add(second_difference(i));
    double sum = window * window;
    for (std::size_t j = 1; j < terms; ++j) {
        add(second_difference(j + m - 1) - second_difference(j - 1));
        sum += window * window;
    }
    const auto mm = static_cast<double>(m);
    return sum / (2.0 * mm * mm * mm * mm * static_cast<double>(terms));
}

double overlapping_hadamard_variance(const Phase& x, std::size_t m) {
    const std::size_t terms = x.size() - 3 * m;
    const double sum = sum_of_squares(terms, [&](std::size_t i) {
        return x.difference(i + 3 * m, i + 2 * m) - 2.0 * x.difference(i + 2 * m, i + m) +
               x.difference(i + m, i);
    });
    const auto mm = static_cast<double>(m);
    return sum / (6.0 * mm * mm * static_cast<double>(terms));
}

std::size_t term_count(AllanKind kind, std::size_t n, std::size_t m) {
    switch (kind) {
    case AllanKind::overlapping:
        return n - 2 * m + 1;
    case AllanKind::modified:
        return n - 3 * m + 2;
    case AllanKind::hadamard:
        return n - 3 * m + 1;
    }
    return 0;
}

const char* kind_name(AllanKind kind) {
    switch (kind) {
    case AllanKind::overlapping:
        return "overlapping Allan deviation";
    case AllanKind::modified:
        return "modified Allan deviation";
    case AllanKind::hadamard:
        return "overlapping Hadamard deviation";
    }
    return "Allan deviation";
}

// Neighbours on the slope scale of a noise type; white and flicker phase noise share a slope.
std::vector<PowerLawNoise> plausible_noises(PowerLawNoise noise) {
    switch (noise) {
    case PowerLawNoise::white_phase:
    case PowerLawNoise::flicker_phase:
        return {PowerLawNoise::white_phase, PowerLawNoise::flicker_phase,
                PowerLawNoise::white_frequency};
    case PowerLawNoise::white_frequency:
        return {PowerLawNoise::flicker_phase, PowerLawNoise::white_frequency,
                PowerLawNoise::flicker_frequency};
    case PowerLawNoise::flicker_frequency:
        return {PowerLawNoise::white_frequency, PowerLawNoise::flicker_frequency,
                PowerLawNoise::random_walk_frequency};
    case PowerLawNoise::random_walk_frequency:
        return {PowerLawNoise::flicker_frequency, PowerLawNoise::random_walk_frequency};
    }
    return {noise};
}

} // namespace

std::size_t clusters_per_term(AllanKind kind) {
    return kind == AllanKind::overlapping ? 2 : 3;
}

std::vector<std::size_t> cluster_sizes(std::size_t sample_count, const AllanOptions& options) {
    const std::size_t spans = clusters_per_term(options.kind);
    if (sample_count < spans) {
        throw DataError(std::string(kind_name(options.kind)) + ": " + std::to_string(sample_count) +
                        " samples, but even the shortest cluster " + "time needs at least " +
                        std::to_string(spans));
    }
    std::vector<std::size_t> sizes;
    if (options.grid == ClusterGrid::explicit_sizes) {
        if (options.cluster_sizes.empty()) {
            throw ConfigError("explicit cluster grid selected but no cluster sizes given");
        }
        sizes = options.cluster_sizes;
        std::sort(sizes.begin(), sizes.end());
        sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
        if (sizes.front() == 0) throw ConfigError("cluster size 0 requested; sizes start at 1");
        if (sizes.back() * spans > sample_count) {
            throw DataError(std::string(kind_name(options.kind)) + ": cluster size " +
                            std::to_string(sizes.back()) + " needs at least " +
                            std::to_string(sizes.back() * spans) + " samples, the record has " +
                            std::to_string(sample_count));
        }
        return sizes;
    }
    const std::size_t min_clusters = std::max(spans, options.min_disjoint_clusters);
    return cluster_size_grid(std::max<std::size_t>(1, sample_count / min_clusters), options);
}

std::vector<std::size_t> cluster_size_grid(std::size_t largest, const AllanOptions& options) {
    std::vector<std::size_t> sizes;
    if (options.grid == ClusterGrid::explicit_sizes) {
        throw ConfigError("cluster_size_grid: an explicit grid has no generated sizes");
    }
    if (options.grid == ClusterGrid::octave) {
        for (std::size_t m = 1; m <= largest; m *= 2) sizes.push_back(m);
        return sizes;
    }
    if (options.points_per_decade == 0) throw ConfigError("points_per_decade must be at least 1");
    for (unsigned k = 0;; ++k) {
        const double m =
            std::round(std::pow(10.0, k / static_cast<double>(options.points_per_decade)));
        if (m > static_cast<double>(largest)) break;
        const auto size = static_cast<std::size_t>(m);
        if (sizes.empty() || size != sizes.back()) sizes.push_back(size);
    }
    return sizes;
}

AllanCurve allan_deviation(std::span<const double> rate, double sample_rate_hz,
                           const AllanOptions& options) {
    require_sample_rate(sample_rate_hz);
    require_finite(rate, kind_name(options.kind));
    const auto sizes = cluster_sizes(rate.size(), options);
    require_not_constant(rate, kind_name(options.kind));

    const Phase x = cumulative_phase(rate);
    AllanCurve curve{options.kind, sample_rate_hz, rate.size(), options.confidence, {}};
    curve.points.reserve(sizes.size());
    for (std::size_t m : sizes) {
        AllanPoint point;
        point.m = m;
        point.tau_s = static_cast<double>(m) / sample_rate_hz;
        switch (options.kind) {
        case AllanKind::overlapping:
            point.variance = overlapping_allan_variance(x, m);
            break;
        case AllanKind::modified:
            point.variance = modified_allan_variance(x, m);
            break;
        case AllanKind::hadamard:
            point.variance = overlapping_hadamard_variance(x, m);
            break;
        }
        point.deviation = std::sqrt(point.variance);
        point.terms = term_count(options.kind, rate.size(), m);
        curve.points.push_back(point);
    }

    assign_intervals(curve, options.noise);
    return curve;
}

void assign_intervals(AllanCurve& curve, std::optional<PowerLawNoise> noise) {
    const auto slopes = local_slopes(curve.points);
    for (std::size_t k = 0; k < curve.points.size(); ++k) {
        AllanPoint& point = curve.points[k];
        const PowerLawNoise read_off = std::isfinite(slopes[k])
                                           ? noise_from_allan_variance_slope(slopes[k])
                                           : PowerLawNoise::white_frequency;
        if (curve.kind != AllanKind::overlapping) {
            point.noise = noise.value_or(read_off);
            point.edf = disjoint_terms_edf(curve.sample_count, point.m);
        } else if (noise) {
            point.noise = *noise;
            point.edf = overlapping_allan_edf(point.noise, curve.sample_count, point.m);
        } else {
            // A slope read off a noisy curve may name the wrong neighbour, and the EDFs differ
            // by orders of magnitude at long tau (white phase noise keeps ~n/2): take the
            // smallest EDF among the plausible types, i.e. the widest interval.
            point.noise = read_off;
            point.edf = std::numeric_limits<double>::infinity();
            for (PowerLawNoise plausible : plausible_noises(point.noise)) {
                point.edf = std::min(point.edf,
                                     overlapping_allan_edf(plausible, curve.sample_count, point.m));
            }
        }
        const auto interval =
            chi_square_variance_interval(point.variance, point.edf, curve.confidence);
        point.deviation_low = std::sqrt(interval.low);
        point.deviation_high = std::sqrt(interval.high);
    }
}

std::vector<double> local_slopes(const std::vector<AllanPoint>& points) {
    std::vector<double> slopes(points.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < points.size(); ++k) {
        const std::size_t lo = k < 2 ? 0 : k - 2;
        const std::size_t hi = std::min(points.size() - 1, k + 2);
        if (hi == lo) continue;
        double su = 0, sv = 0, suu = 0, suv = 0;
        const auto count = static_cast<double>(hi - lo + 1);
        for (std::size_t i = lo; i <= hi; ++i) {
            const double u = std::log(points[i].tau_s), v = std::log(points[i].variance);
            su += u;
            sv += v;
            suu += u * u;
            suv += u * v;
        }
        slopes[k] = (count * suv - su * sv) / (count * suu - su * su);
    }
    return slopes;
}

} // namespace sensorflow::identification
