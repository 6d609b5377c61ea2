// The compiled part of the `sensorflow` Python package (sensorflow/_sensorflow): the runtime in
// process. The package's __init__.py gives it its Pythonic face (keyword arguments, Result,
// exceptions); what is here converts between numpy and the runtime, and keeps the interpreter
// responsive (Ctrl-C) while a graph runs with the interpreter's lock released.
#include "array_graph.hpp"
#include "python_block.hpp"
#include "spec_dict.hpp"

#include "runtime/executor.hpp"
#include "runtime/nearest_name.hpp"
#include "runtime/plan_text.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <exception>
#include <sstream>
#include <thread>

namespace py = pybind11;
namespace rt = sensorflow::runtime;

namespace sensorflow::python {

namespace {

// Plugins stay loaded, and Python block classes referenced, until the process exits: the
// registry is never destroyed, so nothing is released after the interpreter is gone.
rt::PluginRegistry* registry = nullptr;
py::object* graph_error_type = nullptr;
py::object* run_error_type = nullptr;

rt::PluginRegistry& loaded_registry() {
    if (!registry) throw std::logic_error("sensorflow._sensorflow._init was not called");
    return *registry;
}

void init(const std::vector<std::filesystem::path>& plugin_dirs, py::object graph_error,
          py::object run_error) {
    if (registry) return;
    registry = new rt::PluginRegistry;
    registry->add_local(
        ArrayInput::spec(), [] { return std::make_unique<ArrayInput>(); },
        "sensorflow (Python module)");
    registry->add_local(
        ArrayOutput::spec(), [] { return std::make_unique<ArrayOutput>(); },
        "sensorflow (Python module)");
    for (const auto& dir : plugin_dirs) registry->load(dir, true);
    for (const auto& dir : rt::plugin_path_from_environment()) registry->load(dir, false);
    graph_error_type = new py::object(std::move(graph_error));
    run_error_type = new py::object(std::move(run_error));
}

[[noreturn]] void raise_graph_error(const rt::GraphError& e) {
    py::list diagnostics;
    for (const rt::Diagnostic& d : e.diagnostics().items())
        diagnostics.append(
            py::make_tuple(d.where.file, d.where.line, d.where.column, d.message, d.hint));
    PyErr_SetObject(graph_error_type->ptr(),
                    py::make_tuple(std::string(e.what()), diagnostics).ptr());
    throw py::error_already_set();
}

[[noreturn]] void raise_run_error(const std::string& message) {
    PyErr_SetObject(run_error_type->ptr(), py::str(message).ptr());
    throw py::error_already_set();
}

py::dict blocks() {
    py::dict d;
    for (const auto& [type, block] : loaded_registry().blocks())
        d[py::str(type)] = block.spec.doc.substr(0, block.spec.doc.find('\n'));
    return d;
}

py::dict describe(const std::string& type) {
    const rt::RegisteredBlock* b = loaded_registry().find(type);
    if (!b)
        throw py::key_error("unknown block type '" + type + "'" +
                            in_parentheses(rt::suggestion(type, loaded_registry().block_types())));
    return spec_to_dict(*b);
}

py::dict plugins() {
    py::list loaded, failed, conflicts;
    for (const rt::LoadedPlugin& p : loaded_registry().loaded()) {
        py::dict d;
        d["file"] = p.file.string();
        d["name"] = p.name;
        d["sdk_version"] = p.sdk_version;
        d["blocks"] = p.block_types;
        loaded.append(d);
    }
    for (const rt::FailedPlugin& f : loaded_registry().failed()) {
        py::dict d;
        d["file"] = f.file.string();
        d["reason"] = f.reason;
        failed.append(d);
    }
    for (const rt::TypeConflict& c : loaded_registry().conflicts()) {
        py::dict d;
        d["type"] = c.type;
        d["first"] = c.first.string();
        d["second"] = c.second.string();
        conflicts.append(d);
    }
    py::dict d;
    d["loaded"] = loaded;
    d["failed"] = failed;
    d["conflicts"] = conflicts;
    return d;
}

void register_block(py::object cls, const py::dict& spec_fields, bool replace) {
    BlockSpec spec = spec_from_dict(spec_fields);
    if (!py::hasattr(cls, "process"))
        throw py::value_error("a block class needs process(self, inputs, outputs)");
    const std::string origin = "python:" + py::str(cls.attr("__module__")).cast<std::string>() +
                               "." + py::str(cls.attr("__qualname__")).cast<std::string>();
    rt::PluginRegistry& r = loaded_registry();
    if (const rt::RegisteredBlock* existing = r.find(spec.type)) {
        if (!existing->make_local || !replace || !existing->file.string().starts_with("python:"))
            throw py::value_error("block type '" + spec.type + "' exists already (" +
                                  existing->file.string() + ")");
        r.remove_local(spec.type);
    }
    // The class object lives as long as the registry (never destroyed, see above).
    auto* held = new py::object(std::move(cls));
    r.add_local(
        std::move(spec),
        [held] {
            py::gil_scoped_acquire gil;
            return std::unique_ptr<Block>(std::make_unique<PythonBlock>((*held)()));
        },
        origin);
}

Column::Type column_type(const py::dtype& dtype) {
    const char kind = dtype.kind();
    const auto size = dtype.itemsize();
    if (kind == 'f' && size == 8) return Column::Type::f64;
    if (kind == 'f' && size == 4) return Column::Type::f32;
    if (kind == 'i' && size == 1) return Column::Type::i8;
    if (kind == 'i' && size == 2) return Column::Type::i16;
    if (kind == 'i' && size == 4) return Column::Type::i32;
    if (kind == 'i' && size == 8) return Column::Type::i64;
    if (kind == 'u' && size == 1) return Column::Type::u8;
    if (kind == 'u' && size == 2) return Column::Type::u16;
    if (kind == 'u' && size == 4) return Column::Type::u32;
    if (kind == 'u' && size == 8) return Column::Type::u64;
    throw py::type_error("arrays of " + py::str(py::object(dtype)).cast<std::string>() +
                         " cannot be a stream: use floats or integers");
}

// The columns of a (N,) or (N, C) array, read in place.
std::vector<Column> columns_of(const py::array& a) {
    const Column::Type type = column_type(a.dtype());
    const auto* base = static_cast<const std::byte*>(a.data());
    if (a.ndim() == 1) return {Column{base, a.strides(0), type}};
    std::vector<Column> columns;
    for (py::ssize_t c = 0; c < a.shape(1); ++c)
        columns.push_back(Column{base + c * a.strides(1), a.strides(0), type});
    return columns;
}

// One input as the package hands it over: {block, ports: [{name, array, channels, unit}],
// time, sample_rate_hz, start_time_s}. With `pushed`, the arrays are absent (the data come later)
// and the ports' channel counts are given as `channels`.
ArrayInputRequest input_request(const py::dict& d, std::shared_ptr<PushedChunks> pushed,
                                std::size_t index) {
    ArrayInputRequest r;
    r.block = d["block"].cast<std::string>();
    FeedLayout& layout = r.layout;
    layout.sample_rate_hz =
        d["sample_rate_hz"].is_none() ? 0.0 : d["sample_rate_hz"].cast<double>();
    layout.start_time_s = d["start_time_s"].cast<double>();
    layout.timed = !d["time"].is_none();
    std::vector<std::vector<Column>> channels;
    std::optional<std::size_t> length;
    for (py::handle item : d["ports"]) {
        const py::dict p = py::reinterpret_borrow<py::dict>(item);
        FeedPort port;
        port.name = p["name"].cast<std::string>();
        port.unit = p["unit"].cast<std::string>();
        port.channels = p["channels"].cast<std::vector<std::string>>();
        if (!pushed) {
            const py::array a = p["array"].cast<py::array>();
            channels.push_back(columns_of(a));
            length = static_cast<std::size_t>(a.shape(0));
        }
        layout.ports.push_back(std::move(port));
    }
    if (pushed) {
        r.feed = std::make_shared<PushedFeed>(std::move(pushed), index, layout);
        return r;
    }
    layout.length = length;
    std::optional<Column> time;
    if (layout.timed) time = columns_of(d["time"].cast<py::array>()).front();
    r.feed = std::make_shared<ArrayFeed>(std::move(channels), time, length.value_or(0));
    return r;
}

py::array to_numpy(std::vector<double>&& v) {
    auto* heap = new std::vector<double>(std::move(v));
    py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<double>*>(p); });
    return py::array_t<double>({heap->size()}, {sizeof(double)}, heap->data(), owner);
}

