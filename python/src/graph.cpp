// SPDX-License-Identifier: MIT
// The engine from Python: typed keys, Values (numpy in and out), noise models, robust kernels,
// FactorGraph with the paper's factors (one at a time or a whole array at once), the optimisers and
// Marginals. Factors are C++ objects: a solve calls no Python code.
#include "common.hpp"
#include "kinds.hpp"

#include <pybind11/eigen.h>

#include <cmath>
#include <optional>

#include <canyon/core/factor_graph.hpp>
#include <canyon/core/prior_factor.hpp>
#include <canyon/core/values.hpp>
#include <canyon/factors/doppler_factor.hpp>
#include <canyon/factors/motion_factors.hpp>
#include <canyon/factors/pseudorange_factor.hpp>
// every backend that canyon.LinearSolverType names is compiled in (make_linear_solver.hpp)
#include <canyon/linear/cholmod_solver.hpp>
#include <canyon/linear/eigen_solver.hpp>
#include <canyon/solvers/marginals.hpp>
#include <canyon/solvers/optimizer.hpp>

namespace canyon::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IdArray = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

/// A Gaussian noise model of any dimension, made fixed-size (NoiseModel<R>) when a factor is added.
struct Noise {
  NoiseKind kind = NoiseKind::Isotropic;
  Eigen::VectorXd sigmas;  ///< Isotropic, Diagonal
  Eigen::MatrixXd cov;     ///< Full: the covariance
  int dim() const { return kind == NoiseKind::Full ? static_cast<int>(cov.rows()) : static_cast<int>(sigmas.size()); }

  template <int R>
  NoiseModel<R> model(const char* factor) const {
    if (dim() != R)
      throw Error(std::string("canyon: a ") + std::to_string(dim()) + "-dimensional noise model given to " + factor +
                  ", whose residual has " + std::to_string(R) + " component" + (R > 1 ? "s" : ""));
    if (kind == NoiseKind::Isotropic) return NoiseModel<R>::isotropic(sigmas[0]);
    if (kind == NoiseKind::Diagonal) return NoiseModel<R>::diagonal(sigmas);
    return NoiseModel<R>::covariance(cov);
  }
};

Noise isotropic(double sigma, int dim) {
  if (dim < 1) throw Error("canyon::Noise.isotropic: dim must be >= 1, got " + std::to_string(dim));
  NoiseModel<Eigen::Dynamic>::isotropic(sigma, dim);  // checks sigma
  return {NoiseKind::Isotropic, Eigen::VectorXd::Constant(dim, sigma), {}};
}
Noise diagonal(const Eigen::VectorXd& sigmas) {
  NoiseModel<Eigen::Dynamic>::diagonal(sigmas);
  return {NoiseKind::Diagonal, sigmas, {}};
}
Noise covariance(const Eigen::MatrixXd& c) {
  if (c.rows() != c.cols() || c.rows() == 0) throw Error("canyon::Noise.covariance: the covariance must be square");
  NoiseModel<Eigen::Dynamic>::covariance(c);
  return {NoiseKind::Full, {}, c};
}

std::string kind_name(NoiseKind k) {
  return k == NoiseKind::Isotropic ? "isotropic" : k == NoiseKind::Diagonal ? "diagonal" : "covariance";
}

gnss::System system_of(int s) {
  if (s < 0 || s >= gnss::kNumSystems)
    throw Error("canyon: system " + std::to_string(s) + " is not a constellation index (0 GPS .. 6 IRNSS)");
  return static_cast<gnss::System>(s);
}

template <class V>
void bind_key(py::module_& m) {
  const std::string name = std::string(V::name()) + "Key";
  py::class_<Key<V>>(m, name.c_str(),
                     ("Key of a " + std::string(V::name()) + " variable (" + V::description() + "), dimension " +
                      std::to_string(V::dim) + ".")
                         .c_str())
      .def(py::init<std::uint64_t>(), py::arg("id"))
      .def_readonly("id", &Key<V>::id)
      .def_property_readonly_static("dim", [](const py::object&) { return V::dim; })
      .def("__repr__", [name](const Key<V>& k) { return name + "(" + std::to_string(k.id) + ")"; })
      .def("__str__", &Key<V>::to_string)
      .def("__eq__", [](const Key<V>& a, const Key<V>& b) { return a == b; })
      .def("__hash__", [](const Key<V>& k) { return std::hash<std::uint64_t>()(k.raw()); });
}

