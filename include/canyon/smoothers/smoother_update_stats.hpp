// SPDX-License-Identifier: MIT
#pragma once
/// \file smoother_update_stats.hpp
/// What one update of a streaming smoother did (IncrementalSmoother, FixedLagSmoother), in a header of
/// its own so that results that carry it (methods::StreamingResult) do not need the smoothers.

#include <cstddef>

namespace canyon {

/// What one update did.
struct SmootherUpdateStats {
  std::size_t variables_added = 0;
  std::size_t factors_added = 0;
  std::size_t variables_relinearized = 0;
  std::size_t factors_relinearized = 0;
  std::size_t nodes_reassembled = 0;     ///< nodes whose blocks of H were re-assembled from scratch
  std::size_t rows_refactored = 0;       ///< nodes whose row of L was recomputed
  std::size_t nodes_back_substituted = 0;
  std::size_t variables_marginalized = 0;
};

}  // namespace canyon
