// SPDX-License-Identifier: MIT
#pragma once
/// \file rinex/obs_body.hpp
/// Body of a RINEX 2/3 observation file (internal to io/rinex_obs.hpp): epochs, events (flags 2-5,
/// header records applied), cycle-slip records (flag 6) and satellite records into the
/// ObservationLog, one SignalObservation per satellite and signal. The version-specific line layouts
/// are in obs_body_v2.hpp and obs_body_v3.hpp. A file that ends inside its last epoch or event keeps
/// every epoch before it; the incomplete one is dropped and reported in RinexObsCounts::truncation.

#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/read_report.hpp>
#include <canyon/io/rinex/detail/obs_fields.hpp>
#include <canyon/io/rinex/obs_body_v2.hpp>
#include <canyon/io/rinex/obs_body_v3.hpp>
#include <canyon/io/rinex/obs_file.hpp>
#include <canyon/io/rinex/obs_header.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace canyon::detail {

inline int kind_slot(char kind) {
  switch (kind) {
    case 'C': return 0;
    case 'L': return 1;
    case 'D': return 2;
    case 'S': return 3;
    default: return -1;
  }
}

/// Per system: the distinct signals and, per observation type, which signal/slot it fills.
struct SystemLayout {
  std::vector<gnss::SignalCode> signals;
  std::vector<int> type_signal;  ///< per obs type: index into signals, -1 if not stored
  std::vector<int> type_slot;    ///< per obs type: 0 code, 1 phase, 2 Doppler, 3 strength, -1 other
  std::vector<double> type_scale;
};

inline SystemLayout make_layout(const std::vector<io::RinexObsType>& types) {
  SystemLayout L;
  for (const auto& t : types) {
    const int slot = kind_slot(t.kind);
    int sig = -1;
    if (slot >= 0 && t.signal.known()) {
      for (std::size_t j = 0; j < L.signals.size(); ++j)
        if (L.signals[j] == t.signal) sig = static_cast<int>(j);
      if (sig < 0) {
        L.signals.push_back(t.signal);
        sig = static_cast<int>(L.signals.size()) - 1;
      }
    }
    L.type_signal.push_back(sig);
    L.type_slot.push_back(sig >= 0 ? slot : -1);
    L.type_scale.push_back(t.scale);
  }
  return L;
}

/// Fast fixed-format field parse: F14.3-style number or blank. Returns false if not a number.
inline bool parse_fixed(std::string_view s, double& out, bool& blank) {
  std::size_t b = 0, e = s.size();
  while (b < e && s[b] == ' ') ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\r')) --e;
  if (b == e) {
    blank = true;
    return true;
  }
  blank = false;
  return io::parse_double(s.substr(b, e - b), out);
}


/// Reads the body of one file after its header, into the file's log and counts.
class RinexObsBodyReader {
 public:
  RinexObsBodyReader(const RinexObsFields& p, io::LineReader& lines, RinexObsHeaderReader& header,
                     io::RinexObsFile& out, const io::RinexObsOptions& options)
      : p_(p), lines_(lines), header_(header), out_(out), H(out.header), N(out.counts), options_(options),
        v3_(out.header.version >= 3.0), lay_(v3_ ? kRinex3Body : kRinex2Body) {
    rebuild_layouts();
  }