/// Values.insert/update/at/... and the array forms for kind V.
template <class V>
void bind_values_kind(py::class_<Values>& c) {
  using K = Key<V>;
  c.def("insert", [](Values& v, K k, const py::handle& x) { v.insert(k, to_vector<V::dim>(x, "Values.insert")); },
        py::arg("key"), py::arg("value"))
      .def("update", [](Values& v, K k, const py::handle& x) { v.update(k, to_vector<V::dim>(x, "Values.update")); },
           py::arg("key"), py::arg("value"))
      .def("insert_or_assign",
           [](Values& v, K k, const py::handle& x) { v.insert_or_assign(k, to_vector<V::dim>(x, "Values.insert_or_assign")); },
           py::arg("key"), py::arg("value"))
      .def("at", [](const Values& v, K k) { return Eigen::VectorXd(v.at(k)); }, py::arg("key"))
      .def("exists", [](const Values& v, K k) { return v.exists(k); }, py::arg("key"))
      .def("__contains__", [](const Values& v, K k) { return v.exists(k); })
      .def("__getitem__", [](const Values& v, K k) { return Eigen::VectorXd(v.at(k)); })
      .def("__setitem__", [](Values& v, K k, const py::handle& x) { v.insert_or_assign(k, to_vector<V::dim>(x, "Values[key]")); })
      .def("erase", [](Values& v, K k) { v.erase(k); }, py::arg("key"));
}

/// Values.insert_many(kind, ids, array) and friends: the kind named by its variable's name.
void bind_values_arrays(py::class_<Values>& c) {
  c.def(
       "insert_many",
       [](Values& v, const std::string& kind, const IdArray& ids, const Array& x) {
         bool found = false;
         for_each_kind([&](auto tag) {
           using V = typename decltype(tag)::Variable;
           if (kind != V::name()) return;
           found = true;
           const auto id = ids.unchecked<1>();
           if (x.size() != id.shape(0) * V::dim)
             throw Error("canyon::Values.insert_many: " + std::to_string(id.shape(0)) + " ids need " +
                         std::to_string(id.shape(0) * V::dim) + " numbers for " + kind + ", got " + std::to_string(x.size()));
           for (py::ssize_t i = 0; i < id.shape(0); ++i)
             v.insert_raw(Key<V>(static_cast<std::uint64_t>(id(i))).raw(), V::dim, x.data() + i * V::dim);
         });
         if (!found) throw Error("canyon::Values.insert_many: unknown variable kind '" + kind + "'");
       },
       py::arg("kind"), py::arg("ids"), py::arg("values"),
       "Inserts variables of one kind ('Position', 'Velocity', 'ClockBias', 'ClockDrift', 'StrideScale',\n"
       "'HeadingOffset'): ids (N,) and values (N, dim) (copied once into the Values' buffer).")
      .def(
          "get_many",
          [](const Values& v, const std::string& kind, const IdArray& ids) {
            py::array_t<double> out;
            bool found = false;
            for_each_kind([&](auto tag) {
              using V = typename decltype(tag)::Variable;
              if (kind != V::name()) return;
              found = true;
              const auto id = ids.unchecked<1>();
              out = py::array_t<double>({id.shape(0), static_cast<py::ssize_t>(V::dim)});
              double* o = out.mutable_data();
              for (py::ssize_t i = 0; i < id.shape(0); ++i) {
                const auto x = v.at(Key<V>(static_cast<std::uint64_t>(id(i))));
                for (int j = 0; j < V::dim; ++j) o[i * V::dim + j] = x[j];
              }
            });
            if (!found) throw Error("canyon::Values.get_many: unknown variable kind '" + kind + "'");
            return out;
          },
          py::arg("kind"), py::arg("ids"), "The values (N, dim) of the variables of one kind with these ids.")
      .def(
          "ids",
          [](const Values& v, const std::string& kind) {
            std::vector<std::int64_t> out;
            bool found = false;
            for_each_kind([&](auto tag) {
              using V = typename decltype(tag)::Variable;
              if (kind != V::name()) return;
              found = true;
              v.for_each<V>([&](Key<V> k, const auto&) { out.push_back(static_cast<std::int64_t>(k.id)); });
            });
            if (!found) throw Error("canyon::Values.ids: unknown variable kind '" + kind + "'");
            return column(std::move(out));
          },
          py::arg("kind"), "The ids of every variable of one kind, in insertion order.");
}

