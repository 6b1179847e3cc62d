// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/obs_file.hpp
/// What the RINEX observation reader (io/rinex_obs.hpp) returns: the header, the counts of what was
/// read and skipped, the file (header + gnss::ObservationLog + counts), and the reader's options.

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/read_report.hpp>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace canyon::io {

/// One observation type of the header: its code ("C1C"; RINEX 2 types are stored as read, "P2")
/// and where it goes.
struct RinexObsType {
  std::string code;            ///< as written in the header ("C1C", or RINEX 2 "L1")
  char kind = '?';             ///< 'C' (also RINEX 2 'P'), 'L', 'D', 'S', 'X', 'I'
  gnss::SignalCode signal{};   ///< RINEX 3 signal this value belongs to
  double scale = 1.0;          ///< SYS / SCALE FACTOR (values are divided by it)
};

/// Header of a RINEX observation file (fields absent from the file keep their defaults).
struct RinexObsHeader {
  double version = 0.0;
  char file_type = 'O';
  char satellite_system = 'G';  ///< col 41 of RINEX VERSION / TYPE ('M' mixed; blank = 'G')
  std::string program, run_by, date;
  std::string marker_name, marker_number, marker_type, observer, agency;
  std::string receiver_number, receiver_type, receiver_version, antenna_number, antenna_type;
  std::optional<Eigen::Vector3d> approx_position_ecef_m;  ///< absent or all-zero -> nullopt
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();
  double interval_s = std::numeric_limits<double>::quiet_NaN();
  std::string time_system = "GPS";  ///< of the epoch times: GPS, GLO (UTC), GAL, BDT, QZS, IRN
  std::optional<gnss::GpsTime> time_of_first_obs, time_of_last_obs;
  std::optional<int> leap_seconds;
  std::string signal_strength_unit;
  /// RCV CLOCK OFFS APPL: 1 if epoch times, code and phase were corrected by the receiver clock
  /// offset written in the epoch lines, 0 if not, nullopt if the header does not say.
  std::optional<int> receiver_clock_offset_applied;
  /// Observation types per system (index = gnss::System). RINEX 2: the same list for every system.
  std::array<std::vector<RinexObsType>, gnss::kNumSystems> obs_types;
  /// RINEX 2 `# / TYPES OF OBSERV` as written (empty for RINEX 3).
  std::vector<std::string> rinex2_obs_types;
  /// GLONASS FDMA channel per slot 1..32 (index = slot), gnss::kNoGlonassChannel where unknown.
  std::array<int, 33> glonass_channel;
  std::vector<std::string> comments;
  std::size_t end_of_header_line = 0;

  RinexObsHeader() { glonass_channel.fill(gnss::kNoGlonassChannel); }
};

/// What the reader saw and skipped. Nothing is dropped without being counted here.
struct RinexObsCounts {
  std::size_t epochs = 0;         ///< epochs with flag 0 or 1 stored in log.epochs
  std::size_t measurements = 0;   ///< SignalObservation elements stored
  std::size_t satellite_records = 0;
  std::array<std::size_t, 7> epoch_flags{};   ///< epoch lines per flag 0..6
  std::size_t header_records_in_body = 0;     ///< flag-4 records applied to the header
  std::size_t skipped_unknown_system = 0;     ///< satellite records of an unknown system letter
  std::size_t skipped_invalid_satellite = 0;  ///< e.g. "R45", "G00"
  std::size_t skipped_system_without_types = 0;  ///< system with no observation types in the header
  std::size_t unsupported_values = 0;         ///< non-blank X/I (or unknown) observation values not stored
  std::size_t empty_satellite_records = 0;    ///< records with every value blank
  std::size_t unknown_header_labels = 0;      ///< header lines with labels this reader does not use
  /// Values written as "nan"/"inf" (or overflowing) per observable kind; not stored (as if blank).
  NonFiniteCount non_finite_pseudorange, non_finite_phase, non_finite_doppler, non_finite_cn0;
  /// Set when the file ends inside its last epoch (or event): that epoch is dropped, every epoch
  /// before it kept. A record malformed before the end of the file is still a ParseError.
  std::optional<Truncation> truncation;
};

/// One line: "epochs 2880, measurements 74112, satellite records 30121" and every non-zero count of
/// what was skipped, e.g. "; non-finite pseudoranges 3 (first at line 120)"; "; last epoch dropped
/// (file cut at line 3385)" when the file was cut.
inline std::string summary(const RinexObsCounts& n) {
  std::string s = "epochs " + std::to_string(n.epochs) + ", measurements " + std::to_string(n.measurements) +
                  ", satellite records " + std::to_string(n.satellite_records);
  auto add = [&](std::size_t v, const char* label) {
    if (v) s += std::string("; ") + label + " " + std::to_string(v);
  };
  add(n.skipped_unknown_system, "skipped records of unknown systems");
  add(n.skipped_invalid_satellite, "skipped records of invalid satellites");
  add(n.skipped_system_without_types, "skipped records of systems without observation types");
  add(n.unsupported_values, "unsupported values");
  add(n.empty_satellite_records, "empty satellite records");
  n.non_finite_pseudorange.append_to(s, "non-finite pseudoranges");
  n.non_finite_phase.append_to(s, "non-finite carrier phases");
  n.non_finite_doppler.append_to(s, "non-finite Dopplers");
  n.non_finite_cn0.append_to(s, "non-finite signal strengths");
  if (n.truncation) s += "; last epoch dropped (file cut at line " + std::to_string(n.truncation->line) + ")";
  return s;
}

/// A RINEX observation file read whole.
struct RinexObsFile {
  RinexObsHeader header;
  gnss::ObservationLog log;
  RinexObsCounts counts;
};

/// Options of the RINEX observation reader.
struct RinexObsOptions {
  /// Keep satellite records whose values are all blank as measurements with every field NaN
  /// (default: skip and count them in `empty_satellite_records`).
  bool keep_empty_records = false;
};

}  // namespace canyon::io
