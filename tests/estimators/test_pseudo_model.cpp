// The pseudo-model EKF: against a textbook dense EKF written here from docs/pseudo_model.md (full
// F P F' + Q, Joseph update, hand-discretized offset models), consistency on data that follow its
// own equations (and the inconsistency of the filter that ignores the noise correlation), the
// paper's figure 4 graphs, the block's outputs and its configuration errors.
#include "graph_test_support.hpp"
#include "toml_value.hpp"

#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/estimation/pseudo_model_ekf.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iomanip>
#include <random>
#include <sstream>

using namespace sensorflow::testing;
namespace est = sensorflow::estimation;

namespace {

est::Model offset_model(const std::string& noise_toml) {
    return est::model_from_value(sensorflow::test::parse_toml("noise = [" + noise_toml + "]"));
}

// The equations of docs/pseudo_model.md, step by step, with dense matrices. phi_q(dt) gives the
// offset model's Phi and Q, computed here by hand.
struct DenseReference {
    std::function<std::pair<est::Matrix, est::Matrix>(double)> phi_q;
    est::RowVector h_o;
    double q_a = 0, q_k = 0, r = 0;
    bool modelled = true;
    est::Vector x;
    est::Matrix p;
    bool have_prev = false;
    double prev_z = 0;

    void step(double z, double dt) {
        const auto no = h_o.size(), n = no + 2, a = n - 1;
        auto [phi, q] = phi_q(dt);
        est::Matrix f = est::Matrix::Zero(n, n), qf = est::Matrix::Zero(n, n);
        f(0, 0) = 1;
        f.block(1, 1, no, no) = phi;
        qf(0, 0) = q_k * dt;
        qf.block(1, 1, no, no) = q;
        const double k = x(0), b = h_o.dot(x.segment(1, no));
        est::Vector xn = x;
        xn.segment(1, no) = phi * x.segment(1, no);
        if (have_prev) {
            xn(a) = (prev_z - b) / k;
            f(a, 0) = -(prev_z - b) / (k * k);
            f.block(a, 1, 1, no) = -h_o / k;
            qf(a, a) = q_a + (modelled ? 0.0 : r / (k * k));
        } else {
            f(a, a) = 1;
            qf(a, a) = q_a + r / (k * k);
        }
        x = xn;
        p = f * p * f.transpose() + qf;
        have_prev = !std::isnan(z);
        if (!have_prev) return;
        est::RowVector h(n);
        h << x(a), h_o, x(0);
        const double s = (h * p * h.transpose())(0, 0) + r;
        const est::Vector gain = p * h.transpose() / s;
        x += gain * (z - (x(0) * x(a) + h_o.dot(x.segment(1, no))));
        const est::Matrix ikh = est::Matrix::Identity(n, n) - gain * h;
        p = ikh * p * ikh.transpose() + gain * r * gain.transpose();
        prev_z = z;
    }
};

// Chi-square quantile by Wilson-Hilferty: accurate to well under 1% of the band for N > 100.
double chi2_quantile(double dof, double z_score) {
    const double c = 2.0 / (9.0 * dof);
    return dof * std::pow(1.0 - c + z_score * std::sqrt(c), 3.0);
}
constexpr double z_995 = 2.5758293035489004;

std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

const char* paper_arma =
    R"({ type = "arma", name = "offset", phi = [[1.0, 1.0], [-0.5, 0.0]], g = [1.1, -0.5], variance = 0.01 })";

// The paper's ARMA offset (section 4.2: Phi = [[1, 1], [-0.5, 0]], G = [1.1, -0.5], var w = 1e-2),
// simulated here independently of the library, started near its stationary distribution.
class PaperArmaOffset {
public:
    explicit PaperArmaOffset(std::mt19937_64& rng)
        : rng_(rng) {
        phi_ << 1.0, 1.0, -0.5, 0.0;
        g_ << 1.1, -0.5;
        for (int i = 0; i < 100; ++i) advance();
    }
    double value() const { return b_(0); }
    void advance() { b_ = phi_ * b_ + g_ * 0.1 * unit_(rng_); }

private:
    std::mt19937_64& rng_;
    std::normal_distribution<double> unit_{0.0, 1.0};
    Eigen::Matrix2d phi_;
    Eigen::Vector2d g_;
    Eigen::Vector2d b_ = Eigen::Vector2d::Zero();
};

} // namespace

