#include "runtime/missing_data.hpp"

#include "runtime/channel_suffix.hpp"

#include <algorithm>
#include <cstdio>

namespace sensorflow::runtime {

namespace {

constexpr const char* parameter_name = "on_missing";

std::string samples_text(std::uint64_t n) {
    return std::to_string(n) + (n == 1 ? " sample" : " samples");
}

std::string point_text(const StreamPoint& p) {
    return "sample " + std::to_string(p.index) + " (t = " + time_text(p.time_s) + " s)";
}

} // namespace

std::string time_text(double t) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g", t);
    return buf;
}

void add_missing_data_parameter(BlockSpec& spec) {
    if (spec.kind() == BlockKind::source || spec.find_param(parameter_name)) return;
    const std::string declared = missing_policy_name(spec.missing.policy);
    std::vector<std::string> choices{declared};
    for (const char* runtime_policy : {"hold", "fail"})
        if (declared != runtime_policy) choices.emplace_back(runtime_policy);
    spec.params.push_back(
        ParamSpec::string(parameter_name,
                          "what to do with missing (NaN) input samples: the block's own policy (" +
                              declared +
                              "), \"hold\" (the runtime replaces each by the last valid sample "
                              "before the block sees it) or \"fail\" (the first one stops the "
                              "run, with its place)")
            .default_to(declared)
            .one_of(std::move(choices)));
}

MissingPolicy chosen_missing_policy(const BlockSpec& spec, const Parameters& params) {
    if (!params.has(parameter_name)) return spec.missing.policy;
    return parse_missing_policy(params.string(parameter_name)).value_or(spec.missing.policy);
}

std::string missing_policy_text(const BlockSpec& spec, MissingPolicy chosen) {
    if (chosen == spec.missing.policy)
        return spec.missing.doc.empty()
                   ? std::string("the block does not declare what it does with missing samples")
                   : spec.missing.doc;
    if (chosen == MissingPolicy::hold)
        return "each missing input sample was replaced by the last valid one before it (the "
               "block's own policy, " +
               std::string(missing_policy_name(spec.missing.policy)) +
               ", applies to missing samples before the first valid one)";
    if (chosen == MissingPolicy::fail) return "a missing input sample stops the run";
    return missing_policy_name(chosen);
}

GapTracker::GapTracker(const StreamInfo& info)
    : start_time_s_(info.start_time_s)
    , rate_hz_(info.sample_rate_hz > 0 ? info.sample_rate_hz : 1.0)
    , timed_(!info.is_uniform()) {}

double GapTracker::time_of(std::span<const double> time, std::size_t i, std::uint64_t index) const {
    return time.empty() ? start_time_s_ + static_cast<double>(index) / rate_hz_ : time[i];
}

void GapTracker::scan(std::span<const double> data, std::span<const double> time,
                      std::uint64_t first) {
    // The common case, no missing sample, costs one vectorized pass.
    if (run_ > 0 || any_missing(data)) scan_values(data, time, first);
    if (timed_ && !time.empty()) scan_times(time, first);
}

void GapTracker::scan_valid(std::span<const double> time, std::uint64_t first) {
    finish(); // a valid sample closes an open gap
    if (timed_ && !time.empty()) scan_times(time, first);
}

void GapTracker::scan_values(std::span<const double> data, std::span<const double> time,
                             std::uint64_t first) {
    for (std::size_t i = 0; i < data.size(); ++i) {
        if (is_missing(data[i])) {
            if (run_ == 0) {
                run_start_ = {first + i, time_of(time, i, first + i)};
                if (missing_ == 0) first_ = run_start_;
            }
            ++run_;
            ++missing_;
        } else if (run_ > 0) {
            finish();
        }
    }
}

void GapTracker::scan_times(std::span<const double> time, std::uint64_t first) {
    const double limit = 2.0 / rate_hz_;
    // The common case, no long step, costs one vectorized pass.
    std::size_t long_steps = have_last_time_ && !time.empty() && time[0] - last_time_ > limit;
    for (std::size_t i = 1; i < time.size(); ++i) long_steps += time[i] - time[i - 1] > limit;
    if (long_steps == 0) {
        if (!time.empty()) {
            last_time_ = time.back();
            have_last_time_ = true;
        }
        return;
    }
    for (std::size_t i = 0; i < time.size(); ++i) {
        if (have_last_time_) {
            const double step = time[i] - last_time_;
            if (step > limit) {
                ++time_gaps_;
                if (step > longest_time_gap_) {
                    longest_time_gap_ = step;
                    longest_time_gap_start_ = {first + i - 1, last_time_};
                }
            }
        }
        last_time_ = time[i];
        have_last_time_ = true;
    }
}

void GapTracker::finish() {
    if (run_ == 0) return;
    if (listed_.size() < listed_gaps) listed_.push_back({run_start_, run_});
    ++gaps_;
    if (run_ > longest_) {
        longest_ = run_;
        longest_start_ = run_start_;
    }
    run_ = 0;
}