// One captured stream: a (N,) array, or (N, C) for C channels (a view of channel-major memory).
py::dict output_dict(const std::string& name, Capture& capture) {
    const std::vector<StreamInfo> streams = capture.streams();
    Capture::Taken taken = capture.take();
    py::dict d;
    d["name"] = name;
    // A scalar stream is (N,); a multichannel one (N, C), even with one channel.
    if (taken.channels.size() == 1 && (streams.empty() || streams[0].channel.empty())) {
        d["data"] = to_numpy(std::move(taken.channels[0]));
    } else {
        const std::size_t n = taken.channels.empty() ? 0 : taken.channels[0].size();
        py::array_t<double> planar({taken.channels.size(), n});
        for (std::size_t c = 0; c < taken.channels.size(); ++c)
            std::copy(taken.channels[c].begin(), taken.channels[c].end(),
                      planar.mutable_data(static_cast<py::ssize_t>(c)));
        d["data"] = planar.attr("T");
    }
    d["time"] = taken.time.empty() && (streams.empty() || streams[0].is_uniform())
                    ? py::object(py::none())
                    : py::object(to_numpy(std::move(taken.time)));
    std::vector<std::string> channel_names;
    for (const StreamInfo& s : streams) channel_names.push_back(s.channel);
    d["channels"] = channel_names;
    d["unit"] = streams.empty() ? std::string() : streams[0].unit;
    d["sample_rate_hz"] = streams.empty() ? 0.0 : streams[0].sample_rate_hz;
    d["start_time_s"] = streams.empty() ? 0.0 : streams[0].start_time_s;
    return d;
}