void bind_values(py::module_& m) {
  py::class_<Values> c(m, "Values",
                       "The estimates of all variables, one contiguous buffer of doubles. values.insert(PositionKey(0),\n"
                       "[x, y, z]); values.at(key) returns a numpy copy; insert_many/get_many move whole arrays.");
  c.def(py::init<>())
      .def(py::init<const Values&>(), py::arg("other"), "A copy.")
      .def("__len__", &Values::size)
      .def_property_readonly("dim", &Values::dim, "Sum of the dimensions of all variables.");
  for_each_kind([&](auto tag) { bind_values_kind<typename decltype(tag)::Variable>(c); });
  bind_values_arrays(c);
}

void bind_noise_and_kernels(py::module_& m) {
  py::class_<Noise>(m, "Noise",
                    "A Gaussian noise model: the residual r is whitened to W r with WᵀW = Σ⁻¹, the cost is ½‖W r‖².")
      .def_static("isotropic", &isotropic, py::arg("sigma"), py::arg("dim"), "σ the same in every component.")
      .def_static("diagonal", &diagonal, py::arg("sigmas"), "Independent components with these standard deviations.")
      .def_static("covariance", &covariance, py::arg("cov"), "A full covariance Σ (symmetric positive definite).")
      .def_property_readonly("dim", &Noise::dim)
      .def_property_readonly("kind", [](const Noise& n) { return kind_name(n.kind); })
      .def("__repr__", [](const Noise& n) { return "Noise." + kind_name(n.kind) + "(dim=" + std::to_string(n.dim()) + ")"; });
  py::class_<RobustKernel>(m, "RobustKernel",
                           "A robust kernel ρ on the squared whitened residual s (core/robust_kernel.hpp): none, huber,\n"
                           "cauchy, geman_mcclure, tukey, dcs; the parameter k in units of σ.")
      .def(py::init<>())
      .def_static("none", &RobustKernel::none)
      .def_static("huber", &RobustKernel::huber, py::arg("k") = 1.345)
      .def_static("cauchy", &RobustKernel::cauchy, py::arg("k") = 2.3849)
      .def_static("geman_mcclure", &RobustKernel::geman_mcclure, py::arg("k") = 1.0)
      .def_static("tukey", &RobustKernel::tukey, py::arg("k") = 4.6851)
      .def_static("dcs", &RobustKernel::dcs, py::arg("k") = 1.0)
      .def_static("parse", &RobustKernel::parse, py::arg("text"), "From 'none', 'huber:1.345', 'cauchy', ...")
      .def_property_readonly("kind", [](const RobustKernel& k) { return kernel_name(k.kind()); })
      .def_property_readonly("parameter", &RobustKernel::parameter)
      .def("rho", &RobustKernel::rho, py::arg("s"))
      .def("weight", &RobustKernel::weight, py::arg("s"))
      .def("__repr__", [](const RobustKernel& k) {
        return std::string("RobustKernel.") + kernel_name(k.kind()) + "(" + std::to_string(k.parameter()) + ")";
      });
}

/// FactorGraph.add_prior / add_between for kind V.
template <class V>
void bind_graph_kind(py::class_<FactorGraph>& c) {
  c.def(
       "add_prior",
       [](FactorGraph& g, Key<V> k, const py::handle& mean, const Noise& n, RobustKernel kernel) {
         return g.add(PriorFactor<V>(k, to_vector<V::dim>(mean, "add_prior mean"), n.model<V::dim>("a prior"), kernel));
       },
       py::arg("key"), py::arg("mean"), py::arg("noise"), py::arg("kernel") = RobustKernel(), "e = x − μ.")
      .def(
          "add_between",
          [](FactorGraph& g, Key<V> a, Key<V> b, const py::handle& z, const Noise& n, RobustKernel kernel) {
            return g.add(BetweenFactor<V>(a, b, to_vector<V::dim>(z, "add_between measurement"),
                                          n.model<V::dim>("a between factor"), kernel));
          },
          py::arg("key_from"), py::arg("key_to"), py::arg("measured"), py::arg("noise"), py::arg("kernel") = RobustKernel(),
          "e = (x_to − x_from) − z.");
}

