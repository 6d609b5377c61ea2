// The three kinds of failure a block reports. The runtime catches them, adds the block's instance
// name, prints them and exits non-zero; nothing a block throws may take the process down.
#pragma once

#include "sensorflow/source_location.hpp"

#include <stdexcept>
#include <string>

// Exceptions cross the plugin boundary: their type information stays visible even in plugins
// built with hidden visibility, so that the runtime catches them by type.
#define SENSORFLOW_SDK_API __attribute__((visibility("default")))

namespace sensorflow {

/// Base of every error the runtime knows how to report.
class SENSORFLOW_SDK_API Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A parameter or stream configuration that cannot work, found before any data flows.
/// `where` points at the offending value in the graph file; `hint` says how to fix it.
class SENSORFLOW_SDK_API ConfigError : public Error {
public:
    explicit ConfigError(const std::string& message, SourceLocation where = {}, std::string hint = {})
        : Error(message), where_(std::move(where)), hint_(std::move(hint)) {}
    const SourceLocation& where() const { return where_; }
    const std::string& hint() const { return hint_; }

private:
    SourceLocation where_;
    std::string hint_;
};

/// Bad data in an input: the message names the file, row and column (or sample index).
class SENSORFLOW_SDK_API DataError : public Error {
public:
    using Error::Error;
};

/// A numerical failure while processing (a covariance that lost definiteness, say); the message
/// names the sample index.
class SENSORFLOW_SDK_API ProcessingError : public Error {
public:
    using Error::Error;
};

} // namespace sensorflow
