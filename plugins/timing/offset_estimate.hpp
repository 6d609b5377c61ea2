// `offset_estimate`: the mean of a stream recorded at rest (a gyroscope's offset), written as a
// TOML parameter fragment that another graph includes: `[blocks.<target_block>]` with
// `<target_param> = -(mean)`, so that an `offset` block there removes the offset.
#pragma once

#include "timing_common.hpp"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace sensorflow::timing {

class OffsetEstimate final : public Block {
public:
    static BlockSpec spec() {
        return BlockSpec(
                   "offset_estimate",
                   "Writes -(mean of its input) as a TOML fragment [blocks.<target_block>] "
                   "<target_param> = value, for another graph to include.\n\n"
                   "Feed it a recording at rest: its mean is the sensor's offset, and an "
                   "`offset` block (parameter c) given -(mean) removes it. NaN samples are left "
                   "out. Figures: count, mean and correction (= -mean), in the input's unit. "
                   "The file is written only when the run completes; an input without any "
                   "number is a DataError and writes nothing.")
            .on_missing(MissingPolicy::skip, "missing samples are left out of the mean")
            .input("in", "the stream at rest")
            .param(ParamSpec::output_file("path", "the TOML fragment to write (e.g. "
                                                  "\"static_offset.toml\")")
                       .require())
            .param(ParamSpec::string("target_block", "block instance the fragment configures")
                       .require())
            .param(ParamSpec::string("target_param", "parameter of that block to set")
                       .default_to("c"));
    }

    void start(StartContext& ctx) override {
        const Parameters& p = ctx.params();
        block_ = p.string("target_block");
        param_ = p.string("target_param");
        if (!bare_key(block_))
            p.fail("target_block",
                   "'" + block_ + "' is not a block name (letters, digits, _ and -)");
        if (!bare_key(param_))
            p.fail("target_param",
                   "'" + param_ + "' is not a parameter name (letters, digits, _ and -)");
        unit_ = ctx.input(0).unit;
        stream_ = ctx.input(0).name;
        name_ = ctx.instance_name();
        file_.reset(p.string("path"));
        OutputFile::check_writable(file_.target(), p.where("path"));
    }

    void process(ProcessContext& ctx) override {
        double mean = mean_;
        std::uint64_t n = count_;
        for (double v : ctx.in(0)) {
            if (std::isnan(v)) continue;
            ++n;
            mean += (v - mean) / static_cast<double>(n);
        }
        mean_ = mean;
        count_ = n;
    }

    void finish(FinishContext& ctx) override {
        if (count_ == 0)
            throw DataError("no samples (or only NaN) to estimate the offset of '" + stream_ +
                            "' from; nothing written");
        const double correction = -mean_;
        ctx.report("count", static_cast<double>(count_));
        ctx.report("mean", mean_, unit_);
        ctx.report("correction", correction, unit_);
        const std::string u = unit_.empty() ? std::string() : " " + unit_;
        ctx.print("offset of '" + stream_ + "': mean " + num(mean_, 7) + u + " over " +
                  std::to_string(count_) + " samples; wrote " + block_ + "." + param_ + " = " +
                  num(correction, 7) + " to " + file_.target().filename().string());
        file_.write("# written by sensorflow offset_estimate '" + name_ + "': -(mean of '" +
                    stream_ + "' over " + std::to_string(count_) + " samples)" +
                    (unit_.empty() ? std::string() : ", in " + unit_) + "\n");
        file_.write("[blocks." + block_ + "]\n" + param_ + " = " + detail::format_real(correction) +
                    "\n");
        ctx.publish(file_);
    }

private:
    static bool bare_key(const std::string& s) {
        if (s.empty()) return false;
        for (unsigned char c : s)
            if (!std::isalnum(c) && c != '_' && c != '-') return false;
        return true;
    }

    std::string block_, param_, unit_, stream_, name_;
    OutputFile file_;
    double mean_ = 0.0;
    std::uint64_t count_ = 0;
};

} // namespace sensorflow::timing
