// SPDX-License-Identifier: MIT
#pragma once
/// \file compiled_pipeline.hpp
/// The whole-method entry points the tests call, from canyon_pipeline (examples/pipeline: the methods
/// compiled once for the tool and the tests), so that a test unit does not compile every method again.

#include <utility>
#include <vector>

#include <pipeline/compiled_pipeline.hpp>  // examples/pipeline (canyon_pipeline)

namespace canyon::test {

using compiled::prepare_input;
using compiled::run_method;

/// methods::run_streaming without the per-epoch callback: the filtered rows and the smoothed track.
struct StreamingRows {
  std::vector<methods::EpochSolution> filtered;
  methods::MethodResult smoothed;
};
inline StreamingRows run_streaming(const methods::MethodInput& in, methods::Method m, const methods::MethodConfig& cfg,
                                   const methods::StreamingOptions& opt) {
  methods::StreamingResult r = compiled::run_streaming(in, m, cfg, opt);
  return {std::move(r.filtered), std::move(r.smoothed)};
}

/// pdr::PdrPipeline().run(log): the PDR track of an IMU log with the default settings.
inline pdr::PdrResult run_pdr(const pdr::ImuLog& log) { return compiled::run_pdr({}, log); }

}  // namespace canyon::test