py::dict result_dict(const rt::RunResult& result) {
    py::list reports;
    for (const rt::BlockReport& r : result.reports) {
        py::list figures;
        for (const Figure& f : r.figures) figures.append(py::make_tuple(f.name, f.value, f.unit));
        py::dict d;
        d["block"] = r.block;
        d["type"] = r.type;
        d["figures"] = figures;
        d["lines"] = r.lines;
        reports.append(d);
    }
    py::list missing;
    for (const rt::MissingDataReport& m : result.missing) {
        py::dict d;
        d["block"] = m.block;
        d["port"] = m.port;
        d["stream"] = m.stream;
        d["missing"] = m.missing;
        d["gaps"] = m.gaps;
        d["lines"] = m.lines();
        missing.append(d);
    }
    py::dict d;
    d["reports"] = reports;
    d["missing"] = missing;
    d["notes"] = result.notes;
    d["source_samples"] = result.source_samples;
    return d;
}

// A Ctrl-C that Python's handler turned into an exception (or whatever the user's handler
// raised), held while the run unwinds.
struct PendingSignal {
    std::atomic<bool> stop{false};
    py::object type, value, trace;

    // Called with the lock held.
    void check() {
        if (PyErr_CheckSignals() == 0) return;
        PyObject *t = nullptr, *v = nullptr, *tb = nullptr;
        PyErr_Fetch(&t, &v, &tb);
        type = py::reinterpret_steal<py::object>(t);
        value = py::reinterpret_steal<py::object>(v);
        trace = py::reinterpret_steal<py::object>(tb);
        stop = true;
    }
    [[noreturn]] void raise() {
        if (!type) { // stopped inside a Python block, whose exception was a KeyboardInterrupt
            PyErr_SetNone(PyExc_KeyboardInterrupt);
            throw py::error_already_set();
        }
        PyErr_Restore(type.release().ptr(), value.release().ptr(), trace.release().ptr());
        throw py::error_already_set();
    }
};

struct GraphSource {
    std::filesystem::path file;
    std::optional<std::string> text;
    std::vector<std::filesystem::path> includes;
    std::vector<std::string> overrides;
    std::optional<std::size_t> chunk_size;
    std::filesystem::path out_dir = ".";
    bool strict_missing = false;
    bool outputs_anywhere = false;