TEST_CASE("pseudo-model EKF equals the dense textbook EKF, regular and irregular, with gaps") {
    // A drifting, uncertain sensitivity; an offset of Gauss-Markov (tau form) plus an exact
    // integrated random walk, both depending on dt, so that irregular steps are discretized.
    const double tau = 30.0, sigma = 0.05, q_irw = 1e-6;
    const est::Model model = offset_model(
        R"({ type = "gauss_markov", name = "gm", tau_s = 30.0, sigma = 0.05 },
           { type = "integrated_random_walk", name = "drift", q = 1e-6, initial_variance = 1.0 })");
    auto phi_q = [&](double dt) {
        est::Matrix phi = est::Matrix::Zero(3, 3), q = est::Matrix::Zero(3, 3);
        phi(0, 0) = std::exp(-dt / tau);
        q(0, 0) = sigma * sigma * (1 - std::exp(-2 * dt / tau));
        phi.block(1, 1, 2, 2) << 1, dt, 0, 1;
        q.block(1, 1, 2, 2) << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
        q.block(1, 1, 2, 2) *= q_irw;
        return std::pair{phi, q};
    };
    for (const bool irregular : {false, true})
        for (const bool modelled : {true, false})
            for (const bool dynamic : {false, true})
                for (const bool known_k : {false, true}) {
                    CAPTURE(irregular);
                    CAPTURE(modelled);
                    CAPTURE(dynamic);
                    CAPTURE(known_k); // the filter's arithmetic without the sensitivity's row
                    est::PseudoModelOptions o;
                    o.dt = 0.5;
                    o.sensitivity = 1.2;
                    o.sensitivity_variance = known_k ? 0.0 : 1e-3;
                    o.sensitivity_q = known_k ? 0.0 : 1e-5;
                    o.signal_variance_per_step = 1e-3;
                    o.signal_q = 2e-3;
                    o.measurement_variance = 4e-3;
                    o.signal_initial_variance = 100.0;
                    o.correlation =
                        modelled ? est::NoiseCorrelation::modelled : est::NoiseCorrelation::ignored;
                    // The factory's filter (fixed-size where the build has 5 states fixed) and the
                    // dynamic-size code, which larger offset models take.
                    std::unique_ptr<est::PseudoModelFilter> filter =
                        dynamic ? std::make_unique<est::detail::PseudoModelImpl<Eigen::Dynamic>>(
                                      model, o, *o.measurement_variance)
                                : est::make_pseudo_model_filter(model, o);
                    REQUIRE(filter->state_size() == 5);

                    DenseReference ref;
                    ref.phi_q = phi_q;
                    ref.h_o = est::RowVector(3);
                    ref.h_o << 1, 1, 0;
                    ref.q_k = o.sensitivity_q;
                    ref.r = *o.measurement_variance;
                    ref.modelled = modelled;
                    ref.x = est::Vector::Zero(5);
                    ref.x(0) = o.sensitivity;
                    ref.p = est::Matrix::Zero(5, 5);
                    ref.p(0, 0) = o.sensitivity_variance;
                    ref.p(1, 1) = sigma * sigma;
                    ref.p(2, 2) = ref.p(3, 3) = 1.0;
                    ref.p(4, 4) = 100.0;

                    std::mt19937_64 rng(7);
                    std::normal_distribution<double> noise(0.0, 0.1);
                    std::uniform_int_distribution<int> pick(0, 2);
                    const std::size_t count = 300;
                    std::vector<double> z(count), t(count), x(count * 5), p(count * 25);
                    double now = 0.0;
                    for (std::size_t i = 0; i < count; ++i) {
                        // Binary-exact periods, so that repeated steps are equal and hit the cache.
                        const double periods[] = {0.5, 0.25, 1.75};
                        now += irregular ? periods[pick(rng)] : 0.5;
                        t[i] = now;
                        z[i] = (i % 37 == 5 || i % 37 == 6)
                                   ? std::nan("")
                                   : 1.2 * std::sin(0.05 * now) + 0.3 + noise(rng);
                    }
                    // Two runs of the library (the split tests the state carried between chunks).
                    est::PseudoModelOutputs out;
                    out.state = x;
                    out.covariance = p;
                    const std::span<const double> times =
                        irregular ? std::span<const double>(t) : std::span<const double>();
                    auto part = [&](std::size_t from, std::size_t n) {
                        est::PseudoModelOutputs o2;
                        o2.state = std::span(x).subspan(from * 5, n * 5);
                        o2.covariance = std::span(p).subspan(from * 25, n * 25);
                        filter->run(std::span(z).subspan(from, n), o2,
                                    irregular ? times.subspan(from, n) : std::span<const double>());
                    };
                    part(0, 123);
                    part(123, count - 123);

                    double worst_x = 0, worst_p = 0;
                    for (std::size_t i = 0; i < count; ++i) {
                        const double dt = irregular ? (i == 0 ? o.dt : t[i] - t[i - 1]) : o.dt;
                        ref.q_a = o.signal_variance_per_step + o.signal_q * dt;
                        ref.step(z[i], dt);
                        for (int r = 0; r < 5; ++r) {
                            worst_x =
                                std::max(worst_x, std::abs(x[i * 5 + static_cast<std::size_t>(r)] -
                                                           ref.x(r)) /
                                                      (1.0 + std::abs(ref.x(r))));
                            for (int c = 0; c < 5; ++c)
                                worst_p = std::max(
                                    worst_p,
                                    std::abs(p[i * 25 + static_cast<std::size_t>(r * 5 + c)] -
                                             ref.p(r, c)) /
                                        (1e-6 + std::abs(ref.p(r, c))));
                        }
                    }
                    CHECK(worst_x < 1e-9);
                    CHECK(worst_p < 1e-9);
                    CHECK(filter->discretizations() == (irregular ? 3 : 1)); // 0.5, 0.25, 1.75
                }
}

