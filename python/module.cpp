// lubdyn's Python module: lubdyn-shear's run (examples/shear/driver.hpp) built from the same
// options, stepped with the GIL released, its state as numpy arrays. lubdyn/__init__.py turns
// keyword arguments into the command line's options.
#include "driver.hpp"
#include "options.hpp"
#include "output.hpp"

#include <lubdyn/core/error.hpp>
#include <lubdyn/io/config_file.hpp>
#include <lubdyn/io/gsd_trajectory.hpp>

#include <CLI/Error.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

namespace py = pybind11;

namespace {

using Array = py::array_t<double>;

// An array made for Python, read-only: it is a copy of a state that has moved on.
template <class T>
py::array_t<T> frozen(py::array_t<T> a) {
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

// The run and what Python has read of its state (one copy of each array per state).
class PyShearRun {
public:
    explicit PyShearRun(const std::vector<std::string>& options) {
        std::vector<const char*> argv = {"lubdyn-shear"};
        for (const auto& o : options) argv.push_back(o.c_str());
        shear::Params p;
        std::ostringstream out, err;
        if (const auto code = shear::parse_options(static_cast<int>(argv.size()), argv.data(), p, out, err)) {
            std::string message = err.str().empty() ? out.str() : err.str();
            while (!message.empty() && message.back() == '\n') message.pop_back();
            if (*code == static_cast<int>(CLI::ExitCodes::ExtrasError)) throw py::type_error(message);
            throw py::value_error(message);
        }
        py::gil_scoped_release unlocked;  // a large start takes a while to generate and solve
        run_ = shear::make_run(p);
    }

    // --- stepping --------------------------------------------------------------------------
    bool step() {
        Busy busy(*this);
        py::gil_scoped_release unlocked;
        return run_->step();
    }

    void run(std::optional<double> until, const py::object& callback) {
        const double target = run_->target_strain();
        const double to = until.value_or(target);
        lubdyn::require_parameter(std::isfinite(to), "until", to, "a finite strain");
        const double tolerance = 1e-12 * std::max(1.0, std::abs(target));
        while (!state().done() && to - state().strain() > tolerance) {
            const bool row = step();
            if (row && !callback.is_none()) callback(py::cast(this, py::return_value_policy::reference));
            // Ctrl-C raises KeyboardInterrupt here, after the step and its row's callback: the
            // state is whole.
            if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        }
        if (state().done() && !state().finished()) finish(std::nullopt);
    }

    void finish(const std::optional<std::string>& status) {
        Busy busy(*this);
        std::string s = status.value_or(run_->done() ? "completed" : "stopped at strain " + std::to_string(run_->strain()));
        if (run_->finish(s, 0, false) != 0) {
            throw std::runtime_error("the run's files were not all written in " + run_->params().out.string() +
                                     " (see the messages on stderr; after a write error at a step the last checkpoint "
                                     "written is kept)");
        }
    }

    // --- the state -------------------------------------------------------------------------
    const shear::Run& state() const {
        if (busy_) throw std::runtime_error("the run is stepping in another thread; read its state between steps");
        return *run_;
    }

    py::array_t<double> positions() {
        return cached("positions", [&] { return vectors(state().positions()); });
    }
    py::array_t<double> radii() {
        return cached("radii", [&] {
            const auto r = state().radii();
            Array a(static_cast<py::ssize_t>(r.size()));
            std::memcpy(a.mutable_data(), r.data(), r.size() * sizeof(double));
            return a;
        });
    }
    // V's translational (first) or rotational (second) part, three components a particle.
    py::array_t<double> velocity_part(bool angular) {
        return cached(angular ? "angular_velocities" : "velocities", [&] {
            const auto& v = state().velocity();
            const int dofs = state().dofs(), d = state().params().dim;
            const auto n = static_cast<py::ssize_t>(v.size() / dofs);
            Array a({n, py::ssize_t{3}});
            auto m = a.mutable_unchecked<2>();
            for (py::ssize_t q = 0; q < n; ++q) {
                for (int k = 0; k < 3; ++k) m(q, k) = 0.0;
                if (!angular) {
                    for (int k = 0; k < d; ++k) m(q, k) = v[q * dofs + k];
                } else if (d == 3) {
                    for (int k = 0; k < 3; ++k) m(q, k) = v[q * dofs + 3 + k];
                } else {
                    m(q, 2) = v[q * dofs + 2];
                }
            }
            return a;
        });
    }

    py::dict contacts() {
        const auto c = state().contacts();
        const auto m = static_cast<py::ssize_t>(c.size());
        py::array_t<std::uint32_t> i(m), j(m);
        py::array_t<bool> sliding(m);
        Array gap(m), fn({m, py::ssize_t{3}}), ft({m, py::ssize_t{3}}), xi({m, py::ssize_t{3}});
        for (py::ssize_t q = 0; q < m; ++q) {
            const auto& e = c[static_cast<std::size_t>(q)];
            i.mutable_at(q) = e.i;
            j.mutable_at(q) = e.j;
            gap.mutable_at(q) = e.gap;
            sliding.mutable_at(q) = e.sliding;
            for (int k = 0; k < 3; ++k) {
                fn.mutable_at(q, k) = e.normal_force[k];
                ft.mutable_at(q, k) = e.tangential_force[k];
                xi.mutable_at(q, k) = e.stretch[k];
            }
        }
        py::dict d;
        d["i"] = i;
        d["j"] = j;
        d["gap"] = gap;
        d["normal_force"] = fn;
        d["tangential_force"] = ft;
        d["stretch"] = xi;
        d["sliding"] = sliding;
        return d;
    }

    py::dict particle_stresses() {
        const auto n = static_cast<py::ssize_t>(state().positions().size());
        Array hydro({n, py::ssize_t{3}, py::ssize_t{3}}), contact({n, py::ssize_t{3}, py::ssize_t{3}});
        const auto size = static_cast<std::size_t>(9 * n);
        state().particle_stresses({hydro.mutable_data(), size}, {contact.mutable_data(), size});
        py::dict d;
        d["hydro"] = hydro;
        d["contact"] = contact;
        return d;
    }

    py::dict rheology() {
        const auto values = state().rheology();
        const auto names = shear::column_names();
        py::dict d;
        d["strain"] = run_->strain();
        d["time"] = run_->time();
        for (std::size_t q = 0; q < names.size(); ++q) d[py::str(names[q])] = values[q];
        return d;
    }

    py::dict averages() {
        const auto means = state().averages();
        const auto names = shear::column_names();
        py::dict d;
        for (std::size_t q = 0; q < means.size(); ++q) {  // the columns after dt and steps
            py::dict m;
            m["mean"] = means[q].mean;
            m["error"] = means[q].error;
            m["batches"] = means[q].samples;
            m["blocks"] = means[q].blocks;
            d[py::str(names[q + 2])] = m;
        }
        return d;
    }

    py::array_t<double> rows() {
        const auto& rows = state().rows();
        const auto width = static_cast<py::ssize_t>(state().row_names().size());
        Array a({static_cast<py::ssize_t>(rows.size()), width});
        for (std::size_t r = 0; r < rows.size(); ++r) {
            std::memcpy(a.mutable_data(static_cast<py::ssize_t>(r), 0), rows[r].data(), rows[r].size() * sizeof(double));
        }
        return a;
    }

    // The parameters as the run uses them (the defaults that depend on others filled in).
    py::dict options() const {
        const shear::Params& p = state().params();
        py::dict d;
        d["dim"] = p.dim, d["n"] = run_->positions().size(), d["phi"] = p.phi, d["size_ratio"] = p.size_ratio;
        d["volume_ratio"] = p.volume_ratio, d["mu"] = p.mu, d["kn"] = p.kn, d["kt"] = p.kt < 0.0 ? 0.5 * p.kn : p.kt;
        d["repulsion"] = p.repulsion, d["debye"] = p.debye, d["critical_load"] = p.critical_load, d["rate"] = p.rate;
        d["stress"] = p.stress, d["scale_stiffness"] = p.scale_stiffness, d["jammed_after"] = p.jammed_after;
        d["delta"] = p.delta, d["max_gap"] = p.max_gap, d["dmax"] = p.dmax, d["dt"] = p.dt, d["integrator"] = p.integrator;
        d["lubrication"] = p.lubrication, d["strain"] = p.strain, d["seed"] = p.seed, d["config"] = p.config;
        d["checkpoint"] = p.checkpoint, d["out"] = p.out, d["every"] = p.every, d["steady_from"] = state().steady_from();
        d["sample"] = p.sample < 0.0 ? 0.1 * p.every : p.sample, d["threads"] = p.threads, d["solver"] = p.solver;
        d["tolerance"] = p.tolerance, d["skin"] = p.skin, d["force"] = p.force, d["append"] = p.append;
        d["pair_snapshots"] = p.pair_snapshots, d["dump"] = p.dump, d["quiet"] = p.quiet;
        return d;
    }

private:
    // Marks the run as stepping, so that another thread's reads are refused instead of racing.
    struct Busy {
        explicit Busy(PyShearRun& r) : run(r) {
            if (run.busy_.exchange(true)) throw std::runtime_error("the run is stepping in another thread");
        }
        ~Busy() { run.busy_ = false; }
        PyShearRun& run;
    };

    static Array vectors(std::span<const lubdyn::Vec3> v) {
        Array a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
        auto m = a.mutable_unchecked<2>();
        for (std::size_t q = 0; q < v.size(); ++q) {
            for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(q), k) = v[q][k];
        }
        return a;
    }

    // The array `name` of the current state, made at its first read.
    template <class Make>
    Array cached(const char* name, Make&& make) {
        const std::uint64_t id = state().state_id();
        if (id != cache_id_) {
            cache_.clear();
            cache_id_ = id;
        }
        auto it = cache_.find(name);
        if (it == cache_.end()) it = cache_.emplace(name, frozen(make())).first;
        return it->second;
    }

    std::unique_ptr<shear::Run> run_;
    std::atomic<bool> busy_{false};
    std::uint64_t cache_id_ = 0;
    std::map<std::string, Array> cache_;
};

py::dict read_config(const std::filesystem::path& path) {
    const auto c = lubdyn::io::read_config(path);
    const auto n = static_cast<py::ssize_t>(c.particles.size());
    Array positions({n, py::ssize_t{3}}), radii(n), box(3);
    for (py::ssize_t q = 0; q < n; ++q) {
        radii.mutable_at(q) = c.particles.radius[static_cast<std::size_t>(q)];
        for (int k = 0; k < 3; ++k) positions.mutable_at(q, k) = c.particles.position[static_cast<std::size_t>(q)][k];
    }
    for (int k = 0; k < 3; ++k) box.mutable_at(k) = c.box_lengths[k];
    py::dict d;
    d["box_lengths"] = box;
    d["strain"] = c.strain;
    d["positions"] = positions;
    d["radii"] = radii;
    return d;
}

}  // namespace