  /// Reads every epoch and event to the end of the file (or to the epoch it ends inside).
  void read() {
    const std::string_view text = lines_.text();
    out_.log.epochs.reserve(text.size() / 1500 + 16);
    out_.log.signals.reserve(text.size() / 60 + 16);
    terminated_ = io::ends_with_line_terminator(text);
    while (lines_.next(ln_)) {
      const std::string_view l = ln_.text;
      if (io::is_blank(l)) continue;  // tolerated (some writers end with blank lines)
      const std::size_t eline = ln_.number;
      // Everything this epoch adds is undone if the file ends inside it.
      const std::size_t epochs_before = out_.log.epochs.size(), signals_before = out_.log.signals.size(),
                        events_before = out_.log.events.size();
      const io::RinexObsCounts counts_before = N;
      const std::string_view epoch_time_text = rinex_epoch_time_text(l, lay_.epoch);
      bool is_event = false;
      auto drop_epoch = [&](const std::string& what) {
        out_.log.epochs.resize(epochs_before);
        out_.log.signals.resize(signals_before);
        out_.log.events.resize(events_before);
        N = counts_before;
        const char* item = is_event ? "event" : "epoch";
        N.truncation = io::make_truncation(p_.name(), eline,
                                           std::string("file ends inside the ") + item + " at line " +
                                               std::to_string(eline) + " (" + std::string(epoch_time_text) +
                                               "): " + what + "; that " + item + " dropped");
      };
      try {
        read_epoch(l, eline, is_event);
      } catch (const RinexCutShort& c) {
        drop_epoch(c.what);
        break;
      } catch (const ParseError& e) {
        if (!is_cut_line(e.line())) throw;
        drop_epoch("its last line " + std::to_string(e.line()) + " is cut short (" +
                   io::without_location(e.what(), p_.name(), e.line()) + ")");
        break;
      }
    }
  }

 private:
  /// One epoch or event starting at the line `l` (number `eline`).
  void read_epoch(std::string_view l, std::size_t eline, bool& is_event) {
    const RinexEpochLine el = read_rinex_epoch_line(p_, l, eline, H.time_system, lay_.epoch);
    const int flag = el.flag, nsat = el.nsat;
    if (flag < 0 || flag > 6) p_.fail(eline, "epoch flag", "epoch flag must be 0..6");
    if (nsat < 0) p_.fail(eline, "number of satellites", "negative count");
    ++N.epoch_flags[flag];
    if (flag >= 2 && flag <= 5) {
      is_event = true;
      read_event(el, eline);
      return;
    }
    if (!el.time) p_.fail(eline, "epoch", "observation epoch without a time");
    // Satellite ids (RINEX 2: from the epoch line and its continuation lines).
    satlist_.clear();
    if (!v3_) read_rinex2_satellite_list(p_, lines_, ln_, l, nsat, satlist_);
    if (flag == 6) {
      is_event = true;
      read_cycle_slips(el, eline);
      return;
    }
    gnss::ObsEpoch e;
    e.time = *el.time;
    e.flag = static_cast<std::uint8_t>(flag);
    e.receiver_clock_offset_s = el.clock_offset_s;
    e.source_line = eline;
    out_.log.begin_epoch(e);
    ++N.epochs;
    bool last_is_record = false;  // the last line read is an observation record line
    auto emit = [&](std::string_view sat_text, std::size_t lineno, const std::vector<std::string_view>& obs_lines) {
      emit_satellite(sat_text, lineno, obs_lines);
    };
    if (v3_) read_rinex3_records(p_, lines_, ln_, nsat, obs_lines_, last_is_record, emit);
    else read_rinex2_records(lines_, ln_, H, nsat, satlist_, obs_lines_, last_is_record, emit);
    // A last line without terminator that ends inside a value (or an epoch line cut before its
    // satellite count) is a cut, not a short record: its values would be wrong.
    if (is_cut_line(ln_.number)) {
      if (last_is_record && record_line_cut_short(ln_.text))
        throw RinexCutShort{"its last line " + std::to_string(ln_.number) + " is cut short"};
      if (!last_is_record && rtrimmed_size(ln_.text) < lay_.epoch_line_min)
        throw RinexCutShort{"the epoch line is cut short"};
    }
  }

  /// Event (flags 2-5): nsat special records follow, kept verbatim; flag-3/4 header records are
  /// applied to the header (a new list of observation types rebuilds the layouts).
  void read_event(const RinexEpochLine& el, std::size_t eline) {
    gnss::ObsEvent ev;
    ev.time = el.time;
    ev.flag = static_cast<std::uint8_t>(el.flag);
    ev.source_line = eline;
    bool header_changed = false;
    for (int i = 0; i < el.nsat; ++i) {
      if (!lines_.next(ln_))
        throw RinexCutShort{std::to_string(i) + " of " + std::to_string(el.nsat) + " event records"};
      ev.records.emplace_back(ln_.text);
      if (el.flag == 4 || el.flag == 3) {
        const std::string_view label = io::trim(io::column_slice(ln_.text, 60, 20));
        if (!label.empty() && label != "COMMENT") header_changed = true;
        (void)header_.line(ln_.text, ln_.number);
        ++N.header_records_in_body;
      }
    }
    if (header_.type_list_pending())
      p_.fail(eline, "OBS TYPES", "observation type list not completed in the header records of the event");
    if (header_changed) rebuild_layouts();
    out_.log.events.push_back(std::move(ev));
  }