TEST_CASE(
    "modelling the noise correlation makes the pseudo-model consistent; ignoring it does not") {
    // Data that follow the pseudo-model's own equations: a_{k+1} = a_k + v_k / k + w_k.
    const double k = 2.0, r = 4e-2, q_a = 1e-3;
    const std::size_t count = 20000, burn = 200;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> unit(0.0, 1.0);
    PaperArmaOffset offset(rng);
    std::vector<double> z(count), a(count);
    double signal = 0.5;
    for (std::size_t i = 0; i < count; ++i) {
        const double v = std::sqrt(r) * unit(rng);
        a[i] = signal;
        z[i] = k * signal + offset.value() + v;
        signal += v / k + std::sqrt(q_a) * unit(rng);
        offset.advance();
    }
    const est::Model model = offset_model(paper_arma);
    struct Outcome {
        double mean_nis, error_variance, filter_variance;
    };
    auto run = [&](est::NoiseCorrelation c) {
        est::PseudoModelOptions o;
        o.sensitivity = k;
        o.signal_variance_per_step = q_a;
        o.measurement_variance = r;
        o.correlation = c;
        auto f = est::make_pseudo_model_filter(model, o);
        std::vector<double> sig(count), sig_std(count), nis(count);
        f->run(z, {.signal = sig, .signal_std = sig_std, .nis = nis});
        double ns = 0, e2 = 0, p = 0;
        for (std::size_t i = burn; i < count; ++i) {
            ns += nis[i];
            e2 += (sig[i] - a[i]) * (sig[i] - a[i]);
            p += sig_std[i] * sig_std[i];
        }
        const double n = static_cast<double>(count - burn);
        return Outcome{ns / n, e2 / n, p / n};
    };
    const double n = static_cast<double>(count - burn);
    const double low = chi2_quantile(n, -z_995) / n, high = chi2_quantile(n, z_995) / n;
    const Outcome modelled = run(est::NoiseCorrelation::modelled);
    MESSAGE("modelled: mean NIS " << modelled.mean_nis << " in [" << low << ", " << high
                                  << "], error variance / P "
                                  << modelled.error_variance / modelled.filter_variance);
    CHECK(modelled.mean_nis > low);
    CHECK(modelled.mean_nis < high);
    CHECK(modelled.error_variance ==
          doctest::Approx(modelled.filter_variance).epsilon(0.10).scale(0.0));

    const Outcome ignored = run(est::NoiseCorrelation::ignored);
    MESSAGE("ignored: mean NIS " << ignored.mean_nis << ", error variance / P "
                                 << ignored.error_variance / ignored.filter_variance);
    CHECK(ignored.mean_nis < low);
    CHECK(ignored.error_variance / ignored.filter_variance < 0.9);
    CHECK(ignored.error_variance > modelled.error_variance);
}