PYBIND11_MODULE(_lubdyn, m) {
    m.doc() = "lubdyn: dense suspensions under shear (lubrication and frictional contacts); see docs/python.md";
    static py::exception<lubdyn::NumericalError> numerical(m, "NumericalError", PyExc_RuntimeError);
    static py::exception<shear::ShearJammed> jammed(m, "ShearJammed", PyExc_RuntimeError);
    py::register_exception_translator([](std::exception_ptr e) {
        try {
            if (e) std::rethrow_exception(e);
        } catch (const shear::ShearJammed& x) {
            jammed(x.what());
        } catch (const lubdyn::NumericalError& x) {
            numerical(x.what());
        }
    });

    py::class_<PyShearRun>(m, "_ShearRun")
        .def(py::init<const std::vector<std::string>&>(), py::arg("options"))
        .def("step", &PyShearRun::step)
        .def("run", &PyShearRun::run, py::arg("until") = py::none(), py::arg("callback") = py::none())
        .def("finish", &PyShearRun::finish, py::arg("status") = py::none())
        .def_property_readonly("done", [](const PyShearRun& r) { return r.state().done(); })
        .def_property_readonly("finished", [](const PyShearRun& r) { return r.state().finished(); })
        .def_property_readonly("strain", [](const PyShearRun& r) { return r.state().strain(); })
        .def_property_readonly("target_strain", [](const PyShearRun& r) { return r.state().target_strain(); })
        .def_property_readonly("time", [](const PyShearRun& r) { return r.state().time(); })
        .def_property_readonly("steps", [](const PyShearRun& r) { return r.state().steps(); })
        .def_property_readonly("dim", [](const PyShearRun& r) { return r.state().params().dim; })
        .def_property_readonly("n", [](const PyShearRun& r) { return r.state().positions().size(); })
        .def_property_readonly("box_lengths", [](const PyShearRun& r) {
            const auto l = r.state().box_lengths();
            return py::make_tuple(l[0], l[1], l[2]);
        })
        .def_property_readonly("box_offset", [](const PyShearRun& r) { return r.state().box_offset(); })
        .def_property_readonly("positions", &PyShearRun::positions)
        .def_property_readonly("radii", &PyShearRun::radii)
        .def_property_readonly("velocities", [](PyShearRun& r) { return r.velocity_part(false); })
        .def_property_readonly("angular_velocities", [](PyShearRun& r) { return r.velocity_part(true); })
        .def_property_readonly("options", &PyShearRun::options)
        .def_property_readonly("rows", &PyShearRun::rows)
        .def("columns", [](const PyShearRun& r) { return r.state().row_names(); })
        .def("contacts", &PyShearRun::contacts)
        .def("particle_stresses", &PyShearRun::particle_stresses)
        .def("rheology", &PyShearRun::rheology)
        .def("averages", &PyShearRun::averages)
        .def("write_checkpoint", [](const PyShearRun& r, const std::filesystem::path& p) { r.state().write_checkpoint(p); })
        .def("write_config", [](const PyShearRun& r, const std::filesystem::path& p) { r.state().write_config(p); });

    py::class_<lubdyn::io::GsdTrajectory>(m, "_Trajectory")
        .def(py::init([](const std::filesystem::path& path, bool append) {
                 return append && std::filesystem::exists(path)
                            ? lubdyn::io::GsdTrajectory::resume(path, std::numeric_limits<double>::infinity())
                            : lubdyn::io::GsdTrajectory(path);
             }),
             py::arg("path"), py::arg("append"))
        .def_property_readonly("frames", &lubdyn::io::GsdTrajectory::frames)
        .def("write", [](lubdyn::io::GsdTrajectory& t, const PyShearRun& r) { r.state().write_frame(t); }, py::arg("run"));

    m.def("read_config", &read_config, py::arg("path"));
    m.def("_help", [] {  // lubdyn-shear --help: every option with its default and unit
        const char* argv[] = {"lubdyn-shear", "--help"};
        shear::Params p;
        std::ostringstream out, err;
        shear::parse_options(2, argv, p, out, err);
        return out.str();
    });
    m.def("columns", [] {
        std::vector<std::string> c = {"strain", "time"};
        for (const auto& name : shear::column_names()) c.push_back(name);
        return c;
    });
}
