// tfc._core: the library's designs and runs for Python (nanobind). Thin: every answer comes
// from the C++ library; the Python package (python/tfc) shapes the results.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <tfc/control/lqr.hpp>
#include <tfc/control/margins.hpp>
#include <tfc/control/servo_feedback.hpp>
#include <tfc/control/state_feedback.hpp>
#include <tfc/core/state_space.hpp>
#include <tfc/io/run_capture.hpp>
#include <tfc/io/summary.hpp>
#include <tfc/sim/block_system.hpp>
#include <tfc/sim/diagram.hpp>
#include <tfc/sim/engine.hpp>
#include <tfc/sim/signal_source.hpp>
#include <tfc/linalg/care.hpp>
#include <tfc/linalg/dare.hpp>

namespace nb = nanobind;
using namespace nb::literals;

namespace {

using Matrix = Eigen::MatrixXd;
using OptionalMatrix = std::optional<Matrix>;

/// The cross weight as the C++ designs take it: an empty matrix for none.
Matrix cross_weight(const OptionalMatrix& N) { return N ? *N : Matrix(); }

tfc::RiccatiOptions riccati_options(const std::string& method, double residual_tolerance) {
  tfc::RiccatiOptions options;
  options.residual_tolerance = residual_tolerance;
  for (auto m : {tfc::RiccatiMethod::automatic, tfc::RiccatiMethod::doubling, tfc::RiccatiMethod::hamiltonian,
                 tfc::RiccatiMethod::extended_pencil})
    if (method == tfc::to_string(m)) {
      options.method = m;
      return options;
    }
  throw tfc::InputError(tfc::ErrorCode::invalid_argument,
                        "method '" + method + "' is not one of: automatic, doubling, hamiltonian, extended_pencil");
}

/// A Python exception class `tfc.NAME` with these bases, raised for the C++ type T.
template <typename T>
nb::object exception_class(nb::module_& m, const char* name, std::initializer_list<nb::handle> bases) {
  nb::tuple base_tuple = nb::steal<nb::tuple>(PyTuple_New(Py_ssize_t(bases.size())));
  Py_ssize_t i = 0;
  for (nb::handle b : bases) PyTuple_SET_ITEM(base_tuple.ptr(), i++, nb::borrow(b).release().ptr());
  const std::string qualified = std::string("tfc.") + name;
  nb::object type = nb::steal(PyErr_NewException(qualified.c_str(), base_tuple.ptr(), nullptr));
  if (!type) throw nb::python_error();
  m.attr(name) = type;
  nb::register_exception_translator(
      [](const std::exception_ptr& p, void* payload) {
        try {
          std::rethrow_exception(p);
        } catch (const T& e) {
          PyErr_SetString(static_cast<PyObject*>(payload), e.what());
        }
      },
      type.ptr());
  return type;
}

/// A table as (names, numpy views of its columns), all sharing one owner: no copy.
nb::tuple numpy_columns(std::shared_ptr<tfc::io::ColumnTable> shared) {
  auto* table = new std::shared_ptr<tfc::io::ColumnTable>(std::move(shared));
  nb::capsule owner(table, [](void* p) noexcept { delete static_cast<std::shared_ptr<tfc::io::ColumnTable>*>(p); });
  nb::list columns;
  for (auto& column : (*table)->columns)
    columns.append(nb::ndarray<nb::numpy, const double, nb::ndim<1>>(column.data(), {column.size()}, owner));
  return nb::make_tuple((*table)->names, columns);
}

tfc::sim::Engine engine_named(const std::string& name) {
  for (auto e : {tfc::sim::Engine::automatic, tfc::sim::Engine::exact, tfc::sim::Engine::monolithic,
                 tfc::sim::Engine::partitioned})
    if (name == tfc::sim::to_string(e)) return e;
  throw tfc::InputError(tfc::ErrorCode::invalid_argument,
                        "engine '" + name + "' is not one of: automatic, exact, monolithic, partitioned");
}

/// Builds the diagram and simulates it: (summary JSON text, names, columns).
nb::tuple simulate_diagram(tfc::sim::DiagramBuilder& builder, double t_start, double t_end, double output_interval,
                           const std::string& engine, double rtol, double atol) {
  tfc::sim::SimulationOptions options(t_start, t_end, output_interval);
  options.engine = engine_named(engine);
  options.solver.relative_tolerance = rtol;
  options.solver.absolute_tolerance = atol;
  auto table = std::make_shared<tfc::io::ColumnTable>();
  nlohmann::json summary;
  {
    nb::gil_scoped_release released;
    tfc::sim::BlockSystem system(builder.build());
    const auto result = tfc::sim::simulate_on_engine(system, options);
    const auto& recorded = result.table;
    table->names = recorded.columns();
    table->columns.assign(table->names.size(), std::vector<double>(recorded.rows()));
    for (std::size_t r = 0; r < recorded.rows(); ++r)
      for (std::size_t c = 0; c < table->names.size(); ++c) table->columns[c][r] = recorded.at(r, c);
    summary = {{"engine", result.stats.engine.empty() ? tfc::sim::to_string(options.engine) : result.stats.engine},
               {"engine_reason", result.stats.engine_reason},
               {"solver", tfc::io::solver_json(result.stats)}};
  }
  const auto columns = numpy_columns(std::move(table));
  return nb::make_tuple(summary.dump(), columns[0], columns[1]);
}

/// A run: its summary (JSON text), the table's column names and numpy views of its columns
/// (sharing one owner, no copy), and the folder written ("" for none).
nb::tuple run(const std::string& source, bool is_file, const std::vector<std::string>& overrides, const std::string& out,
              bool plot) {
  tfc::io::CapturedRun result;
  {
    nb::gil_scoped_release released;
    auto scenario = is_file ? tfc::io::read_scenario(source, overrides)
                            : tfc::io::read_scenario_text(source, "<string>", overrides);
    result = tfc::io::run_capturing(std::move(scenario), out, plot);
  }
  const auto columns = numpy_columns(result.table);
  return nb::make_tuple(result.summary.dump(), columns[0], columns[1], result.dir.string());
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "tfc's C++ core: Riccati designs, margins and scenario runs";
  m.attr("__version__") = TFC_VERSION;

  // Registered base first: nanobind tries the translators last-registered first.
  const nb::object error = exception_class<tfc::Error>(m, "Error", {PyExc_Exception});
  const nb::object input = exception_class<tfc::InputError>(m, "InputError", {error, PyExc_ValueError});
  exception_class<tfc::ScenarioError>(m, "ScenarioError", {input});
  exception_class<tfc::RiccatiError>(m, "RiccatiError", {error, PyExc_ValueError});
  exception_class<tfc::SolverError>(m, "SolverError", {error, PyExc_RuntimeError});
  exception_class<tfc::OutputError>(m, "OutputError", {error, PyExc_OSError});

  using Riccati = tfc::RiccatiResult<double, Eigen::Dynamic>;
  nb::class_<Riccati>(m, "RiccatiResult", "The stabilising solution of a CARE or DARE")
      .def_ro("P", &Riccati::P, "the solution, symmetric")
      .def_ro("closed_loop_poles", &Riccati::closed_loop_poles, "eig(A - B K)")
      .def_ro("relative_residual", &Riccati::relative_residual)
      .def_ro("refined", &Riccati::refined, "whether the Newton step was taken")
      .def_prop_ro("method", [](const Riccati& r) { return std::string(tfc::to_string(r.method)); });
  using Lqr = tfc::LqrResult<double, Eigen::Dynamic, Eigen::Dynamic>;
  nb::class_<Lqr>(m, "LqrResult", "u = -K x, with the Riccati solution P and the closed loop's poles")
      .def_ro("K", &Lqr::K)
      .def_ro("P", &Lqr::P)
      .def_ro("poles", &Lqr::poles)
      .def_ro("relative_residual", &Lqr::relative_residual);
  using Servo = tfc::LqrServoResult<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
  nb::class_<Servo>(m, "LqrServoResult", "u = -Ki xi - Kx x over the integrated errors xi and the states x")
      .def_ro("K", &Servo::K)
      .def_ro("Ki", &Servo::Ki)
      .def_ro("Kx", &Servo::Kx)
      .def_ro("A_aug", &Servo::A_aug)
      .def_ro("B_aug", &Servo::B_aug)
      .def_ro("P", &Servo::P_riccati)
      .def_ro("poles", &Servo::poles)
      .def_ro("relative_residual", &Servo::relative_residual);
  nb::class_<tfc::Margins>(m, "Margins", "Gain, phase and delay margins of a loop, and its frequency grid")
      .def_ro("gain_margin", &tfc::Margins::gain_margin, "factor (inf: the phase never crosses -180 deg)")
      .def_ro("phase_crossover", &tfc::Margins::phase_crossover, "rad/s")
      .def_ro("phase_margin", &tfc::Margins::phase_margin, "rad (inf: |L| never crosses 1)")
      .def_ro("gain_crossover", &tfc::Margins::gain_crossover, "rad/s")
      .def_ro("delay_margin", &tfc::Margins::delay_margin, "s")
      .def_ro("frequency", &tfc::Margins::frequency)
      .def_ro("magnitude", &tfc::Margins::magnitude)
      .def_ro("phase", &tfc::Margins::phase);

  const auto designs = [&](const char* name, auto solve, const char* doc) {
    m.def(
        name,
        [solve](const Matrix& A, const Matrix& B, const Matrix& Q, const Matrix& R, const OptionalMatrix& N,
                const std::string& method, double residual_tolerance) {
          const auto options = riccati_options(method, residual_tolerance);
          nb::gil_scoped_release released;
          return solve(A, B, Q, R, cross_weight(N), options);
        },
        "A"_a, "B"_a, "Q"_a, "R"_a, "N"_a = nb::none(), "method"_a = "automatic", "residual_tolerance"_a = 1e-8, doc);
  };
  designs("care", [](auto&&... a) { return tfc::care(a...); },
          "A'P + PA - (PB + N) R^-1 (B'P + N') + Q = 0: its stabilising solution");
  designs("dare", [](auto&&... a) { return tfc::dare(a...); },
          "A'PA - P - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q = 0: its stabilising solution");
  designs("lqr", [](auto&&... a) { return tfc::lqr(a...); }, "continuous LQR: u = -K x (K, P, poles)");
  designs("dlqr", [](auto&&... a) { return tfc::dlqr(a...); }, "discrete LQR: u[k] = -K x[k] (K, P, poles)");
  m.def(
      "lqr_servo",
      [](const Matrix& A, const Matrix& B, const Matrix& C, const Matrix& Q, const Matrix& R) {
        nb::gil_scoped_release released;
        return tfc::lqr_servo(A, B, C, Q, R);
      },
      "A"_a, "B"_a, "C"_a, "Q"_a, "R"_a,
      "LQR servo (SPEC section 2): integrators xi' = r - C x prepended, Q over [xi; x]");
  m.def(
      "dlqr_servo",
      [](const Matrix& A, const Matrix& B, const Matrix& C, const Matrix& Q, const Matrix& R, double Ts) {
        nb::gil_scoped_release released;
        return tfc::dlqr_servo(A, B, C, Q, R, Ts);
      },
      "A"_a, "B"_a, "C"_a, "Q"_a, "R"_a, "Ts"_a, "discrete LQR servo: xi[k+1] = xi[k] + Ts (r - C x[k])");
  m.def(
      "margins",
      [](const Matrix& A, const Matrix& B, const Matrix& C, double D, double delay, double w_min, double w_max,
         int points) {
        if (B.cols() != 1 && B.rows() != 1)
          throw tfc::InputError(tfc::ErrorCode::dimension_mismatch,
                                tfc::detail::concat("margins: B is ", B.rows(), " x ", B.cols(), ", not one column"));
        if (C.cols() != 1 && C.rows() != 1)
          throw tfc::InputError(tfc::ErrorCode::dimension_mismatch,
                                tfc::detail::concat("margins: C is ", C.rows(), " x ", C.cols(), ", not one row"));
        const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(B.data(), B.size());
        const Eigen::RowVectorXd c = Eigen::Map<const Eigen::RowVectorXd>(C.data(), C.size());
        nb::gil_scoped_release released;
        return tfc::margins(tfc::loop_response(A, b, c, D), delay, w_min, w_max, points);
      },
      "A"_a, "B"_a, "C"_a, "D"_a = 0.0, "delay"_a = 0.0, "w_min"_a = 1e-4, "w_max"_a = 1e4, "points"_a = 4000,
      "margins of the loop L(s) = C (sI - A)^-1 B + D, with an added delay");
  m.def("_run", &run, "source"_a, "is_file"_a, "overrides"_a, "out"_a, "plot"_a);

  // The block layer's builder; tfc.Diagram (python/tfc/diagram.py) records its calls and
  // builds a fresh one for each simulation.
  using Builder = tfc::sim::DiagramBuilder;
  nb::class_<Builder>(m, "_DiagramBuilder")
      .def(nb::init<>())
      .def("state_space",
           [](Builder& b, const std::string& name, const Matrix& A, const Matrix& B, const Matrix& C, const Matrix& D,
              const std::optional<Eigen::VectorXd>& x0) {
             tfc::StateSpace<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic> plant(A, B, C, D);
             if (x0) {
               if (x0->size() != A.rows())
                 throw tfc::InputError(tfc::ErrorCode::dimension_mismatch,
                                       tfc::detail::concat(name, ": x0 has ", x0->size(), " entries for ", A.rows(), " states"));
               plant.x0 = *x0;
             }
             b.add(name, std::move(plant));
           })
      .def("state_feedback", [](Builder& b, const std::string& name, const Matrix& K) { b.add(name, tfc::state_feedback(K)); })
      .def("sampled_state_feedback", [](Builder& b, const std::string& name, const Matrix& K, double period) {
        b.add(name, tfc::sampled_state_feedback(K, period));
      })
      .def("servo", [](Builder& b, const std::string& name, const Matrix& Ki, const Matrix& Kx, const Matrix& C) {
        b.add(name, tfc::ServoFeedback(Ki, Kx, C));
      })
      .def("sampled_servo",
           [](Builder& b, const std::string& name, const Matrix& Ki, const Matrix& Kx, const Matrix& C, double period) {
             b.add(name, tfc::SampledServoFeedback(Ki, Kx, C, period));
           })
      .def("steps",
           [](Builder& b, const std::string& name, std::vector<double> times, std::vector<double> values) {
             b.add(name, tfc::sim::SignalSource(std::make_shared<tfc::sim::StepSequence>(std::move(times), std::move(values))));
           })
      .def("connect", &Builder::connect)
      .def("export_output", &Builder::export_output)
      .def("simulate", &simulate_diagram, "t_start"_a, "t_end"_a, "output_interval"_a, "engine"_a, "rtol"_a, "atol"_a);
}
