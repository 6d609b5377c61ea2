// `csv_sink`: writes aligned streams as CSV columns, named after its input ports (and channels).
// The file appears only when the run completes (written to a temporary, renamed at the end).
#pragma once

#include <sensorflow/sdk.hpp>

namespace sensorflow::sinks {

class CsvSink final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec("csv_sink",
                         "Writes its inputs as columns of a CSV file, header from the port names.")
            .on_missing(MissingPolicy::skip,
                        "a missing sample is written as it is, by default as nan (reads back "
                        "as NaN in numpy, pandas and csv_source), or as an empty cell with "
                        "missing_as = \"empty\"")
            .inputs_named_by("columns", "a column of the file (one per channel, NAME_CHANNEL, "
                                        "for a multichannel stream)")
            .named_ports_channels(any_channels)
            .param(ParamSpec::output_file("path", "the CSV file to write").require())
            .param(
                ParamSpec::strings("columns", "column (and input port) names, in order").require())
            .param(ParamSpec::boolean("time", "write a first column time_s").default_to(true))
            .param(ParamSpec::string("missing_as", "how a missing (NaN) sample is written")
                       .default_to("nan")
                       .one_of({"nan", "empty"}));
    }
    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        file_.reset(p.string("path"));
        OutputFile::check_writable(file_.target(), p.where("path"));
        with_time_ = p.boolean("time");
        rate_ = ctx.input(0).sample_rate_hz;
        t0_ = ctx.input(0).start_time_s;
        std::string header = with_time_ ? "time_s" : "";
        const std::vector<std::string> names = p.strings("columns");
        for (std::size_t port = 0; port < names.size(); ++port)
            for (std::size_t c = 0; c < ctx.input_channels(port); ++c) {
                const std::string& channel = ctx.input(port, c).channel;
                header += (header.empty() ? "" : ",") + names[port];
                if (ctx.input_channels(port) > 1)
                    header += "_" + (channel.empty() ? std::to_string(c) : channel);
                columns_.push_back({port, c});
            }
        header_ = header + "\n";
        inputs_.resize(columns_.size());
        empty_missing_ = p.string("missing_as") == "empty";
    }
    void process(ProcessContext& ctx) override {
        if (!header_.empty()) {
            file_.write(header_);
            header_.clear();
        }
        const std::size_t n = ctx.in(0).size(), columns = columns_.size();
        const auto time = ctx.in_time(0);
        for (std::size_t c = 0; c < columns; ++c)
            inputs_[c] = ctx.in(columns_[c].first, columns_[c].second);
        for (std::size_t i = 0; i < n; ++i) {
            if (with_time_) {
                file_.write_number(time.empty()
                                       ? t0_ + static_cast<double>(ctx.in_position(0) + i) / rate_
                                       : time[i]);
                if (columns) file_.write(",");
            }
            for (std::size_t c = 0; c < columns; ++c) {
                if (c) file_.write(",");
                const double v = inputs_[c][i];
                if (!(empty_missing_ && is_missing(v))) file_.write_number(v);
            }
            file_.write("\n");
        }
    }
    void finish(FinishContext& ctx) override {
        if (!header_.empty()) file_.write(header_);
        ctx.publish(file_);
        ctx.print("wrote " + file_.target().string());
    }

private:
    OutputFile file_;
    std::string header_;
    bool with_time_ = true, empty_missing_ = false;
    double rate_ = 1.0, t0_ = 0.0;
    std::vector<std::pair<std::size_t, std::size_t>> columns_; // port, channel
    std::vector<std::span<const double>> inputs_;
};

} // namespace sensorflow::sinks
