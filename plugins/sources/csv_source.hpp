// `csv_source`: columns of a delimited text file as streams, read in bounded memory.
// With a time column the streams are irregular and carry each row's timestamp; without one
// they are uniform at sample_rate_hz.
#pragma once

#include "csv_reader.hpp"

#include <sensorflow/sdk.hpp>

#include <memory>

namespace sensorflow::sources {

class CsvSource final : public Block {
public:
    static BlockSpec spec();
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;

private:
    void open();

    std::filesystem::path path_;
    CsvFormat format_;
    std::vector<std::string> columns_;
    bool has_time_ = false;
    double time_scale_ = 1.0;
    bool drop_bad_time_ = false;
    std::unique_ptr<CsvReader> reader_;
    std::vector<double*> targets_;
    std::vector<double> time_scratch_;
    std::vector<std::uint64_t> lines_; // file line of each row read, for time errors
    double last_time_ = -std::numeric_limits<double>::infinity();
    std::uint64_t dropped_ = 0;
};

} // namespace sensorflow::sources