TEST_CASE("paper figure 4: the pseudo-model halves the raw error on a step and on two sines") {
    for (const std::string name : {"fig4_step", "fig4_sines"}) {
        CAPTURE(name);
        const std::string text =
            read_text(std::string(SENSORFLOW_GRAPHS_DIR) + "/paper/" + name + ".toml");
        REQUIRE(!text.empty());
        std::vector<std::string> csv;
        for (const std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{4096}}) {
            const auto dir = temp_folder();
            const auto o = run_graph(text, {}, chunk, false, dir);
            REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
            REQUIRE_MESSAGE(o.error.empty(), o.error);
            const double raw = figure(o.result, "raw_error_stats", "rms");
            const double corrected = figure(o.result, "error_stats", "rms");
            if (chunk == 4096)
                MESSAGE(name << ": raw RMS " << raw << ", corrected RMS " << corrected);
            CHECK(raw > 0.1); // the offset really is there
            CHECK(corrected < 0.5 * raw);
            csv.push_back(read_text((dir / (name + ".csv")).string()));
        }
        CHECK(csv[0] == csv[1]);
        CHECK(csv[0] == csv[2]);
    }
}

TEST_CASE("pseudo_model_ekf block: named outputs agree with each other") {
    const std::string g = std::string(R"(
[graph]
connections = ["truth -> m.a", "offset -> m.b", "m -> ekf.in",
  "ekf.signal -> f.signal", "ekf.offset -> f.offset", "ekf.off -> f.off", "ekf.off_x1 -> f.x1",
  "ekf.off_std -> f.off_std", "ekf.off_x1_std -> f.x1_std", "ekf.offset_std -> f.offset_std",
  "ekf.sensitivity -> f.k", "ekf.nis -> f.nis", "ekf.innovation -> f.innovation", "ekf.log_likelihood -> f.llf"]
[blocks.truth]
type = "sine"
samples = 500
sample_rate_hz = 1.0
frequency_hz = 0.002
[blocks.offset]
type = "model_source"
samples = 500
sample_rate_hz = 1.0
model = { noise = [ { type = "arma", name = "off", phi = [[1.0, 1.0], [-0.5, 0.0]], g = [1.1, -0.5], variance = 0.01 } ] }
[blocks.m]
type = "add"
[blocks.ekf]
type = "pseudo_model_ekf"
outputs = ["signal", "offset", "off", "off.x1", "off_std", "off.x1_std", "offset_std", "sensitivity", "nis", "innovation", "log_likelihood"]
model = { noise = [ { type = "arma", name = "off", phi = [[1.0, 1.0], [-0.5, 0.0]], g = [1.1, -0.5], variance = 0.01 }, { type = "white", variance = 1e-4 } ] }
signal_variance_per_step = 1e-3
[blocks.f]
type = "csv_sink"
path = "out.csv"
columns = ["signal", "offset", "off", "x1", "off_std", "x1_std", "offset_std", "k", "nis", "innovation", "llf"]
)");
    const auto dir = temp_folder();
    const auto o = run_graph(g, {}, 64, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    const auto rows = read_csv_numbers(dir / "out.csv");
    REQUIRE(rows.size() == 500);
    double nis_sum = 0;
    for (const auto& r : rows) {
        // columns: t, signal, offset, off, x1, off_std, x1_std, offset_std, k, nis, innovation, llf
        CHECK(r[2] == doctest::Approx(r[3]));
        CHECK(r[3] == doctest::Approx(r[4])); // the ARMA's output is its first state
        CHECK(r[5] == doctest::Approx(r[6]));
        CHECK(r[5] == doctest::Approx(r[7]));
        CHECK(r[8] == 1.0);
        nis_sum += r[9];
    }
    CHECK(figure(o.result, "ekf", "mean_nis") == doctest::Approx(nis_sum / 500.0));
    CHECK(std::isfinite(figure(o.result, "ekf", "log_likelihood")));
}

TEST_CASE("pseudo_model_ekf configuration errors name their line") {
    const std::string head = R"(
[graph]
connections = ["src -> ekf.in", "ekf.signal -> sink"]
[blocks.src]
type = "constant"
samples = 10
[blocks.sink]
type = "null"
[blocks.ekf]
type = "pseudo_model_ekf"
)";
    struct Case {
        const char* body;
        const char* message;
        int line;
    };
    const Case cases[] = {
        {"model = { noise = [ { type = \"white\", variance = 1e-4 } ] }\nsensitivity = 0.0\n",
         "sensitivity", 12},
        {"model = { signal = [ { type = \"random_walk\", q = 1.0 } ], noise = [ { type = "
         "\"white\", variance = 1e-4 } ] }\n",
         "no signal model", 11},
        {"model = { noise = [ { type = \"gauss_markov\", tau_s = 10.0, sigma = 0.1 } ] }\n",
         "R > 0", 11},
        {"model = { noise = [ { type = \"white\", variance = 1e-4 } ] }\noutputs = [\"signal\", "
         "\"ofset\"]\n",
         "did you mean 'offset'", 12},
        {"model = { noise = [ { type = \"arma\", ar = [1.2], variance = 1e-2 } ] }\n"
         "measurement_variance = 1e-4\n",
         "stationary", 11},
    };
    for (const Case& c : cases) {
        CAPTURE(c.body);
        const auto d = graph_errors(head + c.body);
        REQUIRE(!d.empty());

        const std::string all = d.format();
        CAPTURE(all);
        CHECK(all.find(c.message) != std::string::npos);
        CHECK(d.items().front().where.line == c.line);
    }
}