std::vector<Figure> MissingDataReport::figures() const {
    const std::string prefix = port + ".";
    std::vector<Figure> f{{prefix + "missing_samples", static_cast<double>(missing), ""},
                          {prefix + "missing_gaps", static_cast<double>(gaps), ""},
                          {prefix + "longest_gap_samples", static_cast<double>(longest), ""}};
    if (time_gaps > 0) {
        f.push_back({prefix + "time_gaps", static_cast<double>(time_gaps), ""});
        f.push_back({prefix + "longest_time_gap_s", longest_time_gap_s, "s"});
    }
    return f;
}

std::vector<std::string> MissingDataReport::lines() const {
    std::string head = block + " (" + type + ") input '" + port + "' from " + stream + ": ";
    std::vector<std::string> out;
    if (missing > 0) {
        std::string line = head + samples_text(missing) + " missing in " + std::to_string(gaps) +
                           (gaps == 1 ? " gap" : " gaps") + "; first at " + point_text(first);
        if (gaps > 1)
            line += ", longest " + samples_text(longest) + " at " + point_text(longest_at);
        out.push_back(line);
        if (gaps > 1) { // each gap, the first few
            std::string each = "    gaps at";
            for (std::size_t k = 0; k < listed.size(); ++k)
                each += std::string(k ? "," : "") + " sample " +
                        std::to_string(listed[k].start.index) +
                        " (t = " + time_text(listed[k].start.time_s) + " s, " +
                        std::to_string(listed[k].samples) + ")";
            if (gaps > listed.size())
                each += " and " + std::to_string(gaps - listed.size()) + " more";
            out.push_back(each);
        }
    }
    if (time_gaps > 0)
        out.push_back(
            head + std::to_string(time_gaps) + (time_gaps == 1 ? " time gap" : " time gaps") +
            " (timestamp steps over twice the nominal period), longest " +
            time_text(longest_time_gap_s) + " s after " + point_text(longest_time_gap_at));
    out.push_back("    " + policy + ": " + policy_text);
    return out;
}

namespace {

bool same_point(const StreamPoint& a, const StreamPoint& b) {
    return a.index == b.index && a.time_s == b.time_s;
}

// The same missing samples and policy, in inputs whose names differ at most by their channel.
// A stream's time gaps come with its first channel's report only (the executor tells them once),
// so a later channel without them still belongs with it.
bool same_but_channel(const MissingDataReport& a, const MissingDataReport& b) {
    const bool gaps_alike =
        std::equal(a.listed.begin(), a.listed.end(), b.listed.begin(), b.listed.end(),
                   [](const Gap& x, const Gap& y) {
                       return same_point(x.start, y.start) && x.samples == y.samples;
                   });
    const bool times_alike =
        b.time_gaps == 0 ||
        (a.time_gaps == b.time_gaps && a.longest_time_gap_s == b.longest_time_gap_s &&
         same_point(a.longest_time_gap_at, b.longest_time_gap_at));
    return split_channel(a.block).first == split_channel(b.block).first &&
           split_channel(a.port).first == split_channel(b.port).first &&
           split_channel(a.stream).first == split_channel(b.stream).first && a.type == b.type &&
           a.policy == b.policy && a.missing == b.missing && a.gaps == b.gaps &&
           a.longest == b.longest && same_point(a.first, b.first) &&
           same_point(a.longest_at, b.longest_at) && times_alike && gaps_alike;
}

// "name[x]" with the group's channels: "name[x,y,z]".
std::string with_channels(const std::string& name, const std::string& channels) {
    const auto [base, channel] = split_channel(name);
    return channel.empty() ? name : base + "[" + channels + "]";
}

} // namespace

std::vector<std::string> missing_data_text(const std::vector<MissingDataReport>& reports) {
    std::vector<std::string> body;
    std::size_t inputs = 0;
    for (std::size_t first = 0; first < reports.size();) {
        std::size_t end = first + 1;
        std::string channels = split_channel(reports[first].port).second;
        if (channels.empty()) channels = split_channel(reports[first].block).second;
        while (end < reports.size() && !channels.empty() &&
               same_but_channel(reports[first], reports[end])) {
            const std::string& c = split_channel(reports[end].port).second;
            channels += "," + (c.empty() ? split_channel(reports[end].block).second : c);
            ++end;
        }
        MissingDataReport merged = reports[first];
        if (end > first + 1) {
            merged.block = with_channels(merged.block, channels);
            merged.port = with_channels(merged.port, channels);
            merged.stream = with_channels(merged.stream, channels);
        }
        for (std::string& line : merged.lines()) body.push_back("  " + std::move(line));
        ++inputs;
        first = end;
    }
    std::vector<std::string> text;
    if (inputs == 0) return text;
    text.push_back("missing data met by " + std::to_string(inputs) + " block input(s):");
    text.insert(text.end(), body.begin(), body.end());
    return text;
}

} // namespace sensorflow::runtime
