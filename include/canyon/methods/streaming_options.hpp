// SPDX-License-Identifier: MIT
#pragma once
/// \file streaming_options.hpp
/// The options of the streaming methods (methods/streaming.hpp, `canyon run --stream`) and the
/// smoother settings they give: per-kind relinearisation thresholds for the GNSS state, Gauss-Newton
/// passes per epoch, the wildfire threshold. Kept apart from streaming.hpp so that the smoother
/// benchmarks (benchmarks/smoother_bench.cpp) time the settings the tool runs without compiling the
/// methods.

#include <string>

#include <canyon/factors/variables.hpp>
#include <canyon/smoothers/incremental_smoother.hpp>
#include <canyon/util/error.hpp>

namespace canyon::methods {

enum class SmootherKind { Incremental, FixedLag };

inline SmootherKind parse_smoother(const std::string& s) {
  if (s == "incremental") return SmootherKind::Incremental;
  if (s == "fixed-lag") return SmootherKind::FixedLag;
  throw Error("canyon: unknown smoother '" + s + "' (expected incremental or fixed-lag)");
}

struct StreamingOptions {
  SmootherKind smoother = SmootherKind::Incremental;
  double lag_s = 10.0;  ///< FixedLagSmoother window
  double position_threshold_m = 0.5;
  double velocity_threshold_mps = 0.05;
  double clock_threshold_m = 0.5;
  double drift_threshold_mps = 0.05;
  int iterations_per_update = IncrementalSmootherSettings{}.iterations_per_update;  ///< Gauss-Newton passes per epoch
  /// Past epochs are checked for relinearisation every this many updates (the newest at every one).
  int relinearize_skip = IncrementalSmootherSettings{}.relinearize_skip;
  /// The fixed-lag smoother's thresholds are the ones above times this: its priors freeze the
  /// estimates of the variables that leave, which must be the more converged (FixedLagSmootherSettings).
  double fixed_lag_threshold_scale = 0.5;
  /// Back-substitution stops where Δ changes by less than this fraction of each variable's
  /// threshold above (IncrementalSmootherSettings::wildfire_threshold): a tenth, 5 cm and 5 mm/s,
  /// instead of the library's hundredth. The epoch just added is exact either way (it is solved
  /// first), estimate() and finish() solve in full and the fixed-lag smoother solves exactly before
  /// it marginalises, so what the fraction changes is how soon an older epoch that keeps moving is
  /// found past its threshold. On the benchmark's 10 Hz hour the median update took 137 µs at the
  /// earlier 1 cm (a hundredth for position, a fifth for velocity), 61.5 µs now, and the final
  /// cost was the same to 1e-4 % (docs/benchmarks.md).
  double wildfire_threshold = 0.1;
  /// The final relinearisation (IncrementalSmoother::finish): thresholds × this, at most this many rounds.
  double finish_threshold_factor = IncrementalSmootherSettings{}.finish_threshold_factor;
  int finish_max_rounds = IncrementalSmootherSettings{}.finish_max_rounds;
  /// Incremental only: after this many updates (or the whole input, if shorter) the smoother sets
  /// aside and faults in the room for the rest of the input (IncrementalSmoother::reserve): by then
  /// the mean update is a fair guide to the sizes (after one it undershot the hour-long 10 Hz
  /// stream's pseudorange store by a third).
  int reserve_after_updates = 100;
  /// Incremental only: also solve the smoother's final graph in batch with LM from the same initial
  /// values and report the largest position difference (StreamingResult::batch_max_difference_m).
  bool check_batch = false;
};

/// The IncrementalSmoother settings of the options (also FixedLagSmootherSettings::incremental).
inline IncrementalSmootherSettings smoother_settings(const StreamingOptions& opt) {
  IncrementalSmootherSettings is;
  if (!(opt.fixed_lag_threshold_scale > 0.0)) throw Error("canyon: the fixed-lag threshold scale must be > 0");
  const double scale = opt.smoother == SmootherKind::FixedLag ? opt.fixed_lag_threshold_scale : 1.0;
  is.set_relinearize_threshold<Position>(scale * opt.position_threshold_m);
  is.set_relinearize_threshold<Velocity>(scale * opt.velocity_threshold_mps);
  is.set_relinearize_threshold<ClockBias>(scale * opt.clock_threshold_m);
  is.set_relinearize_threshold<ClockDrift>(scale * opt.drift_threshold_mps);
  if (opt.iterations_per_update < 1) throw Error("canyon: iterations per update must be >= 1");
  is.iterations_per_update = opt.iterations_per_update;
  if (opt.relinearize_skip < 1) throw Error("canyon: the relinearisation skip must be >= 1");
  is.relinearize_skip = opt.relinearize_skip;
  if (!(opt.wildfire_threshold >= 0.0)) throw Error("canyon: the wildfire threshold must be >= 0");
  is.wildfire_threshold = opt.wildfire_threshold;
  return is;
}

}  // namespace canyon::methods