TEST_CASE("pseudo_model_ekf on a recording's own irregular time steps, with a gap") {
    // The block on a CSV with a time column must equal the library given the same timestamps:
    // the stream's times reach the filter, which discretizes its offset model per actual step.
    const auto dir = temp_folder();
    std::ostringstream csv;
    csv << "time_s,z\n";
    std::vector<double> t, z;
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.05);
    double now = 0.0;
    for (int i = 0; i < 400; ++i) {
        now += (i % 3 == 0) ? 0.02 : 0.01;
        if (i == 200) now += 0.5; // a dropped stretch
        t.push_back(now);
        z.push_back(i >= 100 && i < 110 ? std::nan("") : (i > 250 ? 1.0 : 0.0) + noise(rng));
        csv << std::setprecision(17) << now << ',';
        if (!std::isnan(z.back())) csv << z.back();
        csv << '\n';
    }
    write_file(dir / "irregular.csv", csv.str());
    const char* offset =
        R"({ type = "gauss_markov", name = "gm", tau_s = 2.0, sigma = 0.1 }, { type = "random_walk", name = "rw", q = 1e-4 })";
    const std::string g = std::string(R"(
[graph]
connections = ["src.z -> ekf.in", "ekf.signal -> f.signal", "ekf.rw -> f.rw"]
[blocks.src]
type = "csv_source"
path = "irregular.csv"
columns = ["z"]
time_column = "time_s"
[blocks.ekf]
type = "pseudo_model_ekf"
outputs = ["signal", "rw"]
signal_q = 0.5
measurement_variance = 2.5e-3
model = { noise = [ )") + offset +
                          R"( ] }
[blocks.f]
type = "csv_sink"
path = "out.csv"
columns = ["signal", "rw"]
)";
    const auto o = run_graph(g, {}, 7, false, dir);
    REQUIRE_MESSAGE(o.valid, o.diagnostics.format());
    REQUIRE_MESSAGE(o.error.empty(), o.error);
    const auto rows = read_csv_numbers(dir / "out.csv");
    REQUIRE(rows.size() == 400);

    est::PseudoModelOptions opt;
    opt.dt = 0.01; // the stream's nominal period (its median step): the step into the first sample
    opt.signal_q = 0.5;
    opt.measurement_variance = 2.5e-3;
    const est::Model model = offset_model(offset);
    auto filter = est::make_pseudo_model_filter(model, opt);
    std::vector<double> state(400 * 4);
    filter->run(z, {.state = state}, t);
    double worst = 0;
    for (std::size_t i = 0; i < 400; ++i) {
        CHECK(rows[i][0] == doctest::Approx(t[i]).epsilon(1e-12));
        worst = std::max(worst, std::abs(rows[i][1] - state[i * 4 + 3]));
        worst = std::max(worst, std::abs(rows[i][2] - state[i * 4 + 2]));
    }
    CHECK(worst < 1e-9);
    // Steps 0.01, 0.02 and 0.51 s, whatever their last bits: three discretizations.
    CHECK(figure(o.result, "ekf", "discretizations") == 3);
}

