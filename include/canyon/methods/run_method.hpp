// SPDX-License-Identifier: MIT
#pragma once
/// \file run_method.hpp
/// One entry point for every method by its name. Every method applies the integrity checks
/// (integrity.hpp): a row failing one is `suspect`, MethodResult::integrity counts them.

#include <canyon/methods/baselines.hpp>
#include <canyon/methods/ekf_pdr.hpp>
#include <canyon/methods/fgo.hpp>

namespace canyon::methods {

inline MethodResult run_method(Method m, const MethodInput& in, const MethodConfig& cfg) {
  switch (m) {
    case Method::WLS: return run_wls(in, cfg);
    case Method::PDR: return run_pdr_only(in, cfg);
    case Method::EKF_PDR:
      if (!in.has_imu()) throw Error("canyon: EKF-PDR needs IMU data (--imu or a log with accelerometer records)");
      return run_ekf_pdr(in, cfg);
    default: return run_fgo(in, m, cfg);
  }
}

}  // namespace canyon::methods