    rt::GraphRequest request(bool dry_run) const {
        rt::GraphRequest r;
        r.graph = file;
        r.text = text;
        r.includes = includes;
        r.options.overrides = overrides;
        r.options.chunk_size = chunk_size;
        r.options.output_dir = out_dir;
        r.options.dry_run = dry_run;
        r.options.strict_missing = strict_missing;
        r.options.outputs_anywhere = outputs_anywhere;
        return r;
    }
};

// Plans with the interpreter's lock released: a live source waits in its start() for its first
// sample, and asks (stop_requested) whether Ctrl-C came meanwhile.
ArrayRun prepare(const GraphSource& source, const py::list& inputs,
                 const std::vector<std::string>& outputs, bool dry_run,
                 std::shared_ptr<PushedChunks> pushed = nullptr) {
    std::vector<ArrayInputRequest> requests;
    for (std::size_t k = 0; k < inputs.size(); ++k)
        requests.push_back(input_request(inputs[k].cast<py::dict>(), pushed, k));
    PendingSignal signal;
    rt::GraphRequest request = source.request(dry_run);
    request.options.stop_check = [&signal] {
        py::gil_scoped_acquire gil;
        signal.check();
        return signal.stop.load();
    };
    std::optional<ArrayRun> prepared;
    std::optional<rt::GraphError> graph_error;
    std::exception_ptr failure;
    {
        py::gil_scoped_release unlocked;
        try {
            prepared.emplace(prepare_array_run(std::move(request), loaded_registry(),
                                               std::move(requests), outputs));
        } catch (const rt::GraphError& e) {
            graph_error.emplace(e);
        } catch (...) {
            failure = std::current_exception();
        }
    }
    if (signal.stop) signal.raise();
    if (graph_error) raise_graph_error(*graph_error);
    if (failure) std::rethrow_exception(failure);
    return std::move(*prepared);
}

std::string validate(const GraphSource& source, const py::list& inputs,
                     const std::vector<std::string>& outputs) {
    ArrayRun run = prepare(source, inputs, outputs, true);
    std::ostringstream text;
    rt::print_plan(run.plan, text);
    return text.str();
}

py::dict run(const GraphSource& source, const py::list& inputs,
             const std::vector<std::string>& outputs) {
    ArrayRun prepared = prepare(source, inputs, outputs, false);
    PendingSignal signal;
    rt::ExecutionHooks hooks;
    hooks.stop = &signal.stop;
    hooks.progress = [&](std::uint64_t, std::optional<std::uint64_t>) {
        py::gil_scoped_acquire gil;
        signal.check();
    };
    rt::RunResult result;
    std::string failure;
    bool interrupted = false;
    {
        py::gil_scoped_release unlocked;
        try {
            result = rt::execute(prepared.plan, hooks);
        } catch (const rt::Interrupted&) {
            interrupted = true;
        } catch (const std::exception& e) {
            failure = e.what();
        }
    }
    if (interrupted || signal.stop) signal.raise(); // a live graph stopped: outputs kept
    if (!failure.empty()) raise_run_error(failure);
    py::dict d = result_dict(result);
    py::list captured;
    for (std::size_t k = 0; k < outputs.size(); ++k)
        captured.append(output_dict(outputs[k], *prepared.captures[k]));
    d["outputs"] = captured;
    return d;
}

// A graph run piece by piece: the executor runs on its own thread, its array inputs reading what
// push() queues; pull() returns what the graph computed from everything pushed so far.
class Stream {
public:
    Stream(const GraphSource& source, const py::list& inputs, std::vector<std::string> outputs)
        : chunks_(std::make_shared<PushedChunks>(inputs.size()))
        , outputs_(std::move(outputs))
        , prepared_(prepare(source, inputs, outputs_, false, chunks_)) {
        hooks_.stop = &stop_;
        worker_ = std::thread([this] {
            try {
                result_ = rt::execute(prepared_.plan, hooks_);
            } catch (...) {
                error_ = std::current_exception();
            }
            worker_done_ = true;
            chunks_->mark_ended();
        });
    }
    ~Stream() { stop_running(); }

