// `csv_sink`: writes aligned streams as CSV columns, named after its input ports (and channels).
// The file appears only when the run completes (written to a temporary, renamed at the end);
// in a live graph it grows under its name, flushed every call.
#pragma once

#include <sensorflow/sample_rows.hpp>
#include <sensorflow/sdk.hpp>

#include <utility>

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
        // A live graph's data cannot be read again: its file grows under its name as they come.
        if (ctx.live()) file_.make_progressive();
        rows_.start(ctx, p.strings("columns"),
                    {.format = SampleRows::Format::csv,
                     .time = p.boolean("time"),
                     .missing_as_empty = p.string("missing_as") == "empty"});
        header_ = rows_.header();
    }
    void process(ProcessContext& ctx) override {
        text_.clear();
        if (!header_.empty()) text_ = std::exchange(header_, {});
        rows_.append(ctx, 0, ctx.in(0).size(), text_);
        file_.write(text_);
        if (file_.progressive()) file_.flush();
    }
    void finish(FinishContext& ctx) override {
        if (!header_.empty()) file_.write(header_);
        ctx.publish(file_);
        ctx.print("wrote " + file_.target().string());
    }

private:
    OutputFile file_;
    SampleRows rows_;
    std::string header_, text_;
};

} // namespace sensorflow::sinks