TEST_CASE(
    "the innovation-gated pseudo-model follows a step at once and attenuates as the fixed one") {
    // A step of 1 at sample 3000 through the paper's ARMA offset; a fixed filter tuned for
    // attenuation (small signal noise) against the same filter with an adaptive gate.
    const std::size_t count = 6000, step_at = 3000;
    std::mt19937_64 rng(3);
    PaperArmaOffset offset(rng);
    std::vector<double> z(count), truth(count);
    for (std::size_t i = 0; i < count; ++i) {
        truth[i] = i >= step_at ? 1.0 : 0.0;
        z[i] = truth[i] + offset.value();
        offset.advance();
    }
    const est::Model model = offset_model(paper_arma);
    struct Figures {
        double static_rms;   // error before the step, after the start-up
        std::size_t rise;    // samples from the step until the estimate stays above 0.9
        std::size_t adapted; // samples the gate opened on
    };
    auto run = [&](double gate) {
        est::PseudoModelOptions o;
        o.signal_variance_per_step = 1e-5;
        o.measurement_variance = 1e-4;
        o.adaptive_gate = gate;
        o.adaptive_signal_variance = 1.0;
        auto f = est::make_pseudo_model_filter(model, o);
        std::vector<double> sig(count);
        f->run(z, {.signal = sig});
        double e2 = 0;
        for (std::size_t i = 500; i < step_at; ++i) e2 += (sig[i] - truth[i]) * (sig[i] - truth[i]);
        std::size_t settled = count;
        for (std::size_t i = count; i-- > step_at;)
            if (sig[i] < 0.9) {
                settled = i + 1;
                break;
            }
        return Figures{std::sqrt(e2 / static_cast<double>(step_at - 500)),
                       (settled == count ? step_at : settled) - step_at, f->adaptations()};
    };
    const Figures fixed = run(0.0);
    const Figures adaptive = run(chi2_quantile(1.0, 3.0902323061678132)); // ~99.9% gate
    MESSAGE("fixed: static RMS " << fixed.static_rms << ", rise " << fixed.rise
                                 << " samples; adaptive: static RMS " << adaptive.static_rms
                                 << ", rise " << adaptive.rise << " samples, gate opened "
                                 << adaptive.adapted << " times");
    CHECK(fixed.adapted == 0);
    CHECK(adaptive.adapted >= 1);
    CHECK(adaptive.static_rms < 1.1 * fixed.static_rms);
    CHECK(5 * adaptive.rise <= fixed.rise);
}

