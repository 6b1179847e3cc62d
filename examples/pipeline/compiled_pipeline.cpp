// SPDX-License-Identifier: MIT
// The definitions behind compiled_pipeline.hpp: the only translation unit of canyon_pipeline.
#include <pipeline/compiled_pipeline.hpp>

#include <canyon/methods/prepare.hpp>
#include <canyon/methods/run_method.hpp>
#include <canyon/methods/streaming.hpp>

namespace canyon::compiled {

methods::MethodResult run_method(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg) {
  return methods::run_method(m, in, cfg);
}

methods::MethodInput prepare_input(const gnss::ObservationLog& log, const gnss::EphemerisStore& eph,
                                   const gnss::SppSettings& spp, const pdr::PdrTrack* track,
                                   const pdr::ImuSeries* accel) {
  return methods::prepare_input(log, eph, spp, track, accel);
}

methods::StreamingResult run_streaming(const methods::MethodInput& in, methods::Method m,
                                       const methods::MethodConfig& cfg, const methods::StreamingOptions& opt,
                                       const FilteredCallback& on_filtered) {
  return methods::run_streaming(in, m, cfg, opt, on_filtered);
}

std::string pdr_heading_refusal(methods::Method m, const methods::MethodInput& in, const methods::MethodConfig& cfg) {
  return methods::pdr_heading_refusal(m, in, cfg);
}

pdr::PdrResult run_pdr(const pdr::PdrPipeline::Settings& settings, const pdr::ImuLog& log) {
  return pdr::PdrPipeline(settings).run(log);
}

}  // namespace canyon::compiled
