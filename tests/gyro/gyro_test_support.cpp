#include "gyro_test_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <numeric>

namespace sensorflow::testing {

const std::vector<std::string>& gyro_ports() {
    static const std::vector<std::string> ports = {"rate",        "temperature", "true_rate",
                                                   "true_offset", "bias_gm",     "rate_rw",
                                                   "drift_irw",   "thermal_bias"};
    return ports;
}

std::string with_terms_off(const std::string& params, const std::vector<std::string>& keep) {
    static const char* const off[][2] = {
        {"arw_dps_per_sqrt_hz", "0.0"}, {"gm_sigma_dps", "0.0"},
        {"rrw_dps_per_sqrt_s", "0.0"},  {"irw_q", "0.0"},
        {"thermal_bias_dps", "[]"},     {"scale_error", "0.0"},
        {"scale_tc_per_degc", "0.0"},   {"adc_bits", "0"},
        {"full_scale_dps", "0.0"},      {"temperature_noise_degc", "0.0"}};
    std::string text = "\n";
    text.append(params);
    std::string out = params;
    for (const auto& [key, value] : off) {
        std::string line = "\n";
        line.append(key).append(" =");
        if (text.find(line) == std::string::npos &&
            std::find(keep.begin(), keep.end(), key) == keep.end())
            out.append(line).append(" ").append(value);
    }
    return out + "\n";
}

Columns simulate_gyro(const std::string& params, const std::vector<std::string>& ports,
                      std::size_t chunk_size) {
    const auto dir = temp_folder();
    std::string connections, columns;
    for (const std::string& p : ports) {
        if (!connections.empty()) {
            connections += ", ";
            columns += ", ";
        }
        connections.append("\"g.").append(p).append(" -> out.").append(p).append("\"");
        columns.append("\"").append(p).append("\"");
    }
    std::string graph = "[graph]\nconnections = [";
    graph.append(connections)
        .append("]\n[blocks.g]\ntype = \"gyro\"\n")
        .append(params)
        .append("\n[blocks.out]\ntype = \"csv_sink\"\npath = \"out.csv\"\ntime = false\n")
        .append("columns = [")
        .append(columns)
        .append("]\n");
    const auto o = run_graph(graph, {}, chunk_size, false, dir);
    REQUIRE_MESSAGE((o.valid && o.error.empty()), (o.error + o.diagnostics.format()));
    Columns out;
    for (const auto& row : read_csv_numbers(dir / "out.csv"))
        for (std::size_t c = 0; c < ports.size(); ++c) out[ports[c]].push_back(row.at(c));
    return out;
}

double mean(const std::vector<double>& x) {
    return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double variance(const std::vector<double>& x) {
    const double m = mean(x);
    double s = 0;
    for (double v : x) s += (v - m) * (v - m);
    return s / static_cast<double>(x.size());
}

double lag1_correlation(const std::vector<double>& x) {
    const double m = mean(x);
    double num = 0, den = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        den += (x[i] - m) * (x[i] - m);
        if (i) num += (x[i] - m) * (x[i - 1] - m);
    }
    return num / den;
}

std::vector<double> differences(const std::vector<double>& x) {
    std::vector<double> d;
    for (std::size_t i = 1; i < x.size(); ++i) d.push_back(x[i] - x[i - 1]);
    return d;
}

} // namespace sensorflow::testing
