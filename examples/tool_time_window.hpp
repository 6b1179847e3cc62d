// SPDX-License-Identifier: MIT
#pragma once
// --time-start / --time-end of the canyon tool (as rnx2rtkp's -ts / -te): a bound is parsed from
// WEEK:TOW (GPS week and seconds of week), TOW seconds alone (in the week of the log's first epoch)
// or ISO 8601 UTC ("2021-04-28T19:00:00Z", fractional seconds allowed, the Z optional), and the
// epochs of an observation log outside the closed interval [start, end] are removed.
#include <canyon/gnss/observation.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

namespace canyon::tool {

/// The instant `text` names; `week` is the GPS week a TOW alone belongs to. canyon::Error naming
/// `option` and the text if it is none of the three forms or out of range.
inline gnss::GpsTime parse_time_bound(const std::string& option, const std::string& text, int week) {
  const std::string forms = ": expected WEEK:TOW, TOW seconds or ISO UTC YYYY-MM-DDTHH:MM:SSZ";
  const std::string what = option + " '" + text + "'";
  if (text.find('-') != std::string::npos && text.find('T') != std::string::npos) {
    int y = 0, mo = 0, d = 0, h = 0, mi = 0, used = 0;
    double sec = 0;
    if (std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%n", &y, &mo, &d, &h, &mi, &sec, &used) != 6)
      throw Error(what + forms);
    const std::string rest = text.substr(static_cast<std::size_t>(used));
    if (!(rest.empty() || rest == "Z") || y < 1980 || mo < 1 || mo > 12 || d < 1 || d > 31 || h > 23 || mi > 59 ||
        !(sec >= 0 && sec < 61))
      throw Error(what + forms);
    return gnss::GpsTime::from_calendar(y, mo, d, h, mi, sec, gnss::TimeScale::UTC);
  }
  double tow = 0;
  const std::size_t colon = text.find(':');
  if (colon != std::string::npos) {
    int w = 0;
    if (!io::parse_int(std::string_view(text).substr(0, colon), w) || w < 0 || w > 100000 ||
        !io::parse_double(std::string_view(text).substr(colon + 1), tow))
      throw Error(what + forms);
    week = w;
  } else if (!io::parse_double(text, tow)) {
    throw Error(what + forms);
  }
  if (!(tow >= 0 && tow < gnss::kSecondsPerWeek)) throw Error(what + ": time of week outside 0 .. 604800 s");
  return gnss::GpsTime::from_week_tow(week, tow);
}

/// Keeps the epochs of `log` with start <= time <= end (an absent bound is open), their measurements
/// and the events inside the window or without a time; returns how many epochs were removed.
inline std::size_t keep_epochs_in_window(gnss::ObservationLog& log, const std::optional<gnss::GpsTime>& start,
                                         const std::optional<gnss::GpsTime>& end) {
  const auto inside = [&](const gnss::GpsTime& t) { return (!start || *start <= t) && (!end || t <= *end); };
  gnss::ObservationLog kept;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (!inside(log.epochs[i].time)) continue;
    kept.begin_epoch(log.epochs[i]);
    for (const auto& s : log.signals_of(i)) kept.add(s);
  }
  for (const auto& e : log.events)
    if (!e.time || inside(*e.time)) kept.events.push_back(e);
  const std::size_t removed = log.size() - kept.size();
  log = std::move(kept);
  return removed;
}

}  // namespace canyon::tool