/// The paper's factors, one at a time.
void bind_graph_factors(py::class_<FactorGraph>& c) {
  c.def(
       "add_pseudorange",
       [](FactorGraph& g, Key<Position> p, Key<ClockBias> b, double rho, const py::handle& sat_obj, double sigma,
          RobustKernel kernel, std::optional<int> system) {
         const Eigen::Vector3d sat = to_vector<3>(sat_obj, "add_pseudorange sat_pos_ecef_m");
         if (system) return g.add(PseudorangeFactor(p, b, rho, sat, system_of(*system), sigma, kernel));
         return g.add(PseudorangeFactor(p, b, rho, sat, sigma, kernel));
       },
       py::arg("position"), py::arg("clock_bias"), py::arg("corrected_pseudorange_m"), py::arg("sat_pos_ecef_m"),
       py::arg("sigma_m"), py::arg("kernel") = RobustKernel(), py::arg("system") = py::none(),
       "Pseudorange factor, eqs. (3)-(4): e = ‖pˢ − p‖ + Sagnac + δ − ρ̃ (ω_E of `system`, GPS's if None).")
      .def(
          "add_doppler",
          [](FactorGraph& g, Key<Position> p, Key<Velocity> v, Key<ClockDrift> d, double rate, const py::handle& sp,
             const py::handle& sv, double sigma, RobustKernel kernel, std::optional<int> system) {
            return g.add(DopplerFactor(p, v, d, rate, to_vector<3>(sp, "add_doppler sat_pos_ecef_m"),
                                       to_vector<3>(sv, "add_doppler sat_vel_ecef_mps"), system ? system_of(*system) : gnss::System::GPS, sigma, kernel));
          },
          py::arg("position"), py::arg("velocity"), py::arg("clock_drift"), py::arg("range_rate_mps"),
          py::arg("sat_pos_ecef_m"), py::arg("sat_vel_ecef_mps"), py::arg("sigma_mps"), py::arg("kernel") = RobustKernel(),
          py::arg("system") = py::none(), "Tightly coupled Doppler factor, eqs. (5)-(7): e = e_LOSᵀ(vˢ − v) + ṡ + δ̇ − ỹ.")
      .def(
          "add_constant_velocity",
          [](FactorGraph& g, Key<Position> p0, Key<Position> p1, Key<Velocity> v0, Key<Velocity> v1, double dt,
             const Noise& n, RobustKernel kernel) {
            return g.add(ConstantVelocityFactor(p0, p1, v0, v1, dt, n.model<3>("a constant-velocity factor"), kernel));
          },
          py::arg("p0"), py::arg("p1"), py::arg("v0"), py::arg("v1"), py::arg("dt_s"), py::arg("noise"),
          py::arg("kernel") = RobustKernel(), "Constant-velocity factor, eqs. (14)-(15): e = (p₁ − p₀)/Δt − (v₀ + v₁)/2.")
      .def(
          "add_smoothness",
          [](FactorGraph& g, Key<Velocity> v0, Key<Velocity> v1, double dt, const Noise& n, RobustKernel kernel) {
            return g.add(SmoothnessFactor(v0, v1, dt, n.model<3>("a smoothness factor"), kernel));
          },
          py::arg("v0"), py::arg("v1"), py::arg("dt_s"), py::arg("noise"), py::arg("kernel") = RobustKernel(),
          "Smoothness-driven motion model (SMM), eqs. (16)-(18): e = (v₁ − v₀)/Δt.")
      .def(
          "add_pdr",
          [](FactorGraph& g, Key<Position> p0, Key<Position> p1, const py::handle& delta, const Noise& n,
             RobustKernel kernel) {
            return g.add(PdrFactor(p0, p1, to_vector<3>(delta, "add_pdr delta_ecef_m"), n.model<3>("a PDR factor"), kernel));
          },
          py::arg("p_prev"), py::arg("p_next"), py::arg("delta_ecef_m"), py::arg("noise"), py::arg("kernel") = RobustKernel(),
          "PDR factor, eq. (13): e = (p_t − p_{t−1}) − Δp_pdr (ECEF, rotated from ENU by eq. (11)).")
      .def(
          "add_clock_bias",
          [](FactorGraph& g, Key<ClockBias> b0, Key<ClockBias> b1, Key<ClockDrift> d0, Key<ClockDrift> d1, double dt,
             double sigma, RobustKernel kernel, double steering) {
            return g.add(ClockBiasFactor(b0, b1, d0, d1, dt, sigma, kernel, steering));
          },
          py::arg("b0"), py::arg("b1"), py::arg("d0"), py::arg("d1"), py::arg("dt_s"), py::arg("sigma_m"),
          py::arg("kernel") = RobustKernel(), py::arg("steering_step_m") = 0.0,
          "Receiver clock model: e = δ₁ − δ₀ − ½(δ̇₀ + δ̇₁)Δt (+ the receiver's clock steering step).");
}

