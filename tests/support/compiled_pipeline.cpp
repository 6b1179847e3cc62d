// SPDX-License-Identifier: MIT
// The definitions behind compiled_pipeline.hpp, compiled once for the tests that link
// canyon_test_pipeline.
#include "compiled_pipeline.hpp"

#include "canyon/methods/prepare.hpp"
#include "canyon/methods/run_method.hpp"
#include "canyon/pdr/pdr_pipeline.hpp"

namespace canyon::test {

methods::MethodResult run_method(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg) {
  return methods::run_method(m, in, cfg);
}

methods::MethodInput prepare_input(const gnss::ObservationLog& log, const gnss::EphemerisStore& eph,
                                   const gnss::SppSettings& spp, const pdr::PdrTrack* track,
                                   const pdr::ImuSeries* accel) {
  return methods::prepare_input(log, eph, spp, track, accel);
}

pdr::PdrResult run_pdr(const pdr::ImuLog& log) { return pdr::PdrPipeline().run(log); }

}  // namespace canyon::test
