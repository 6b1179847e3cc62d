// SPDX-License-Identifier: MIT
#pragma once
/// \file factors.hpp
/// Umbrella header of the paper's factors (the layer that joins the engine to the GNSS and PDR
/// models), with the engine they are solved by. Component canyon::factors.

#include <cstddef>

#include <canyon/engine.hpp>
#include <canyon/factors/doppler_factor.hpp>
#include <canyon/factors/motion_factors.hpp>
#include <canyon/factors/pdr_calibration_factor.hpp>
#include <canyon/factors/pseudorange_factor.hpp>
#include <canyon/factors/tdcp_factor.hpp>
#include <canyon/factors/variables.hpp>

namespace canyon {

/// A compile-time list of factor types (no values), for code that runs once per type.
template <class... Fs>
struct FactorTypeList {
  static constexpr std::size_t size = sizeof...(Fs);
};

/// Every factor type that factors/*.hpp defines. The typed Jacobian suite (tests/factors) runs its
/// checks over this list, so a factor listed here is tested by being listed; the suite also scans
/// the headers of include/canyon and fails when a factor class there is missing from it.
using PaperFactorTypes = FactorTypeList<PseudorangeFactor, DopplerFactor, DopplerVelocityFactor, PdrFactor,
                                        CalibratedPdrFactor, ConstantVelocityFactor, SmoothnessFactor,
                                        ClockBiasFactor, TdcpFactor>;

}  // namespace canyon
