// A fixed-capacity first-in first-out ring: the metrics sink's memory of the last few seconds of
// errors, whose size is set by a parameter and never by the recording's length.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace sensorflow::gyro {

template <class T>
class Ring {
public:
    /// Empties the ring and sets how many values it holds (0: it holds none).
    void reset(std::size_t capacity) {
        values_.assign(capacity, T{});
        clear();
    }
    void clear() {
        head_ = 0;
        size_ = 0;
    }
    std::size_t capacity() const { return values_.size(); }

    /// Adds a value; once the ring is full, returns the oldest, which it drops. With capacity 0
    /// the value itself comes back.
    std::optional<T> push(const T& value) {
        if (values_.empty()) return value;
        std::optional<T> dropped;
        if (size_ == values_.size()) {
            dropped = values_[head_];
            values_[head_] = value;
            head_ = (head_ + 1) % values_.size();
        } else {
            values_[(head_ + size_) % values_.size()] = value;
            ++size_;
        }
        return dropped;
    }

    /// Calls f on each value held, oldest first.
    template <class F>
    void for_each(F&& f) const {
        for (std::size_t i = 0; i < size_; ++i) f(values_[(head_ + i) % values_.size()]);
    }

private:
    std::vector<T> values_;
    std::size_t head_ = 0, size_ = 0;
};

} // namespace sensorflow::gyro