    // chunks: per input, a list of per-port arrays ((n,) or (n, C)) and a time array or None.
    void push(const py::list& chunks) {
        if (closed_) throw py::value_error("the stream is closed");
        std::vector<PushedChunks::Chunk> all;
        for (std::size_t k = 0; k < chunks.size(); ++k) {
            const py::tuple item = chunks[k].cast<py::tuple>();
            PushedChunks::Chunk chunk;
            for (py::handle port : item[0].cast<py::list>()) {
                const py::array a = port.cast<py::array>();
                chunk.length = static_cast<std::size_t>(a.shape(0));
                for (const Column& column : columns_of(a)) {
                    std::vector<double> values(chunk.length);
                    column.read(0, chunk.length, values.data());
                    chunk.channels.push_back(std::move(values));
                }
            }
            if (!item[1].is_none()) {
                chunk.time.resize(chunk.length);
                columns_of(item[1].cast<py::array>())
                    .front()
                    .read(0, chunk.length, chunk.time.data());
            }
            all.push_back(std::move(chunk));
        }
        chunks_->push(std::move(all));
    }

    py::list pull() {
        wait([this] { return chunks_->wait_idle(100); });
        return take_outputs();
    }

    py::dict close() {
        if (!closed_) {
            closed_ = true;
            chunks_->close();
        }
        wait([this] {
            chunks_->wait_idle(100);
            return worker_done_.load();
        });
        if (worker_.joinable()) worker_.join();
        py::dict d = result_dict(result_);
        d["outputs"] = take_outputs();
        return d;
    }

private:
    // Waits until `ready`, in slices that let Ctrl-C through; a failed run raises here.
    template <class Ready>
    void wait(Ready ready) {
        PendingSignal signal;
        bool done = false;
        while (!done) {
            {
                py::gil_scoped_release unlocked;
                done = ready();
            }
            signal.check();
            if (signal.stop) {
                stop_running();
                signal.raise();
            }
        }
        if (worker_done_.load() && error_) {
            std::exception_ptr error = std::exchange(error_, nullptr);
            stop_running();
            try {
                std::rethrow_exception(error);
            } catch (const rt::Interrupted&) {
                raise_run_error("the run was stopped");
            } catch (const std::exception& e) {
                raise_run_error(e.what());
            }
        }
    }

    py::list take_outputs() {
        py::list captured;
        for (std::size_t k = 0; k < outputs_.size(); ++k)
            captured.append(output_dict(outputs_[k], *prepared_.captures[k]));
        return captured;
    }

    void stop_running() {
        stop_ = true;
        chunks_->abandon();
        if (worker_.joinable()) {
            py::gil_scoped_release unlocked;
            worker_.join();
        }
    }

    std::shared_ptr<PushedChunks> chunks_;
    std::vector<std::string> outputs_;
    ArrayRun prepared_;
    std::atomic<bool> stop_{false}, worker_done_{false};
    bool closed_ = false;
    rt::ExecutionHooks hooks_;
    rt::RunResult result_;
    std::exception_ptr error_;
    std::thread worker_;
};

} // namespace

} // namespace sensorflow::python

PYBIND11_MODULE(_sensorflow, m) {
    using namespace sensorflow::python;
    m.doc() = "The sensorflow runtime in process (use the `sensorflow` package, not this module).";
    m.def("_init", &init);
    m.def("blocks", &blocks);
    m.def("describe", &describe);
    m.def("plugins", &plugins);
    m.def("register_block", &register_block);
    py::class_<GraphSource>(m, "GraphSource")
        .def(py::init<>())
        .def_readwrite("file", &GraphSource::file)
        .def_readwrite("text", &GraphSource::text)
        .def_readwrite("includes", &GraphSource::includes)
        .def_readwrite("overrides", &GraphSource::overrides)
        .def_readwrite("chunk_size", &GraphSource::chunk_size)
        .def_readwrite("out_dir", &GraphSource::out_dir)
        .def_readwrite("strict_missing", &GraphSource::strict_missing)
        .def_readwrite("outputs_anywhere", &GraphSource::outputs_anywhere);
    m.def("validate", &validate);
    m.def("run", &run);
    py::class_<Stream>(m, "Stream")
        .def(py::init<const GraphSource&, const py::list&, std::vector<std::string>>())
        .def("push", &Stream::push)
        .def("pull", &Stream::pull)
        .def("close", &Stream::close);
}
