// A block written in Python: a class with a `spec` dict, and start/process/finish methods that
// see numpy views of the runtime's buffers (no copy). For prototyping: every call goes through the
// interpreter and takes its lock, so it is far slower per sample than a C++ block (README,
// "Python").
#pragma once

#include <sensorflow/sdk.hpp>

#include <pybind11/pybind11.h>

namespace sensorflow::python {

class PythonBlock final : public Block {
public:
    explicit PythonBlock(pybind11::object instance);
    ~PythonBlock() override;

    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;

private:
    pybind11::object instance_;
    std::size_t inputs_ = 0, outputs_ = 0;
};

} // namespace sensorflow::python
