#include "mat_source.hpp"

#include <sensorflow/channel_name.hpp>
#include <sensorflow/nominal_rate.hpp>

#include <matio.h>

#include <algorithm>

namespace sensorflow::matlab {

struct MatSource::File {
    mat_t* mat = nullptr;
    matvar_t* var = nullptr;
    ~File() {
        if (var) Mat_VarFree(var);
        if (mat) Mat_Close(mat);
    }
};

MatSource::MatSource() = default;
MatSource::~MatSource() = default;

BlockSpec MatSource::spec() {
    return BlockSpec("mat_source",
                     "Reads a matrix variable of a MATLAB file (v4, v5/v7, v7.3) as streams.\n\n"
                     "streams = { gyro = [2, 3, 4] } makes a 3-channel port of columns 2-4 "
                     "(MATLAB's 1-based numbering); time_column = 1 takes each sample's time "
                     "(s) from column 1. With samples_along = \"columns\" every column is a "
                     "sample and the numbers name rows. Numeric classes convert to double.")
        .output_groups_named_by("streams")
        .variable_production()
        .param(ParamSpec::input_file("path", "the .mat file").require())
        .param(ParamSpec::string("variable", "the variable's name, e.g. gyroBuffer").require())
        .param(ParamSpec::table("streams",
                                "port = [column, ...] (or one column): the channels of each "
                                "output, numbered from 1")
                   .require())
        .param(ParamSpec::integer("time_column",
                                  "the column holding each sample's time in seconds; makes "
                                  "the streams irregular")
                   .at_least(1))
        .param(ParamSpec::string("samples_along",
                                 "rows: one row per sample (MATLAB's usual N x channels); "
                                 "columns: one column per sample; auto: the longer side")
                   .default_to("auto")
                   .one_of({"auto", "rows", "columns"}))
        .param(ParamSpec::real("sample_rate_hz",
                               "sample rate (nominal with a time column, which then gives it "
                               "by default)")
                   .in_unit("Hz")
                   .above(0))
        .param(ParamSpec::table("units", "port = unit"))
        .param(ParamSpec::table("channel_names", "port = [names]; default x, y, z"));
}

namespace {
std::string variables_in(mat_t* mat) {
    Mat_Rewind(mat);
    std::string list;
    while (matvar_t* v = Mat_VarReadNextInfo(mat)) {
        if (v->name) list += (list.empty() ? "" : ", ") + std::string(v->name);
        Mat_VarFree(v);
    }
    return list.empty() ? "the file holds no variable" : "it holds " + list;
}

bool numeric(matio_classes c) {
    switch (c) {
    case MAT_C_DOUBLE:
    case MAT_C_SINGLE:
    case MAT_C_INT8:
    case MAT_C_UINT8:
    case MAT_C_INT16:
    case MAT_C_UINT16:
    case MAT_C_INT32:
    case MAT_C_UINT32:
    case MAT_C_INT64:
    case MAT_C_UINT64:
        return true;
    default:
        return false;
    }
}
} // namespace

void MatSource::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    path_ = p.string("path");
    std::error_code ec;
    if (!std::filesystem::exists(path_, ec))
        throw ConfigError(path_.string() + " not found", p.where("path"));
    file_ = std::make_unique<File>();
    file_->mat = Mat_Open(path_.c_str(), MAT_ACC_RDONLY);
    if (!file_->mat)
        throw ConfigError(path_.string() + " is not a MATLAB file matio can read", p.where("path"));
    const std::string name = p.string("variable");
    file_->var = Mat_VarReadInfo(file_->mat, name.c_str());
    if (!file_->var)
        throw ConfigError(path_.string() + " has no variable '" + name + "'", p.where("variable"),
                          variables_in(file_->mat));
    matvar_t* var = file_->var;
    if (!numeric(var->class_type) || var->isComplex || var->rank != 2)
        throw ConfigError("'" + name + "' is not a real numeric matrix", p.where("variable"));
    const std::size_t rows = var->dims[0], columns = var->dims[1];
    const std::string along = p.string("samples_along");
    samples_in_rows_ = along == "rows" || (along == "auto" && rows >= columns);
    length_ = samples_in_rows_ ? rows : columns;
    const std::size_t lines = samples_in_rows_ ? columns : rows;
    const char* line_word = samples_in_rows_ ? "column" : "row";
    auto line_index = [&](const Value& v) {
        if (!v.is_integer() || v.as_integer() < 1 ||
            static_cast<std::size_t>(v.as_integer()) > lines)
            throw ConfigError(std::string(line_word) + " " + v.to_toml() + " does not exist: '" +
                                  name + "' is " + std::to_string(rows) + " x " +
                                  std::to_string(columns) + " (" + std::to_string(lines) + " " +
                                  line_word + "s, from 1)",
                              v.where());
        return static_cast<std::size_t>(v.as_integer() - 1);
    };
    if (p.has("time_column")) time_line_ = line_index(p.value("time_column"));
    std::size_t port = 0;
    for (const auto& [key, value] : p.value("streams").as_table()) {
        std::vector<std::size_t> picked;
        if (value.is_array())
            for (const Value& v : value.as_array()) picked.push_back(line_index(v));
        else
            picked.push_back(line_index(value));
        if (picked.empty())
            throw ConfigError("streams." + key + " lists no " + line_word, value.where());
        ctx.set_output_channels(port, picked.size());
        std::vector<std::string> names;
        if (p.has("channel_names"))
            if (const Value* n = p.value("channel_names").find(key); n && n->is_array())
                for (const Value& item : n->as_array())
                    if (item.is_string()) names.push_back(item.as_string());
        std::string unit;
        if (p.has("units"))
            if (const Value* u = p.value("units").find(key); u && u->is_string())
                unit = u->as_string();
        for (std::size_t c = 0; c < picked.size(); ++c) {
            StreamInfo& s = ctx.output(port, c);
            s.name = key;
            s.unit = unit;
            s.length = length_;
            if (picked.size() > 1) {
                s.channel = c < names.size() ? names[c] : default_channel_name(c, picked.size());
            }
        }
        channels_.push_back(std::move(picked));
        ++port;
    }
    // Read everything in double: matio converts the file's type to the class asked for.
    var->class_type = MAT_C_DOUBLE;
    // (v7.3 compression is HDF5's, which reads slabs as they are; only v7's zlib is whole)
    if (Mat_GetVersion(file_->mat) != MAT_FT_MAT73 && var->compression != MAT_COMPRESSION_NONE &&
        !ctx.dry_run()) {
        whole_.resize(rows * columns);
        int start[2] = {0, 0}, stride[2] = {1, 1};
        int edge[2] = {static_cast<int>(rows), static_cast<int>(columns)};
        if (Mat_VarReadData(file_->mat, var, whole_.data(), start, stride, edge) != 0)
            throw ConfigError("cannot read '" + name + "' from " + path_.string(),
                              p.where("variable"));
    }
    std::optional<double> rate;
    if (p.has("sample_rate_hz")) rate = p.real("sample_rate_hz");
    double start_time = 0.0;
    if (time_line_ && length_ > 0) {
        std::vector<double> first(std::min<std::size_t>(length_, 1000));
        read_line(*time_line_, 0, first.size(), first.data());
        start_time = first[0];
        if (!rate) rate = nominal_rate(first);
    }
    if (!rate)
        throw ConfigError("no sample rate for '" + name + "'", p.block_location(),
                          "give sample_rate_hz, or time_column");
    for (std::size_t k = 0; k < channels_.size(); ++k)
        for (std::size_t c = 0; c < channels_[k].size(); ++c) {
            StreamInfo& s = ctx.output(k, c);
            s.sample_rate_hz = *rate;
            s.timing = time_line_ ? Timing::irregular : Timing::uniform;
            s.start_time_s = start_time;
        }
}