  /// Cycle-slip records (flag 6): same layout as observations; kept verbatim, not used as measurements.
  void read_cycle_slips(const RinexEpochLine& el, std::size_t eline) {
    gnss::ObsEvent ev;
    ev.time = el.time;
    ev.flag = 6;
    ev.source_line = eline;
    for (int i = 0; i < el.nsat; ++i) {
      const int nl = v3_ ? 1 : rinex2_cycle_slip_lines(satlist_[i], H);
      for (int k = 0; k < nl; ++k) {
        if (!lines_.next(ln_))
          throw RinexCutShort{std::to_string(i) + " of " + std::to_string(el.nsat) + " cycle-slip records"};
        ev.records.emplace_back(ln_.text);
      }
    }
    out_.log.events.push_back(std::move(ev));
  }

  /// Parses the values of one satellite record (its lines gathered in `obs_lines`, the first at
  /// `lineno`) and appends one SignalObservation per signal that has a value.
  void emit_satellite(std::string_view sat_text, std::size_t lineno, const std::vector<std::string_view>& obs_lines) {
    using gnss::System;
    ++N.satellite_records;
    std::optional<System> sys;
    const char sc = sat_text.empty() ? ' ' : sat_text[0];
    if (sc == ' ') sys = System::GPS;  // RINEX 2: blank = GPS
    else sys = gnss::system_from_char(sc);
    if (!sys) {
      ++N.skipped_unknown_system;
      return;
    }
    const auto id = gnss::parse_sat_id(sat_text, System::GPS);
    if (!id) {
      ++N.skipped_invalid_satellite;
      return;
    }
    const SystemLayout& L = layout_[static_cast<int>(*sys)];
    if (L.type_signal.empty()) {
      ++N.skipped_system_without_types;
      return;
    }
    if (!read_values(*sys, *id, L, lineno, obs_lines) && !options_.keep_empty_records) {
      ++N.empty_satellite_records;
      return;
    }
    add_signals(*sys, *id, L);
  }

  /// Values, LLI and SSI of every type of the record into vals_/llis_/ssis_ (NaN where blank,
  /// unsupported or not finite; the last two counted). Returns whether any value was stored.
  bool read_values(gnss::System sys, const gnss::SatId& id, const SystemLayout& L, std::size_t lineno,
                   const std::vector<std::string_view>& obs_lines) {
    const std::size_t ntypes = L.type_signal.size();
    vals_.assign(ntypes, std::numeric_limits<double>::quiet_NaN());
    llis_.assign(ntypes, 0);
    ssis_.assign(ntypes, 0);
    auto digit = [](std::string_view c) {
      return (!c.empty() && c[0] >= '0' && c[0] <= '9') ? static_cast<std::uint8_t>(c[0] - '0') : std::uint8_t{0};
    };
    bool any = false;
    for (std::size_t i = 0; i < ntypes; ++i) {
      std::size_t off = 0, lno = lineno;
      const std::string_view src =
          v3_ ? rinex3_value_line(obs_lines, i, off) : rinex2_value_line(p_, obs_lines, i, lineno, off, lno);
      const std::string_view f = io::column_slice(src, off, 14);
      double v = 0;
      bool blank = true;
      if (!parse_fixed(f, v, blank))
        throw ParseError(p_.name(), lno,
                         (v3_ ? H.obs_types[static_cast<int>(sys)][i].code : H.rinex2_obs_types[i]) + " of " +
                             id.to_string(),
                         "not a number: '" + std::string(io::trim(f)) + "'");
      const std::uint8_t lli = digit(io::column_slice(src, off + 14, 1)), ssi = digit(io::column_slice(src, off + 15, 1));
      if (blank) continue;
      if (L.type_signal[i] < 0) {
        ++N.unsupported_values;
        continue;
      }
      if (!std::isfinite(v / L.type_scale[i])) {
        switch (L.type_slot[i]) {
          case 0: N.non_finite_pseudorange.add(lno); break;
          case 1: N.non_finite_phase.add(lno); break;
          case 2: N.non_finite_doppler.add(lno); break;
          default: N.non_finite_cn0.add(lno); break;
        }
        continue;
      }
      vals_[i] = v / L.type_scale[i];
      llis_[i] = lli;
      ssis_[i] = ssi;
      any = true;
    }
    return any;
  }

