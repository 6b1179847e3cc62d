// SPDX-License-Identifier: MIT
#pragma once
/// \file compiled_pipeline.hpp
/// The whole-method entry points of canyon, compiled once (compiled_pipeline.cpp, the library
/// canyon_test_pipeline) for the test executables that run them: canyon is header-only, so every
/// translation unit that calls methods::run_method or methods::prepare_input compiles all eight
/// methods, SPP and the optimiser again at -O3 (about 100 s of gcc each). The test units include
/// only the headers of the types and call these. Same behaviour: each forwards to the function of
/// the same name.

// headers for the types only: what they define inline is compiled only where it is called
#include <canyon/gnss/ephemeris_store.hpp>
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/spp.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/methods/streaming_options.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

namespace canyon::test {

/// methods::run_method.
methods::MethodResult run_method(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg);
/// methods::prepare_input.
methods::MethodInput prepare_input(const gnss::ObservationLog& log, const gnss::EphemerisStore& eph,
                                   const gnss::SppSettings& spp, const pdr::PdrTrack* track,
                                   const pdr::ImuSeries* accel = nullptr);
/// methods::run_streaming (without the per-epoch callback): the filtered rows and the smoothed track.
struct StreamingRows {
  std::vector<methods::EpochSolution> filtered;
  methods::MethodResult smoothed;
};
StreamingRows run_streaming(const methods::MethodInput& in, methods::Method m, const methods::MethodConfig& cfg,
                            const methods::StreamingOptions& opt);
/// pdr::PdrPipeline().run(log): the PDR track of an IMU log with the default settings.
pdr::PdrResult run_pdr(const pdr::ImuLog& log);

}  // namespace canyon::test