/// Rows of a (N, 3) array; canyon::Error naming `what` when its shape is not (n, 3).
const double* rows3(const Array& a, py::ssize_t n, const char* what) {
  if (a.ndim() != 2 || a.shape(0) != n || a.shape(1) != 3)
    throw Error(std::string("canyon: ") + what + ": expected an array of shape (" + std::to_string(n) + ", 3)");
  return a.data();
}
const double* values1(const Array& a, py::ssize_t n, const char* what) {
  if (a.size() != n)
    throw Error(std::string("canyon: ") + what + ": expected " + std::to_string(n) + " values, got " + std::to_string(a.size()));
  return a.data();
}

/// The array forms: one call adds N factors (keys by id; ClockBias ids as ClockBiasKey.of).
void bind_graph_arrays(py::class_<FactorGraph>& c) {
  c.def(
       "add_pseudoranges",
       [](FactorGraph& g, const IdArray& pid, const IdArray& bid, const Array& rho, const Array& sat, const Array& sigma,
          RobustKernel kernel, std::optional<IdArray> systems) {
         const py::ssize_t n = pid.size();
         const double* r = values1(rho, n, "add_pseudoranges corrected_pseudorange_m");
         const double* s = rows3(sat, n, "add_pseudoranges sat_pos_ecef_m");
         const double* sg = values1(sigma, n, "add_pseudoranges sigma_m");
         if (bid.size() != n || (systems && systems->size() != n))
           throw Error("canyon: add_pseudoranges: the key and system arrays must have one entry per measurement");
         const std::int64_t* p = pid.data();
         const std::int64_t* b = bid.data();
         const std::int64_t* sys = systems ? systems->data() : nullptr;
         for (py::ssize_t i = 0; i < n; ++i) {
           const Eigen::Vector3d sp(s[3 * i], s[3 * i + 1], s[3 * i + 2]);
           const Key<Position> pk(static_cast<std::uint64_t>(p[i]));
           const Key<ClockBias> bk(static_cast<std::uint64_t>(b[i]));
           if (sys) g.add(PseudorangeFactor(pk, bk, r[i], sp, system_of(static_cast<int>(sys[i])), sg[i], kernel));
           else g.add(PseudorangeFactor(pk, bk, r[i], sp, sg[i], kernel));
         }
       },
       py::arg("position_ids"), py::arg("clock_bias_ids"), py::arg("corrected_pseudorange_m"), py::arg("sat_pos_ecef_m"),
       py::arg("sigma_m"), py::arg("kernel") = RobustKernel(), py::arg("systems") = py::none(),
       "N pseudorange factors, eqs. (3)-(4), from arrays (N,), (N,), (N,), (N, 3), (N,) [and systems (N,)].")
      .def(
          "add_dopplers",
          [](FactorGraph& g, const IdArray& ids, const IdArray& systems, const Array& rate, const Array& sp,
             const Array& sv, const Array& sigma, RobustKernel kernel) {
            const py::ssize_t n = ids.size();
            const double* y = values1(rate, n, "add_dopplers range_rate_mps");
            const double* p = rows3(sp, n, "add_dopplers sat_pos_ecef_m");
            const double* v = rows3(sv, n, "add_dopplers sat_vel_ecef_mps");
            const double* sg = values1(sigma, n, "add_dopplers sigma_mps");
            if (systems.size() != n) throw Error("canyon: add_dopplers: systems must have one entry per measurement");
            for (py::ssize_t i = 0; i < n; ++i) {
              const auto e = static_cast<std::uint64_t>(ids.data()[i]);
              g.add(DopplerFactor(Key<Position>(e), Key<Velocity>(e), Key<ClockDrift>(e), y[i],
                                  Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]),
                                  Eigen::Vector3d(v[3 * i], v[3 * i + 1], v[3 * i + 2]),
                                  system_of(static_cast<int>(systems.data()[i])), sg[i], kernel));
            }
          },
          py::arg("epoch_ids"), py::arg("systems"), py::arg("range_rate_mps"), py::arg("sat_pos_ecef_m"),
          py::arg("sat_vel_ecef_mps"), py::arg("sigma_mps"), py::arg("kernel") = RobustKernel(),
          "N Doppler factors, eqs. (5)-(7), each on Position, Velocity and ClockDrift of its epoch id.")
      .def(
          "add_motion",
          [](FactorGraph& g, const IdArray& id0, const IdArray& id1, const Array& dt, std::optional<Noise> cv,
             std::optional<Noise> smm) {
            const py::ssize_t n = id0.size();
            const double* d = values1(dt, n, "add_motion dt_s");
            if (id1.size() != n) throw Error("canyon: add_motion: ids_from and ids_to must have the same length");
            const std::optional<NoiseModel<3>> ncv = cv ? std::optional(cv->model<3>("a constant-velocity factor")) : std::nullopt;
            const std::optional<NoiseModel<3>> nsm = smm ? std::optional(smm->model<3>("a smoothness factor")) : std::nullopt;
            for (py::ssize_t i = 0; i < n; ++i) {
              const auto a = static_cast<std::uint64_t>(id0.data()[i]), b = static_cast<std::uint64_t>(id1.data()[i]);
              if (ncv) g.add(ConstantVelocityFactor(Key<Position>(a), Key<Position>(b), Key<Velocity>(a), Key<Velocity>(b), d[i], *ncv));
              if (nsm) g.add(SmoothnessFactor(Key<Velocity>(a), Key<Velocity>(b), d[i], *nsm));
            }
          },
          py::arg("ids_from"), py::arg("ids_to"), py::arg("dt_s"), py::arg("cv") = py::none(), py::arg("smm") = py::none(),
          "Between consecutive epochs: a constant-velocity factor, eqs. (14)-(15), when cv (a Noise) is given and\n"
          "a smoothness factor, eqs. (16)-(18), when smm is given.")
      .def(
          "add_clock_models",
          [](FactorGraph& g, const IdArray& id0, const IdArray& id1, const IdArray& systems, const Array& dt,
             double bias_sigma_m, double drift_sigma_mps) {
            const py::ssize_t n = id0.size();
            const double* d = values1(dt, n, "add_clock_models dt_s");
            if (id1.size() != n || systems.size() != n)
              throw Error("canyon: add_clock_models: ids_from, ids_to and systems must have the same length");
            for (py::ssize_t i = 0; i < n; ++i) {
              const auto a = static_cast<std::uint64_t>(id0.data()[i]), b = static_cast<std::uint64_t>(id1.data()[i]);
              const int s = static_cast<int>(system_of(static_cast<int>(systems.data()[i])));
              const double root_dt = std::sqrt(d[i]);
              g.add(ClockBiasFactor(clock_bias_key(a, s), clock_bias_key(b, s), clock_drift_key(a), clock_drift_key(b), d[i],
                                    bias_sigma_m * root_dt));
              if (i == 0 || id0.data()[i - 1] != id0.data()[i] || id1.data()[i - 1] != id1.data()[i])
                g.add(BetweenFactor<ClockDrift>(clock_drift_key(a), clock_drift_key(b), Eigen::Matrix<double, 1, 1>(0.0),
                                                NoiseModel<1>::isotropic(drift_sigma_mps * root_dt)));
            }
          },
          py::arg("ids_from"), py::arg("ids_to"), py::arg("systems"), py::arg("dt_s"), py::arg("bias_sigma_m"),
          py::arg("drift_sigma_mps"),
          "The receiver clock model between epochs, per (ids_from, ids_to, system) row: a clock-bias factor\n"
          "(σ = bias_sigma_m·√dt) on that constellation's biases, and once per pair of epochs a random walk of\n"
          "the drift (σ = drift_sigma_mps·√dt); rows of one pair of epochs must be consecutive.")
      .def(
          "add_pdrs",
          [](FactorGraph& g, const IdArray& id0, const IdArray& id1, const Array& delta, const Noise& noise) {
            const py::ssize_t n = id0.size();
            const double* d = rows3(delta, n, "add_pdrs delta_ecef_m");
            if (id1.size() != n) throw Error("canyon: add_pdrs: ids_from and ids_to must have the same length");
            const NoiseModel<3> nm = noise.model<3>("a PDR factor");
            for (py::ssize_t i = 0; i < n; ++i)
              g.add(PdrFactor(Key<Position>(static_cast<std::uint64_t>(id0.data()[i])),
                              Key<Position>(static_cast<std::uint64_t>(id1.data()[i])),
                              Eigen::Vector3d(d[3 * i], d[3 * i + 1], d[3 * i + 2]), nm));
          },
          py::arg("ids_from"), py::arg("ids_to"), py::arg("delta_ecef_m"), py::arg("noise"),
          "N PDR factors, eq. (13), from position ids and displacements (N, 3).");
}