  /// One SignalObservation per signal of the layout from vals_/llis_/ssis_ (signals without a value
  /// skipped unless keep_empty_records).
  void add_signals(gnss::System sys, const gnss::SatId& id, const SystemLayout& L) {
    const int glo_k = sys == gnss::System::GLONASS && id.prn <= 32 ? H.glonass_channel[id.prn] : gnss::kNoGlonassChannel;
    for (std::size_t j = 0; j < L.signals.size(); ++j) {
      gnss::SignalObservation o;
      o.sat = id;
      o.code = L.signals[j];
      o.glonass_channel = static_cast<std::int16_t>(glo_k);
      o.carrier_frequency_hz = gnss::carrier_frequency_hz(sys, o.code.band, glo_k);
      if (!v3_) o.flags |= gnss::kObsFromRinex2;
      bool has = false;
      for (std::size_t i = 0; i < L.type_signal.size(); ++i) {
        if (L.type_signal[i] != static_cast<int>(j) || std::isnan(vals_[i])) continue;
        has = true;
        const int slot = L.type_slot[i];
        o.lli[slot] = llis_[i];
        o.ssi[slot] = ssis_[i];
        switch (slot) {
          case 0: o.pseudorange_m = vals_[i]; break;
          case 1: o.carrier_phase_cycles = vals_[i]; break;
          case 2: o.doppler_hz = vals_[i]; break;
          case 3: o.cn0_dbhz = vals_[i]; break;
        }
      }
      if (!has && !options_.keep_empty_records) continue;
      if (o.lli[1] & 1) o.flags |= gnss::kObsCycleSlip;
      if (o.lli[1] & 2) o.flags |= gnss::kObsHalfCycleAmbiguous;
      out_.log.add(o);
      ++N.measurements;
    }
  }

  void rebuild_layouts() {
    for (int s = 0; s < gnss::kNumSystems; ++s) layout_[s] = make_layout(H.obs_types[s]);
  }

  static std::size_t rtrimmed_size(std::string_view t) {
    std::size_t n = t.size();
    while (n > 0 && (t[n - 1] == ' ' || t[n - 1] == '\r')) --n;
    return n;
  }
  /// A line is cut short if it is the file's last, has no terminator and ends inside a field.
  bool is_cut_line(std::size_t number) const {
    return !terminated_ && number == lines_.line_number() && lines_.position() >= lines_.text().size();
  }
  /// Observation values are 16 columns (F14.3, LLI, SSI) after the satellite id columns.
  bool record_line_cut_short(std::string_view t) const {
    const std::size_t n = rtrimmed_size(t), off = lay_.record_prefix;
    if (n <= off) return true;
    const std::size_t r = (n - off) % 16;
    return !(r == 0 || r == 14 || r == 15);
  }

  const RinexObsFields& p_;
  io::LineReader& lines_;
  RinexObsHeaderReader& header_;
  io::RinexObsFile& out_;
  io::RinexObsHeader& H;
  io::RinexObsCounts& N;
  const io::RinexObsOptions& options_;
  const bool v3_;
  const RinexBodyLayout& lay_;  // kRinex2Body or kRinex3Body
  bool terminated_ = true;
  io::TextLine ln_;
  std::array<SystemLayout, gnss::kNumSystems> layout_;
  std::vector<double> vals_;
  std::vector<std::uint8_t> llis_, ssis_;
  std::vector<std::string_view> satlist_;    // RINEX 2 satellite list of the current epoch
  std::vector<std::string_view> obs_lines_;  // lines of the current satellite record
};

}  // namespace canyon::detail
