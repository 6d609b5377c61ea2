// Allan-family deviations of rate samples (deg/s from a gyro, m/s^2 from an accelerometer) on a
// log-spaced grid of cluster times.
//
// Input: n rate samples y_i at sample rate fs; tau0 = 1 / fs; cluster time tau = m tau0 (s).
// With the phase (angle) x_k = tau0 * sum_{i<k} y_i, k = 0..n:
//   overlapping Allan   s^2 = sum_{i=0}^{n-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2 / (2 tau^2 (n-2m+1))
//   modified Allan      s^2 = sum_{j=0}^{n-3m+1} (sum_{i=j}^{j+m-1} (x_{i+2m} - 2 x_{i+m} + x_i))^2
//                             / (2 m^2 tau^2 (n-3m+2))
//   overlapping Hadamard s^2 = sum_{i=0}^{n-3m} (x_{i+3m} - 3 x_{i+2m} + 3 x_{i+m} - x_i)^2
//                             / (6 tau^2 (n-3m+1))
// Deviations are in the unit of the rate samples. Each cluster time costs O(n): the phase is a
// cumulative sum kept as a double-double (so long records do not lose the small differences at
// short tau), and the modified variance's inner sums slide.
#pragma once

#include "sensorflow/identification/equivalent_dof.hpp"

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

namespace sensorflow::identification {

enum class AllanKind { overlapping, modified, hadamard };

enum class ClusterGrid {
    octave,     ///< m = 1, 2, 4, 8, ...
    per_decade, ///< points_per_decade log-spaced m per decade (rounded, duplicates dropped)
    explicit_sizes
};

struct AllanOptions {
    AllanKind kind = AllanKind::overlapping;
    ClusterGrid grid = ClusterGrid::octave;
    unsigned points_per_decade = 10;
    std::vector<std::size_t> cluster_sizes; ///< for ClusterGrid::explicit_sizes
    /// Largest cluster sizes kept: those with at least this many disjoint clusters, floor(n/m)
    /// (never fewer than the 2 or 3 that the variance needs). Fewer clusters give EDF near 1.
    std::size_t min_disjoint_clusters = 4;
    double confidence = 0.683; ///< of the chi-square intervals (0.683: one-sigma)
    /// Noise type for the EDF of every point. Unset: chosen per point from the local slope of
    /// the curve (least squares over +-2 neighbours, see noise_from_allan_variance_slope), and
    /// for overlapping Allan the smallest EDF of that type and its neighbours on the slope
    /// scale is used (conservative: a misread slope cannot claim a huge EDF).
    std::optional<PowerLawNoise> noise;
};

struct AllanPoint {
    std::size_t m = 0;      ///< cluster size in samples
    double tau_s = 0.0;     ///< cluster time m / fs
    double variance = 0.0;  ///< (rate unit)^2
    double deviation = 0.0; ///< rate unit
    std::size_t terms = 0;  ///< number of (overlapping) difference terms averaged
    PowerLawNoise noise = PowerLawNoise::white_frequency; ///< used for the EDF
    double edf = 0.0;
    double deviation_low = 0.0; ///< confidence interval of the deviation
    double deviation_high = 0.0;
};

struct AllanCurve {
    AllanKind kind = AllanKind::overlapping;
    double sample_rate_hz = 0.0;
    std::size_t sample_count = 0;
    double confidence = 0.0;
    std::vector<AllanPoint> points;
};

/// How many rate samples one difference term of `kind` spans, in clusters (2 or 3).
std::size_t clusters_per_term(AllanKind kind);

/// The cluster sizes the options select for n samples, ascending; throws DataError when the
/// record is too short for even m = 1 (or for a requested explicit size).
std::vector<std::size_t> cluster_sizes(std::size_t sample_count, const AllanOptions& options);

/// The octave or per-decade grid's cluster sizes from 1 up to `largest` inclusive, ascending.
std::vector<std::size_t> cluster_size_grid(std::size_t largest, const AllanOptions& options);

/// Local log-log slope of a variance curve at each point: least-squares line through the point
/// and up to two neighbours on each side (a single pair of noisy end points easily fakes -2).
std::vector<double> local_slopes(const std::vector<AllanPoint>& points);

/// Sets each point's noise type, EDF and confidence interval (at curve.confidence, from
/// curve.sample_count): `noise` for every point when given; otherwise read off the local slope,
/// and for overlapping Allan the smallest EDF of that type and its neighbours on the slope scale
/// (conservative: a misread slope cannot claim a huge EDF).
void assign_intervals(AllanCurve& curve, std::optional<PowerLawNoise> noise = std::nullopt);

/// The deviation curve of `rate` sampled at `sample_rate_hz`. Throws DataError for NaN samples
/// (naming the first), constant or too-short records; ConfigError for bad options.
AllanCurve allan_deviation(std::span<const double> rate, double sample_rate_hz,
                           const AllanOptions& options = {});

} // namespace sensorflow::identification