// Samples [first, first + count) of one column (samples in rows) or row.
void MatSource::read_line(std::size_t line, std::size_t first, std::size_t count, double* out) {
    const matvar_t* var = file_->var;
    const std::size_t rows = var->dims[0];
    if (!whole_.empty()) {
        for (std::size_t i = 0; i < count; ++i)
            out[i] = samples_in_rows_ ? whole_[line * rows + first + i]
                                      : whole_[(first + i) * rows + line];
        return;
    }
    // Linear reads over the column-major data (matio's 2-D slab read of a whole column of a v5
    // variable returns its first column instead).
    const int start =
        static_cast<int>(samples_in_rows_ ? line * rows + first : first * rows + line);
    const int stride = samples_in_rows_ ? 1 : static_cast<int>(rows);
    if (Mat_VarReadDataLinear(file_->mat, file_->var, out, start, stride,
                              static_cast<int>(count)) != 0)
        throw DataError(path_.string() + ": cannot read samples " + std::to_string(first) + "-" +
                        std::to_string(first + count) + " of '" + var->name + "'");
}

void MatSource::process(ProcessContext& ctx) {
    const std::size_t n = std::min(ctx.out(0).size(), length_ - position_);
    for (std::size_t k = 0; k < channels_.size(); ++k) {
        for (std::size_t c = 0; c < channels_[k].size(); ++c)
            read_line(channels_[k][c], position_, n, ctx.out(k, c).data());
        if (time_line_) read_line(*time_line_, position_, n, ctx.out_time(k).data());
    }
    position_ += n;
    ctx.produce_all(n);
    if (position_ == length_) ctx.finish_stream();
}

} // namespace sensorflow::matlab