void bind_graph(py::module_& m) {
  py::class_<FactorId>(m, "FactorId", "The id of a factor in a FactorGraph (for remove and contains).")
      .def("__eq__", [](const FactorId& a, const FactorId& b) { return a == b; })
      .def("__repr__", [](const FactorId& f) {
        return "FactorId(store=" + std::to_string(f.store) + ", index=" + std::to_string(f.index) + ")";
      });
  py::class_<FactorGraph> c(m, "FactorGraph",
                            "A container of factors, stored per type. Factors are added by add_* (one factor, keys) or\n"
                            "by the array forms (N factors, ids); error(values) is the cost Σ ½ρ(‖W e‖²).");
  c.def(py::init<>())
      .def("__len__", &FactorGraph::size)
      .def("remove", &FactorGraph::remove, py::arg("id"))
      .def("contains", &FactorGraph::contains, py::arg("id"))
      .def(
          "absorb", [](FactorGraph& g, FactorGraph& other) { g.absorb(std::move(other)); }, py::arg("other"),
          "Moves every factor of `other` into this graph (`other` is left empty).")
      .def("error", &FactorGraph::error, py::arg("values"), py::call_guard<py::gil_scoped_release>());
  for_each_kind([&](auto tag) { bind_graph_kind<typename decltype(tag)::Variable>(c); });
  bind_graph_factors(c);
  bind_graph_arrays(c);
}

