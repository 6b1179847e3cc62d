// SPDX-License-Identifier: MIT
#pragma once
/// \file observation_order.hpp
/// Puts an observation log in time order with one epoch per receiver time and one measurement per
/// satellite and signal, counting what it changed. Phones write whatever they have: GnssLogger
/// repeats Raw lines, concatenated or re-exported logs repeat whole epochs, and buffered writes put
/// an epoch after its successor. The readers keep the file as it is (ObservationLog is in file
/// order); the methods need strictly increasing epochs (methods/prepare.hpp refuses others), so
/// a caller runs sort_and_merge_epochs and reports its counts, as the canyon tool does.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include <canyon/gnss/observation.hpp>

namespace canyon::io {

/// What sort_and_merge_epochs changed (all zero: the log was already in order and free of repeats).
struct EpochOrderReport {
  std::size_t epochs_in = 0;
  std::size_t epochs_out_of_order = 0;   ///< epochs earlier than the epoch before them in the file
  std::size_t duplicate_epochs = 0;      ///< epochs at the time of an earlier one, merged into it
  std::size_t duplicate_measurements = 0;  ///< repeats of a satellite + signal within an epoch, dropped
  /// Source lines of the first out-of-order and the first duplicated epoch (0: none).
  std::size_t first_out_of_order_line = 0, first_duplicate_line = 0;
  bool changed() const noexcept { return epochs_out_of_order + duplicate_epochs + duplicate_measurements > 0; }
};

inline std::string summary(const EpochOrderReport& r) {
  std::string s;
  auto add = [&](std::size_t n, const char* what, std::size_t line) {
    if (!n) return;
    s += (s.empty() ? "" : "; ") + std::to_string(n) + " " + what;
    if (line) s += " (first at line " + std::to_string(line) + ")";
  };
  add(r.epochs_out_of_order, "epoch(s) out of time order, sorted", r.first_out_of_order_line);
  add(r.duplicate_epochs, "repeated epoch(s) merged", r.first_duplicate_line);
  add(r.duplicate_measurements, "repeated measurement(s) of the same satellite and signal dropped (first kept)", 0);
  return s;
}

/// Epochs closer than this (s) are the same receiver epoch (receiver times are ns-exact).
inline constexpr double kSameEpoch_s = 1e-6;

/// Sorts `log` by epoch time (stable), merges epochs at the same time into the first of them and
/// keeps the first measurement of each satellite + signal in an epoch. Arrays parallel to
/// log.signals or log.epochs that the caller keeps (AndroidLog::extras, raw_report.per_epoch) no
/// longer match when the report says changed().
inline EpochOrderReport sort_and_merge_epochs(gnss::ObservationLog& log) {
  EpochOrderReport r;
  const std::size_t n = log.epochs.size();
  r.epochs_in = n;
  bool sorted = true;
  // Out of order: earlier than an epoch before it in the file and not a repeat of one (a repeat
  // is counted as such below). Times keyed in µs from the first epoch.
  std::set<std::int64_t> seen;
  std::int64_t latest = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t key = std::llround((log.epochs[k].time - log.epochs[0].time) / kSameEpoch_s);
    if (k > 0 && !(log.epochs[k].time - log.epochs[k - 1].time > kSameEpoch_s)) sorted = false;
    if (k > 0 && key < latest && !seen.count(key)) {
      ++r.epochs_out_of_order;
      if (!r.first_out_of_order_line) r.first_out_of_order_line = log.epochs[k].source_line;
    }
    seen.insert(key);
    latest = std::max(latest, key);
  }
  // Repeated measurements inside one epoch are checked even when the epochs are in order.
  auto same_signal = [](const gnss::SignalObservation& a, const gnss::SignalObservation& b) {
    return a.sat == b.sat && a.code == b.code;
  };
  if (sorted) {
    bool repeats = false;
    for (std::size_t k = 0; k < n && !repeats; ++k) {
      const gnss::SignalSpan sp = log.signals_of(k);
      for (std::size_t i = 0; i < sp.size() && !repeats; ++i)
        for (std::size_t j = 0; j < i && !repeats; ++j) repeats = same_signal(sp[i], sp[j]);
    }
    if (!repeats) return r;
  }
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return log.epochs[b].time - log.epochs[a].time > kSameEpoch_s; });
  gnss::ObservationLog out;
  out.events = std::move(log.events);
  out.epochs.reserve(n);
  out.signals.reserve(log.signals.size());
  for (std::size_t i = 0; i < n; ++i) {
    const gnss::ObsEpoch& e = log.epochs[order[i]];
    const bool same = !out.epochs.empty() && std::fabs(e.time - out.epochs.back().time) <= kSameEpoch_s;
    if (same) {
      ++r.duplicate_epochs;
      if (!r.first_duplicate_line) r.first_duplicate_line = e.source_line;
    } else {
      out.begin_epoch(e);
    }
    const std::size_t first = out.epochs.back().first;
    for (const gnss::SignalObservation& s : log.signals_of(order[i])) {
      bool seen = false;
      for (std::size_t j = first; j < out.signals.size() && !seen; ++j) seen = same_signal(out.signals[j], s);
      if (seen) ++r.duplicate_measurements;
      else out.add(s);
    }
  }
  log = std::move(out);
  return r;
}

}  // namespace canyon::io
