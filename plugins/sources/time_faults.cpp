#include "time_faults.hpp"

namespace sensorflow::sources {

TimeFaultFilter::TimeFaultFilter(BadTimePolicy policy, double nominal_period_s, std::string file,
                                 std::string column)
    : policy_(policy)
    , period_(nominal_period_s)
    , file_(std::move(file))
    , column_(std::move(column)) {}

TimeFaultFilter::Verdict TimeFaultFilter::classify(double t) const {
    if (!std::isfinite(t)) return Verdict::invalid;
    if (!std::isfinite(last_)) return Verdict::accept; // the first row
    if (t == last_) return Verdict::duplicate;
    if (t < last_) return Verdict::backward;
    return t - last_ > suspect_steps * period_ ? Verdict::suspect : Verdict::accept;
}

void TimeFaultFilter::record(std::string what) {
    if (counts_.examples.size() < max_examples) counts_.examples.push_back(std::move(what));
}

std::string TimeFaultFilter::at(std::uint64_t line) const {
    return file_ + ":" + std::to_string(line);
}

void TimeFaultFilter::fail(std::uint64_t line, const std::string& what) const {
    throw DataError(at(line) + ": column '" + column_ + "': " + what +
                    "; set bad_time = \"drop\" to drop such rows, or \"split\" to start a new "
                    "segment at a clock reset");
}

std::vector<std::string> TimeFaultFilter::report_lines() const {
    const TimeFaultCounts& c = counts_;
    if (c.total() == 0) return {};
    std::vector<std::string> lines{
        file_ + ": time faults in column '" + column_ + "': " + std::to_string(c.invalid) +
        " invalid, " + std::to_string(c.duplicate) + " duplicate, " + std::to_string(c.wild) +
        " wild, " + std::to_string(c.resets) + " clock resets (new segments), " +
        std::to_string(c.backward_dropped) + " rows dropped for going back in time"};
    for (const std::string& e : c.examples) lines.push_back("  " + e);
    if (c.total() > c.examples.size() && c.examples.size() == max_examples)
        lines.push_back("  (the first " + std::to_string(max_examples) + " are listed)");
    return lines;
}

} // namespace sensorflow::sources
