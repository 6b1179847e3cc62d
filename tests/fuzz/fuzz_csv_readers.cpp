// SPDX-License-Identifier: MIT
/// \file fuzz_csv_readers.cpp
/// Fuzz target: the other CSV readers, chosen by the first byte of the input (the rest is the file):
/// '0' GSDC 2021 *_derived.csv, '1' GSDC device_imu.csv, '2' canyon's plain IMU CSV, '3' the
/// walk-imu-rtk imu_*.csv, '4' truth files (io/truth.hpp read_truth: GSDC 2021/2022, canyon's own);
/// 'S' a smartLoc input file (io/smartloc.hpp), whose report must hold what it dropped.
#include <canyon/io/gsdc.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/smartloc.hpp>
#include <canyon/io/truth.hpp>

#include "fuzz_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (data[0] == 'S') {
    return canyon::fuzz::run(data + 1, size - 1, [](const std::string& text) {
      const auto in = canyon::io::parse_smartloc_input(canyon::fuzz::kInputName, text);
      const auto& r = in.report;
      if (in.pseudoranges.size() + r.skipped_non_finite_records > r.pseudorange_records)
        canyon::fuzz::violation("smartLoc: more pseudoranges than records", canyon::io::summary(in));
      if (r.truncation && r.truncation->message.rfind(canyon::fuzz::kInputName + ":", 0) != 0)
        canyon::fuzz::violation("smartLoc: truncation notice does not name the file", r.truncation->message);
      std::size_t n = 0;
      for (const auto& e : in.epochs) n += e.count;
      if (n != in.pseudoranges.size()) canyon::fuzz::violation("smartLoc: epochs do not cover the pseudoranges", canyon::io::summary(in));
    });
  }
  const int which = data[0] % 5;
  return canyon::fuzz::run(data + 1, size - 1, [which](const std::string& text) {
    namespace io = canyon::io;
    const std::string& name = canyon::fuzz::kInputName;
    if (which == 3) {
      (void)io::parse_walk_imu_csv(text, name);
      return;
    }
    io::CsvReader csv(name, text);
    if (which == 0) (void)io::read_gsdc2021_derived(csv);
    if (which == 1) (void)io::read_gsdc_device_imu(csv);
    if (which == 2) (void)io::read_plain_imu_csv(csv);
    if (which == 4) (void)io::read_truth(csv);
  });
}
