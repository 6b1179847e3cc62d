// SPDX-License-Identifier: MIT
// The definitions behind compiled_pipeline.hpp, compiled once for the tests that link
// canyon_test_pipeline.
#include "compiled_pipeline.hpp"

#include <canyon/methods/prepare.hpp>
#include <canyon/methods/run_method.hpp>
#include <canyon/methods/streaming.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>

namespace canyon::test {

methods::MethodResult run_method(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg) {
  return methods::run_method(m, in, cfg);
}

methods::MethodInput prepare_input(const gnss::ObservationLog& log, const gnss::EphemerisStore& eph,
                                   const gnss::SppSettings& spp, const pdr::PdrTrack* track,
                                   const pdr::ImuSeries* accel) {
  return methods::prepare_input(log, eph, spp, track, accel);
}

StreamingRows run_streaming(const methods::MethodInput& in, methods::Method m, const methods::MethodConfig& cfg,
                            const methods::StreamingOptions& opt) {
  methods::StreamingResult r = methods::run_streaming(in, m, cfg, opt);
  return {std::move(r.filtered), std::move(r.smoothed)};
}

pdr::PdrResult run_pdr(const pdr::ImuLog& log) { return pdr::PdrPipeline().run(log); }

}  // namespace canyon::test
