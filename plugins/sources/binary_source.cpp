#include "binary_source.hpp"

#include <bit>
#include <cerrno>
#include <cstring>

namespace sensorflow::sources {

BlockSpec BinarySource::spec() {
    return BlockSpec("binary_source",
                     "Reads raw little-endian float32 or float64 samples, channels interleaved.")
        .outputs_named_by("channels", "one interleaved channel")
        .param(ParamSpec::input_file("path", "the binary file").require())
        .param(ParamSpec::strings("channels", "names of the interleaved channels, in file order")
                   .require())
        .param(ParamSpec::string("format", "sample type")
                   .default_to("float64")
                   .one_of({"float32", "float64"}))
        .param(ParamSpec::real("sample_rate_hz", "sample rate").in_unit("Hz").above(0).require())
        .param(ParamSpec::strings("units", "unit of each channel"));
}

BinarySource::~BinarySource() {
    if (file_) std::fclose(file_);
}

void BinarySource::start(StartContext& ctx) {
    const Parameters& p = ctx.params();
    path_ = p.string("path");
    const auto names = p.strings("channels");
    if (names.empty()) p.fail("channels", "name at least one channel");
    channels_ = names.size();
    value_size_ = p.string("format") == "float32" ? 4 : 8;
    std::vector<std::string> units;
    if (p.has("units")) {
        units = p.strings("units");
        if (units.size() != channels_) p.fail("units", "needs one unit per channel");
    }
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(path_, ec);
    if (ec) throw ConfigError("cannot read the size of '" + path_.string() + "'", p.where("path"));
    const std::size_t frame = channels_ * value_size_;
    if (bytes % frame != 0)
        throw ConfigError("'" + path_.string() + "' is " + std::to_string(bytes) +
                              " bytes, not a whole number of " + std::to_string(channels_) +
                              "-channel " + p.string("format") +
                              " frames (truncated file, or wrong format/channels?)",
                          p.where("path"));
    frames_ = bytes / frame;
    for (std::size_t c = 0; c < channels_; ++c) {
        StreamInfo& s = ctx.output(c);
        s.sample_rate_hz = p.real("sample_rate_hz");
        s.name = names[c];
        s.unit = units.empty() ? std::string() : units[c];
        s.length = frames_;
    }
    if (ctx.dry_run()) return;
    file_ = std::fopen(path_.c_str(), "rb");
    if (!file_)
        throw ConfigError("cannot open '" + path_.string() + "': " + std::strerror(errno),
                          p.where("path"));
    raw_.resize(ctx.chunk_size() * frame);
}

void BinarySource::process(ProcessContext& ctx) {
    const std::size_t want = static_cast<std::size_t>(
        std::min<std::uint64_t>(ctx.out(0).size(), frames_ - frames_read_));
    const std::size_t frame = channels_ * value_size_;
    if (raw_.size() < want * frame) raw_.resize(want * frame);
    const std::size_t got = std::fread(raw_.data(), frame, want, file_);
    if (got < want)
        throw DataError(path_.string() + ": file ended at frame " +
                        std::to_string(frames_read_ + got) + " of " + std::to_string(frames_) +
                        " (truncated while reading?)");
    for (std::size_t c = 0; c < channels_; ++c) {
        double* out = ctx.out(c).data();
        const unsigned char* src = raw_.data() + c * value_size_;
        for (std::size_t i = 0; i < got; ++i, src += frame) {
            if (value_size_ == 8) {
                std::uint64_t bits;
                std::memcpy(&bits, src, 8);
                if constexpr (std::endian::native == std::endian::big)
                    bits = __builtin_bswap64(bits);
                out[i] = std::bit_cast<double>(bits);
            } else {
                std::uint32_t bits;
                std::memcpy(&bits, src, 4);
                if constexpr (std::endian::native == std::endian::big)
                    bits = __builtin_bswap32(bits);
                out[i] = static_cast<double>(std::bit_cast<float>(bits));
            }
        }
    }
    frames_read_ += got;
    ctx.produce_all(got);
    if (frames_read_ == frames_) ctx.finish_stream();
}

} // namespace sensorflow::sources