void bind_optimizer(py::module_& m) {
  py::enum_<LinearSolverType>(m, "LinearSolverType")
      .value("CholmodAuto", LinearSolverType::CholmodAuto)
      .value("CholmodSupernodal", LinearSolverType::CholmodSupernodal)
      .value("CholmodSimplicial", LinearSolverType::CholmodSimplicial)
      .value("EigenSimplicialLDLT", LinearSolverType::EigenSimplicialLDLT)
      .value("DenseLDLT", LinearSolverType::DenseLDLT)
      .value("BlockCholesky", LinearSolverType::BlockCholesky);
  py::enum_<Ordering>(m, "Ordering")
      .value("Amd", Ordering::Amd)
      .value("BlockAmd", Ordering::BlockAmd)
      .value("Colamd", Ordering::Colamd)
      .value("Metis", Ordering::Metis)
      .value("Nesdis", Ordering::Nesdis)
      .value("Natural", Ordering::Natural);
  py::class_<OptimizerSettings>(m, "OptimizerSettings", "Settings of Gauss-Newton and Levenberg-Marquardt (solvers/optimizer.hpp).")
      .def(py::init<>())
      .def_readwrite("max_iterations", &OptimizerSettings::max_iterations)
      .def_readwrite("relative_cost_tolerance", &OptimizerSettings::relative_cost_tolerance)
      .def_readwrite("step_tolerance", &OptimizerSettings::step_tolerance)
      .def_readwrite("gradient_tolerance", &OptimizerSettings::gradient_tolerance)
      .def_readwrite("linear_solver", &OptimizerSettings::linear_solver)
      .def_readwrite("ordering", &OptimizerSettings::ordering)
      .def_readwrite("check_rank", &OptimizerSettings::check_rank)
      .def_readwrite("initial_lambda", &OptimizerSettings::initial_lambda)
      .def_readwrite("min_lambda", &OptimizerSettings::min_lambda)
      .def_readwrite("max_lambda", &OptimizerSettings::max_lambda)
      .def_readwrite("min_diagonal", &OptimizerSettings::min_diagonal)
      .def_readwrite("max_diagonal", &OptimizerSettings::max_diagonal)
      .def_readwrite("diagonal_scaling", &OptimizerSettings::diagonal_scaling)
      .def_readwrite("verbose", &OptimizerSettings::verbose)
      .def_readwrite("threads", &OptimizerSettings::threads)
      .def_readwrite("divergence_threshold", &OptimizerSettings::divergence_threshold);
  py::class_<IterationSummary>(m, "IterationSummary")
      .def_readonly("iteration", &IterationSummary::iteration)
      .def_readonly("cost", &IterationSummary::cost)
      .def_readonly("trial_cost", &IterationSummary::trial_cost)
      .def_readonly("lambda_", &IterationSummary::lambda)
      .def_readonly("step_norm", &IterationSummary::step_norm)
      .def_readonly("gradient_max_norm", &IterationSummary::gradient_max_norm)
      .def_readonly("accepted", &IterationSummary::accepted)
      .def_readonly("total_s", &IterationSummary::total_s);
  py::class_<OptimizerSummary>(m, "OptimizerSummary", "What an optimiser run did (solvers/optimizer_summary.hpp).")
      .def_readonly("iterations", &OptimizerSummary::iterations)
      .def_readonly("initial_cost", &OptimizerSummary::initial_cost)
      .def_readonly("final_cost", &OptimizerSummary::final_cost)
      .def_property_readonly("termination", [](const OptimizerSummary& s) { return std::string(to_string(s.termination)); })
      .def_readonly("num_variables", &OptimizerSummary::num_variables)
      .def_readonly("num_factors", &OptimizerSummary::num_factors)
      .def_readonly("dimension", &OptimizerSummary::dimension)
      .def_readonly("total_s", &OptimizerSummary::total_s)
      .def_readonly("solver", &OptimizerSummary::solver)
      .def_readonly("message", &OptimizerSummary::message)
      .def("converged", &OptimizerSummary::converged)
      .def("report", &OptimizerSummary::report)
      .def("__repr__", [](const OptimizerSummary& s) { return s.report(); });
  const char* doc =
      "Minimises graph.error over `values`, which it updates in place (the GIL released); returns the summary.\n"
      "Throws canyon.IndeterminateSystemError naming the variables the graph does not determine.";
  m.def("optimize_levenberg_marquardt", &optimize_levenberg_marquardt, py::arg("graph"), py::arg("values"),
        py::arg("settings") = OptimizerSettings(), doc, py::call_guard<py::gil_scoped_release>());
  m.def("optimize_gauss_newton", &optimize_gauss_newton, py::arg("graph"), py::arg("values"),
        py::arg("settings") = OptimizerSettings(), doc, py::call_guard<py::gil_scoped_release>());
}

