// SPDX-License-Identifier: MIT
// methods/streaming_options.hpp: the smoother settings `canyon run --stream` gives each smoother.
#include <gtest/gtest.h>

#include <canyon/methods/streaming_options.hpp>

namespace canyon::methods {
namespace {

TEST(StreamingOptions, FixedLagGetsHalfTheThresholdsAndBothTheSkip) {
  StreamingOptions o;
  const IncrementalSmootherSettings inc = smoother_settings(o);
  o.smoother = SmootherKind::FixedLag;
  const IncrementalSmootherSettings fl = smoother_settings(o);
  const RawKey p = position_key(3).raw(), v = velocity_key(3).raw(), b = clock_bias_key(3, 1).raw(),
               d = clock_drift_key(3).raw();
  EXPECT_DOUBLE_EQ(inc.relinearize_threshold_of(p), 0.5);
  EXPECT_DOUBLE_EQ(inc.relinearize_threshold_of(v), 0.05);
  EXPECT_DOUBLE_EQ(inc.relinearize_threshold_of(b), 0.5);
  EXPECT_DOUBLE_EQ(inc.relinearize_threshold_of(d), 0.05);
  for (RawKey k : {p, v, b, d}) EXPECT_DOUBLE_EQ(fl.relinearize_threshold_of(k), 0.5 * inc.relinearize_threshold_of(k));
  EXPECT_EQ(inc.relinearize_skip, 10);
  EXPECT_EQ(fl.relinearize_skip, 10);
  o.relinearize_skip = 1;
  EXPECT_EQ(smoother_settings(o).relinearize_skip, 1);
}

TEST(StreamingOptions, BadValuesAreErrors) {
  StreamingOptions o;
  o.relinearize_skip = 0;
  EXPECT_THROW(smoother_settings(o), Error);
  o = StreamingOptions();
  o.fixed_lag_threshold_scale = 0.0;
  EXPECT_THROW(smoother_settings(o), Error);
  o = StreamingOptions();
  o.iterations_per_update = 0;
  EXPECT_THROW(smoother_settings(o), Error);
}

}  // namespace
}  // namespace canyon::methods