TEST_CASE("the structured pseudo-model kernel equals the dense EKF and the general code, and "
          "reusing its converged covariance changes no bit") {
    // Offset models read through their first state: the paper's ARMA (2 states), a
    // Gauss-Markov process (1), an integrated random walk (2).
    const char* models[] = {
        paper_arma,
        R"({ type = "gauss_markov", name = "gm", tau_s = 30.0, sigma = 0.05 })",
        R"({ type = "integrated_random_walk", name = "drift", q = 1e-6, initial_variance = 1.0 })",
    };
    const std::vector<std::string> names = {
        "signal",      "signal_std",      "offset",     "offset_std",
        "sensitivity", "sensitivity_std", "innovation", "innovation_variance",
        "nis",         "log_likelihood"};
    const std::size_t count = 6000;
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.05);
    std::vector<double> z(count);
    for (std::size_t i = 0; i < count; ++i) // gaps of 1 and 3 samples, long clean stretches
        z[i] = (i % 1500 == 700 || (i % 1500 >= 1200 && i % 1500 < 1203))
                   ? std::nan("")
                   : 1.2 * std::sin(0.01 * static_cast<double>(i)) + 0.3 + noise(rng);
    for (const char* noise_model : models)
        for (const bool modelled : {true, false}) {
            CAPTURE(noise_model);
            CAPTURE(modelled);
            const est::Model model = offset_model(noise_model);
            est::PseudoModelOptions o;
            o.dt = 0.5;
            o.sensitivity = 1.2; // known and constant
            o.signal_variance_per_step = 1e-3;
            o.measurement_variance = 4e-3;
            o.correlation =
                modelled ? est::NoiseCorrelation::modelled : est::NoiseCorrelation::ignored;
            // Each filter's outputs, run in chunks of 1, 7 and the rest.
            auto run = [&](bool structured, bool reuse) {
                est::PseudoModelOptions so = o;
                so.structured = structured;
                so.reuse_fixed_point = reuse;
                auto filter = est::make_pseudo_model_filter(model, so);
                std::vector<std::vector<double>> out(names.size(), std::vector<double>(count));
                std::size_t from = 0;
                for (std::size_t n : {std::size_t{1}, std::size_t{7}, count - 8}) {
                    est::PseudoModelOutputs po;
                    std::span<double>* spans[] = {&po.signal,      &po.signal_std,
                                                  &po.offset,      &po.offset_std,
                                                  &po.sensitivity, &po.sensitivity_std,
                                                  &po.innovation,  &po.innovation_variance,
                                                  &po.nis,         &po.log_likelihood};
                    for (std::size_t k = 0; k < names.size(); ++k)
                        *spans[k] = std::span(out[k]).subspan(from, n);
                    filter->run(std::span(z).subspan(from, n), po);
                    from += n;
                }
                out.push_back({filter->nis_sum(), static_cast<double>(filter->observed())});
                // The paper's model reaches the recursion's fixed point, so that the reuse is
                // what is tested; the others may or may not within this recording.
                if (structured && reuse && noise_model == paper_arma) {
                    REQUIRE(filter->covariance_fixed_point().has_value());
                    CHECK(*filter->covariance_fixed_point() < 700); // before the first gap
                }
                if (!structured || !reuse) CHECK_FALSE(filter->covariance_fixed_point());
                if (filter->covariance_fixed_point())
                    MESSAGE(std::string(noise_model).substr(0, 40), " modelled ", modelled,
                            ": fixed point at sample ", *filter->covariance_fixed_point());
                return out;
            };
            const auto reused = run(true, true), recomputed = run(true, false),
                       general = run(false, false);
            for (std::size_t k = 0; k <= names.size(); ++k) {
                CAPTURE(k < names.size() ? names[k] : std::string("nis_sum, observed"));
                std::size_t differing_bits = 0;
                double worst = 0.0;
                for (std::size_t i = 0; i < reused[k].size(); ++i) {
                    const double a = reused[k][i], b = recomputed[k][i], g = general[k][i];
                    differing_bits += std::memcmp(&a, &b, sizeof a) != 0;
                    if (std::isnan(g)) {
                        CHECK(std::isnan(a));
                        continue;
                    }
                    worst = std::max(worst, std::abs(a - g) / (1.0 + std::abs(g)));
                }
                CHECK(differing_bits == 0); // reusing the fixed point changes nothing
                CHECK(worst == 0.0);        // nor does the structured kernel
            }
            // And the dense textbook EKF, independently of the library's arithmetic.
            DenseReference ref;
            ref.phi_q = [&](double dt) {
                est::Matrix phi(model.state_size(), model.state_size()), q = phi;
                model.transition(dt, phi, q);
                return std::pair{phi, q};
            };
            ref.h_o = est::RowVector::Zero(static_cast<Eigen::Index>(model.state_size()));
            ref.h_o(0) = 1.0;
            ref.q_a = o.signal_variance_per_step;
            ref.r = *o.measurement_variance;
            ref.modelled = modelled;
            const auto no = static_cast<Eigen::Index>(model.state_size());
            ref.x = est::Vector::Zero(no + 2);
            ref.x(0) = o.sensitivity;
            ref.x.segment(1, no) = model.initial_mean();
            ref.p = est::Matrix::Zero(no + 2, no + 2);
            ref.p.block(1, 1, no, no) = model.initial_covariance(o.dt);
            ref.p(no + 1, no + 1) = model.default_initial_variance();
            double worst_signal = 0.0, worst_std = 0.0;
            for (std::size_t i = 0; i < count; ++i) {
                ref.step(z[i], o.dt);
                worst_signal = std::max(worst_signal, std::abs(reused[0][i] - ref.x(no + 1)) /
                                                          (1.0 + std::abs(ref.x(no + 1))));
                worst_std =
                    std::max(worst_std, std::abs(reused[1][i] - std::sqrt(ref.p(no + 1, no + 1))));
            }
            CHECK(worst_signal < 1e-9);
            CHECK(worst_std < 1e-9);
        }
}