void bind_marginals(py::module_& m) {
  py::class_<Marginals> c(m, "Marginals",
                          "Marginal covariances of a graph linearised at `values` (sparse inverse of the information\n"
                          "matrix); keeps `values` alive, which must not change structure while it is used.");
  c.def(py::init([](const FactorGraph& g, const Values& v, Ordering o) {
          py::gil_scoped_release nogil;
          return std::make_unique<Marginals>(g, v, o);
        }),
        py::arg("graph"), py::arg("values"), py::arg("ordering") = Ordering::BlockAmd, py::keep_alive<1, 3>());
  for_each_kind([&](auto tag) {
    using V = typename decltype(tag)::Variable;
    c.def("covariance", [](const Marginals& mg, Key<V> k) { return Eigen::MatrixXd(mg.covariance(k)); }, py::arg("key"));
  });
}

}  // namespace

void register_graph(py::module_& m) {
  for_each_kind([&](auto tag) { bind_key<typename decltype(tag)::Variable>(m); });
  m.def(
      "clock_bias_key", [](std::uint64_t epoch, int system) { return clock_bias_key(epoch, static_cast<int>(system_of(system))); },
      py::arg("epoch"), py::arg("system"),
      "The ClockBias key of an epoch and constellation index (0 GPS, 1 GLONASS, 2 Galileo, 3 BeiDou, 4 QZSS,\n"
      "5 SBAS, 6 IRNSS): id = 8·epoch + system, as the methods name them.");
  bind_values(m);
  bind_noise_and_kernels(m);
  bind_graph(m);
  bind_optimizer(m);
  bind_marginals(m);
}

}  // namespace canyon::python
