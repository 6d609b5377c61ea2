#include "python_block.hpp"

#include "spec_dict.hpp"

#include "runtime/executor.hpp"

#include <pybind11/numpy.h>

namespace py = pybind11;

namespace sensorflow::python {

namespace {

py::object namespace_of(py::dict fields) {
    return py::module_::import("types").attr("SimpleNamespace")(**fields);
}

py::dict stream_fields(const StreamInfo& s) {
    py::dict d;
    d["name"] = s.name;
    d["channel"] = s.channel;
    d["unit"] = s.unit;
    d["sample_rate_hz"] = s.sample_rate_hz;
    d["timed"] = !s.is_uniform();
    d["start_time_s"] = s.start_time_s;
    return d;
}

// A numpy array on the runtime's buffer: its owner is a capsule that frees nothing (valid for
// the call only, as the block's documentation says).
py::array view(const double* data, std::size_t size, bool writable) {
    static int marker = 0;
    const py::capsule no_owner(&marker, [](void*) {});
    py::array_t<double> a({size}, {sizeof(double)}, data, no_owner);
    if (!writable)
        py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
}

std::string python_message(const py::error_already_set& e) {
    return std::string(e.what());
}

} // namespace

PythonBlock::PythonBlock(py::object instance)
    : instance_(std::move(instance)) {}

PythonBlock::~PythonBlock() {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
}

void PythonBlock::start(StartContext& ctx) {
    py::gil_scoped_acquire gil;
    inputs_ = ctx.input_count();
    outputs_ = ctx.output_count();
    py::dict params;
    for (const auto& [name, value] : ctx.params().all())
        params[py::str(name)] = value_to_python(value);
    py::list inputs, outputs;
    for (std::size_t p = 0; p < inputs_; ++p)
        inputs.append(ctx.input_connected(p) ? namespace_of(stream_fields(ctx.input(p)))
                                             : py::object(py::none()));
    for (std::size_t p = 0; p < outputs_; ++p)
        outputs.append(namespace_of(stream_fields(ctx.output(p))));
    py::dict fields;
    fields["name"] = ctx.instance_name();
    fields["params"] = params;
    fields["inputs"] = inputs;
    fields["outputs"] = outputs;
    fields["chunk_size"] = ctx.chunk_size();
    const py::object context = namespace_of(fields);
    try {
        if (py::hasattr(instance_, "start")) instance_.attr("start")(context);
        for (std::size_t p = 0; p < outputs_; ++p) {
            const py::object o = outputs[p];
            StreamInfo& s = ctx.output(p);
            s.unit = py::str(o.attr("unit")).cast<std::string>();
            s.name = py::str(o.attr("name")).cast<std::string>();
        }
    } catch (py::error_already_set& e) {
        throw ConfigError(python_message(e), ctx.params().block_location());
    }
}

void PythonBlock::process(ProcessContext& ctx) {
    py::gil_scoped_acquire gil;
    py::list inputs, outputs;
    for (std::size_t p = 0; p < inputs_; ++p) {
        const auto in = ctx.in(p);
        inputs.append(view(in.data(), in.size(), false));
    }
    for (std::size_t p = 0; p < outputs_; ++p) {
        const auto out = ctx.out(p);
        outputs.append(view(out.data(), out.size(), true));
    }
    try {
        instance_.attr("process")(inputs, outputs);
    } catch (py::error_already_set& e) {
        // Ctrl-C while the block's Python code ran: the run stops, as between chunks.
        if (e.matches(PyExc_KeyboardInterrupt)) throw runtime::Interrupted();
        throw ProcessingError("from sample " + std::to_string(inputs_ ? ctx.in_position(0) : 0) +
                              ": " + python_message(e));
    }
}

void PythonBlock::finish(FinishContext& ctx) {
    py::gil_scoped_acquire gil;
    if (!py::hasattr(instance_, "finish")) return;
    try {
        const py::object figures = instance_.attr("finish")();
        if (figures.is_none()) return;
        for (auto [name, value] : py::dict(figures)) {
            if (py::isinstance<py::tuple>(value)) {
                const py::tuple t = py::reinterpret_borrow<py::tuple>(value);
                ctx.report(py::str(name), t[0].cast<double>(), py::str(t[1]));
            } else {
                ctx.report(py::str(name), value.cast<double>());
            }
        }
    } catch (py::error_already_set& e) {
        throw ProcessingError("at the end: " + python_message(e));
    } catch (py::cast_error& e) {
        throw ProcessingError(std::string("finish() must return {name: value or (value, unit)}: ") +
                              e.what());
    }
}

} // namespace sensorflow::python
