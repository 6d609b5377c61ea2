// A sink's input samples as rows: CSV lines (shortest round-trip numbers) or little-endian binary
// records, one row per sample and one column per channel of each input port, optionally led by
// the time. csv_sink and the live sinks share it, so a file and a socket carry the same bytes.
#pragma once

#include "sensorflow/block.hpp"
#include "sensorflow/output_file.hpp"

#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace sensorflow {

class SampleRows {
public:
    enum class Format { csv, float32, float64 };

    struct Options {
        Format format = Format::csv;
        bool time = true;              ///< a first column time_s
        bool sequence = false;         ///< before it, the sample's index in the stream (seq)
        bool missing_as_empty = false; ///< csv: a missing sample as an empty field, not "nan"
    };

    /// The columns: every channel of every input port, named PORT or PORT_CHANNEL.
    void start(const StartContext& ctx, const std::vector<std::string>& port_names,
               Options options) {
        options_ = options;
        rate_ = ctx.input(0).sample_rate_hz;
        t0_ = ctx.input(0).start_time_s;
        names_.clear();
        columns_.clear();
        if (options.sequence) names_.push_back("seq");
        if (options.time) names_.push_back("time_s");
        for (std::size_t port = 0; port < ctx.input_count() && port < port_names.size(); ++port)
            for (std::size_t c = 0; c < ctx.input_channels(port); ++c) {
                const std::string& channel = ctx.input(port, c).channel;
                std::string name = port_names[port];
                if (ctx.input_channels(port) > 1)
                    name += "_" + (channel.empty() ? std::to_string(c) : channel);
                names_.push_back(std::move(name));
                columns_.push_back({port, c});
            }
    }

    /// Every column's name, in order (seq, time_s first when asked for).
    const std::vector<std::string>& names() const { return names_; }
    /// "name,name,...\n" for csv; nothing for binary records.
    std::string header() const {
        if (options_.format != Format::csv) return {};
        std::string line;
        for (const std::string& n : names_) line += (line.empty() ? "" : ",") + n;
        return line + "\n";
    }
    /// Bytes of one binary record (0 for csv).
    std::size_t record_bytes() const {
        const std::size_t width = options_.format == Format::float32 ? 4 : 8;
        return options_.format == Format::csv ? 0 : width * names_.size();
    }

    /// Appends the rows of samples [first, end) of this call's inputs.
    void append(const ProcessContext& ctx, std::size_t first, std::size_t end,
                std::string& out) const {
        const auto time = ctx.in_time(0);
        const std::uint64_t position = ctx.in_position(0);
        for (std::size_t i = first; i < end; ++i) {
            bool any = false;
            auto put = [&](double v, bool empty_if_missing) {
                if (options_.format == Format::csv) {
                    if (any) out += ',';
                    if (!(empty_if_missing && is_missing(v))) append_number(out, v);
                } else if (options_.format == Format::float32) {
                    const float f = static_cast<float>(v);
                    out.append(reinterpret_cast<const char*>(&f), sizeof f);
                } else {
                    out.append(reinterpret_cast<const char*>(&v), sizeof v);
                }
                any = true;
            };
            if (options_.sequence) put(static_cast<double>(position + i), false);
            if (options_.time)
                put(time.empty() ? t0_ + static_cast<double>(position + i) / rate_ : time[i],
                    false);
            for (const auto& [port, channel] : columns_)
                put(ctx.in(port, channel)[i], options_.missing_as_empty);
            if (options_.format == Format::csv) out += '\n';
        }
    }

private:
    Options options_;
    double rate_ = 1.0, t0_ = 0.0;
    std::vector<std::string> names_;
    std::vector<std::pair<std::size_t, std::size_t>> columns_; // port, channel
};

} // namespace sensorflow
