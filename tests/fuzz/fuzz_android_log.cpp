// SPDX-License-Identifier: MIT
/// \file fuzz_android_log.cpp
/// Fuzz target: Android GnssLogger text logs (io/android_gnss_logger.hpp, parse_android_gnss_log),
/// strict and with skip_malformed_rows (which must then not throw for a bad row). The report must
/// account for every Raw row and epoch: one per-epoch count per epoch, one extra per measurement,
/// each row stored or counted by reason, each epoch without a clock timed or dropped.
#include <canyon/io/android_gnss_logger.hpp>

#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return canyon::fuzz::run(data, size, [](const std::string& text) {
    canyon::io::AndroidLogOptions o;
    o.skip_malformed_rows = !text.empty() && (static_cast<unsigned char>(text.back()) & 1u);
    const auto a = canyon::io::parse_android_gnss_log(text, canyon::fuzz::kInputName, o);
    const auto& r = a.raw_report;
    using canyon::io::AndroidReject;
    auto fail = [&](const char* what) { canyon::fuzz::violation(what, canyon::io::summary(r)); };
    if (r.per_epoch.size() != a.log.epochs.size()) fail("per-epoch counts not parallel to the epochs");
    if (a.log.signals.size() != r.measurements || a.extras.size() != r.measurements) fail("measurements miscounted");
    if (r.epochs_without_clock != r.epochs_without_clock_timed + r.epochs_without_clock_dropped)
      fail("epochs without clock neither timed nor dropped");
    const auto not_stored = r.total[static_cast<int>(AndroidReject::kNoReceiverClock)] +
                            r.total[static_cast<int>(AndroidReject::kUnknownConstellation)] +
                            r.total[static_cast<int>(AndroidReject::kUnknownSatellite)];
    if (a.malformed_rows.empty() && r.measurements + not_stored != r.raw_rows) fail("a Raw row neither stored nor counted");
    for (std::size_t e = 1; e < a.log.epochs.size(); ++e)
      if (a.log.epochs[e].first < a.log.epochs[e - 1].first + a.log.epochs[e - 1].count) fail("epochs overlap");
  });
}
