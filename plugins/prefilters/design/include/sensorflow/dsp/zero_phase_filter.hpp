// Zero-phase forward-backward filtering of a whole recording (scipy.signal.sosfiltfilt).
#pragma once

#include "sensorflow/dsp/sos.hpp"
#include "sensorflow/dsp/sos_filter.hpp"

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace sensorflow::dsp {

/// scipy's default padding: 3 * (2 * sections + 1 - min(#(b2 == 0), #(a2 == 0))).
std::size_t default_filtfilt_padlen(const Sos& sos);

/// In-memory sosfiltfilt(sos, x, padtype='odd', padlen=padlen) for small vectors. `padlen`
/// defaults to default_filtfilt_padlen(sos); x must be longer than padlen (FilterDesignError
/// naming "padlen" otherwise).
std::vector<double> filtfilt(const Sos& sos, std::span<const double> x,
                             std::optional<std::size_t> padlen = std::nullopt);

struct ZeroPhaseOptions {
    std::optional<std::size_t> padlen; ///< samples of odd extension at each end; default as scipy
    std::size_t block_samples = 65536; ///< size of the I/O and filtering blocks (>= 1)
};

class SpillFile;

/// The same result as filtfilt() in bounded memory, for recordings of any length.
///
/// Use: push() the recording chunk by chunk, finish() once, then drain() until it returns 0; the
/// output comes in forward order. push() runs the forward pass at once (after the first padlen + 1
/// samples, needed for the odd extension at the start) and spills its output to an anonymous
/// temporary file created in `spill_folder` (unlinked at once, so nothing is left behind even if
/// the process dies). finish() filters the odd extension at the end, then runs the backward pass
/// over the file from its end, block by block, overwriting each block in place with the final
/// result; drain() reads the file forward.
///
/// Memory bound: block_samples + 2 * (padlen + 1) doubles, whatever the recording length;
/// disk: 8 bytes per sample. I/O errors throw std::system_error naming the folder.
///
/// Missing (NaN) samples: both passes restart from their steady state at the first valid sample
/// after a gap (sensorflow/missing.hpp), so the output is missing exactly where the input is and
/// each stretch between gaps is filtered forward and backward on its own, its inner ends started
/// from the steady state instead of scipy's odd extension. Without missing samples the output is
/// sosfiltfilt's.
class ZeroPhaseFilter {
public:
    ZeroPhaseFilter(Sos sos, const std::filesystem::path& spill_folder,
                    ZeroPhaseOptions options = {});
    ~ZeroPhaseFilter();
    ZeroPhaseFilter(ZeroPhaseFilter&&) noexcept;
    ZeroPhaseFilter& operator=(ZeroPhaseFilter&&) noexcept;

    std::size_t padlen() const { return padlen_; }
    std::size_t samples_pushed() const { return pushed_; }
    /// Output samples still to be drained (0 before finish()).
    std::size_t samples_remaining() const { return finished_ ? pushed_ - drained_ : 0; }

    /// Accepts the next chunk. Throws std::logic_error after finish().
    void push(std::span<const double> in);
    /// Ends the input and runs the backward pass. Throws FilterDesignError ("padlen") if fewer
    /// than padlen + 1 samples were pushed, as scipy does.
    void finish();
    /// Writes up to out.size() output samples in forward order; returns how many (0 at the end).
    std::size_t drain(std::span<double> out);

private:
    void start_forward_pass();
    void forward(std::span<const double> in);
    void backward_pass(bool after_missing);
    /// Runs the filter over `in` into `out`, restarting it at every restart point.
    void filter_restarting(std::span<const double> in, std::span<double> out, bool& after_missing);

    SosFilter filter_;
    std::size_t padlen_;
    std::size_t block_samples_;
    std::unique_ptr<SpillFile> spill_;
    std::vector<double> head_;  ///< first padlen + 1 inputs, kept until the forward pass starts
    std::vector<double> tail_;  ///< ring of the last padlen + 1 inputs, for the end extension
    std::size_t tail_next_ = 0; ///< ring slot the next input goes to
    std::vector<double> block_; ///< scratch for filtering and file I/O
    double last_forward_output_ = 0; ///< forward output of the last input sample
    std::size_t spilled_ = 0;        ///< forward outputs written to the file so far
    std::size_t pushed_ = 0;
    std::size_t drained_ = 0;
    bool forward_after_missing_ = false; ///< the forward state may hold a missing sample
    bool forward_started_ = false;
    bool finished_ = false;
};

} // namespace sensorflow::dsp
