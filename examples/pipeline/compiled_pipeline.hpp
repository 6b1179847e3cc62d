// SPDX-License-Identifier: MIT
#pragma once
/// \file compiled_pipeline.hpp
/// canyon's whole-method entry points compiled once, in the static library canyon_pipeline, for the
/// programs of this repository that run them: the `canyon` tool, the test executables and the Python
/// module. canyon is header-only, so every translation unit that includes methods/run_method.hpp or
/// methods/streaming.hpp compiles all the methods, the optimiser and both smoothers again (about 70 s
/// of gcc -O3 for the headers alone, 170 s with the calls). These programs include the headers of the
/// types only and call the functions here; each forwards to the library function of the same name,
/// with the same behaviour. A user's own program includes the library headers directly.

#include <cstddef>
#include <functional>
#include <string>

// headers of the types only: what they define inline is compiled only where it is called
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/spp_settings.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/methods/streaming_options.hpp>
#include <canyon/methods/streaming_result.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

namespace canyon::compiled {

/// methods::run_method: one method over a prepared input.
methods::MethodResult run_method(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg);

/// methods::prepare_input: single-point positioning of every epoch and the PDR displacements.
methods::MethodInput prepare_input(const gnss::ObservationLog& log, const gnss::EphemerisStore& eph,
                                   const gnss::SppSettings& spp, const pdr::PdrTrack* track,
                                   const pdr::ImuSeries* accel = nullptr);

/// Called by run_streaming with each epoch's index and filtered solution as soon as it exists.
using FilteredCallback = std::function<void(std::size_t, const methods::EpochSolution&)>;

/// methods::run_streaming: the method epoch by epoch through a streaming smoother.
methods::StreamingResult run_streaming(const methods::MethodInput& in, methods::Method m,
                                       const methods::MethodConfig& cfg, const methods::StreamingOptions& opt,
                                       const FilteredCallback& on_filtered = {});

/// methods::pdr_heading_refusal: why `m` must not run on `in` (device-relative PDR headings taken as
/// geographic), empty when it may.
std::string pdr_heading_refusal(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg);

/// Why `canyon compare` (the tool's, the Python module's) does not run `m` on `in`: "no IMU data",
/// or pdr_heading_refusal's reason without its "canyon: " prefix (it starts with the method's name);
/// empty when it runs.
inline std::string not_run_reason(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg) {
  if (methods::needs_imu(m) && !in.has_imu()) return "no IMU data";
  const std::string why = compiled::pdr_heading_refusal(m, in, cfg);
  const std::string prefix = "canyon: ";
  return why.compare(0, prefix.size(), prefix) == 0 ? why.substr(prefix.size()) : why;
}

/// pdr::PdrPipeline(settings).run(log): the PDR track of an IMU log.
pdr::PdrResult run_pdr(const pdr::PdrPipeline::Settings& settings, const pdr::ImuLog& log);

}  // namespace canyon::compiled
