// SPDX-License-Identifier: MIT
#pragma once
/// \file ephemeris_store.hpp
/// All broadcast ephemerides of a session, and the choice of the one to use for a satellite at an
/// epoch. Storage is contiguous: one vector of Kepler records and one of GLONASS records, each sorted
/// by (dense satellite index, toe), plus per-satellite [begin, end) ranges, so a lookup is an index
/// into a fixed array and a binary search over that satellite's few dozen records (no maps, no
/// allocation). Call `build()` after the last `add()` (the RINEX reader does).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include <canyon/gnss/glonass_ephemeris.hpp>
#include <canyon/gnss/kepler_ephemeris.hpp>
#include <canyon/gnss/satellite.hpp>
#include <canyon/gnss/time.hpp>
#include <canyon/util/error.hpp>

namespace canyon::gnss {

/// Rules for choosing an ephemeris.
struct EphemerisSelection {
  /// Which Galileo message to prefer: F/NAV clocks refer to E1/E5a, I/NAV clocks to E1/E5b.
  enum class GalileoMessage { Any, INav, FNav };
  GalileoMessage galileo = GalileoMessage::INav;
  bool accept_unhealthy = false;
  /// Only records whose transmission time (if known) is not after the epoch (real-time causality).
  bool only_transmitted = false;
  /// Multiplies each system's maximum |t - toe| (see max_age_s).
  double max_age_scale = 1.0;
};

/// A chosen ephemeris: exactly one of the pointers is set (or none: no usable record).
struct EphemerisRef {
  const KeplerEphemeris* kepler = nullptr;
  const GlonassEphemeris* glonass = nullptr;
  explicit operator bool() const noexcept { return kepler != nullptr || glonass != nullptr; }
  const GpsTime& toe() const noexcept { return kepler ? kepler->toe : glonass->toe; }
};

inline SatelliteOrbitClock evaluate(const EphemerisRef& r, const GpsTime& t) noexcept {
  return r.kepler ? evaluate(*r.kepler, t) : evaluate(*r.glonass, t);
}
inline double clock_bias_s(const EphemerisRef& r, const GpsTime& t) noexcept {
  return r.kepler ? clock_bias_s(*r.kepler, t) : clock_bias_s(*r.glonass, t);
}

class EphemerisStore {
 public:
  void add(const KeplerEphemeris& e) {
    if (dense_index(e.sat) < 0) return;
    kepler_.push_back(e);
    built_ = false;
  }
  void add(const GlonassEphemeris& e) {
    if (dense_index(e.sat) < 0) return;
    glonass_.push_back(e);
    built_ = false;
  }

  /// Sort, drop exact duplicates (same satellite, toe, issue of data and Galileo source; the
  /// record transmitted last wins) and index by satellite.
  void build() {
    auto key_less = [](const auto& x, const auto& y) {
      const int ia = dense_index(x.sat), ib = dense_index(y.sat);
      if (ia != ib) return ia < ib;
      if (x.toe != y.toe) return x.toe < y.toe;
      return ttr_of(x) < ttr_of(y);
    };
    std::stable_sort(kepler_.begin(), kepler_.end(), key_less);
    std::stable_sort(glonass_.begin(), glonass_.end(), key_less);
    // Duplicates: keep the last (latest transmitted) of equal (sat, toe, iode, source).
    dedupe(kepler_, [](const KeplerEphemeris& a, const KeplerEphemeris& b) {
      return a.sat == b.sat && a.toe == b.toe && a.iode == b.iode && a.data_source == b.data_source &&
             a.af0_s == b.af0_s;
    });
    dedupe(glonass_, [](const GlonassEphemeris& a, const GlonassEphemeris& b) {
      return a.sat == b.sat && a.toe == b.toe;
    });
    index(kepler_, kepler_range_);
    index(glonass_, glonass_range_);
    built_ = true;
  }

  /// Best record for `sat` at `t`: the healthy record of nearest toe within the system's maximum
  /// age (and Galileo message preference, falling back to the other message if none).
  EphemerisRef find(SatId sat, const GpsTime& t, const EphemerisSelection& sel = {}) const {
    require_built();
    const int slot = dense_index(sat);
    EphemerisRef r;
    if (slot < 0) return r;
    if (sat.system == System::GLONASS) {
      r.glonass = pick(glonass_, glonass_range_[slot], glonass_range_[slot + 1], t, sel);
    } else {
      r.kepler = pick(kepler_, kepler_range_[slot], kepler_range_[slot + 1], t, sel);
      if (!r.kepler && sat.system == System::Galileo && sel.galileo != EphemerisSelection::GalileoMessage::Any) {
        EphemerisSelection any = sel;
        any.galileo = EphemerisSelection::GalileoMessage::Any;
        r.kepler = pick(kepler_, kepler_range_[slot], kepler_range_[slot + 1], t, any);
      }
    }
    return r;
  }

  /// GLONASS frequency channel k of a satellite (from its latest record), nothing if no record.
  std::optional<int> glonass_channel(SatId sat) const {
    require_built();
    const int i = dense_index(sat);
    if (sat.system != System::GLONASS || i < 0 || glonass_range_[i] == glonass_range_[i + 1]) return std::nullopt;
    return glonass_[glonass_range_[i + 1] - 1].frequency_channel;
  }
  /// Satellites with at least one record, in dense-index order.
  std::vector<SatId> satellites() const {
    require_built();
    std::vector<SatId> out;
    for (int i = 0; i < kNumSatSlots; ++i) {
      if (kepler_range_[i] != kepler_range_[i + 1] || glonass_range_[i] != glonass_range_[i + 1]) {
        out.push_back(sat_from_dense_index(i));
      }
    }
    return out;
  }

  const std::vector<KeplerEphemeris>& kepler() const noexcept { return kepler_; }
  const std::vector<GlonassEphemeris>& glonass() const noexcept { return glonass_; }
  std::size_t size() const noexcept { return kepler_.size() + glonass_.size(); }
  bool empty() const noexcept { return size() == 0; }
  /// Number of records of a system.
  std::size_t count(System s) const noexcept {
    if (s == System::GLONASS) return glonass_.size();
    return static_cast<std::size_t>(
        std::count_if(kepler_.begin(), kepler_.end(), [s](const KeplerEphemeris& e) { return e.sat.system == s; }));
  }
  /// Records of one satellite (sorted by toe).
  std::size_t count(SatId s) const {
    require_built();
    const int i = dense_index(s);
    if (i < 0) return 0;
    const auto& r = s.system == System::GLONASS ? glonass_range_ : kepler_range_;
    return r[i + 1] - r[i];
  }

 private:
  using Ranges = std::array<std::size_t, kNumSatSlots + 1>;

  void require_built() const {
    if (!built_) throw canyon::Error("EphemerisStore: build() must be called after add()");
  }

  template <class V, class Eq>
  static void dedupe(V& v, Eq eq) {
    if (v.empty()) return;
    std::size_t w = 0;
    for (std::size_t i = 1; i < v.size(); ++i) {
      if (eq(v[w], v[i])) {
        v[w] = v[i];  // later transmission replaces earlier
      } else {
        v[++w] = v[i];
      }
    }
    v.resize(w + 1);
  }

  template <class V>
  static void index(const V& v, Ranges& r) {
    r.fill(0);
    for (const auto& e : v) ++r[dense_index(e.sat) + 1];
    for (int i = 0; i < kNumSatSlots; ++i) r[i + 1] += r[i];
  }

  static bool galileo_ok(const KeplerEphemeris& e, EphemerisSelection::GalileoMessage m) noexcept {
    using M = EphemerisSelection::GalileoMessage;
    if (e.sat.system != System::Galileo || m == M::Any || e.data_source == 0) return true;
    const bool fnav = (e.data_source & galileo_source::kFnavE5a) != 0;
    return m == M::FNav ? fnav : !fnav;
  }
  static bool galileo_ok(const GlonassEphemeris&, EphemerisSelection::GalileoMessage) noexcept { return true; }
  static const GpsTime& ttr_of(const KeplerEphemeris& e) noexcept { return e.ttr; }
  static const GpsTime& ttr_of(const GlonassEphemeris& e) noexcept { return e.tof; }

  template <class E>
  static const E* pick(const std::vector<E>& v, std::size_t b, std::size_t e, const GpsTime& t,
                       const EphemerisSelection& sel) noexcept {
    if (b == e) return nullptr;
    // First record with toe >= t, then walk outwards while within the maximum age.
    std::size_t mid = static_cast<std::size_t>(
        std::lower_bound(v.begin() + static_cast<std::ptrdiff_t>(b), v.begin() + static_cast<std::ptrdiff_t>(e), t,
                         [](const E& x, const GpsTime& tt) { return x.toe < tt; }) -
        v.begin());
    const E* best = nullptr;
    double best_dt = 0.0;
    auto consider = [&](const E& x) {
      const double dt = std::fabs(t - x.toe);
      if (dt > max_age_s(x) * sel.max_age_scale) return false;
      if ((sel.accept_unhealthy || x.healthy()) && galileo_ok(x, sel.galileo) &&
          (!sel.only_transmitted || ttr_of(x).whole_s() == 0 || !(t < ttr_of(x)))) {
        if (!best || dt < best_dt) {
          best = &x;
          best_dt = dt;
        }
      }
      return true;
    };
    for (std::size_t i = mid; i < e; ++i) {
      if (!consider(v[i])) break;
    }
    for (std::size_t i = mid; i > b; --i) {
      if (!consider(v[i - 1])) break;
    }
    return best;
  }

  std::vector<KeplerEphemeris> kepler_;
  std::vector<GlonassEphemeris> glonass_;
  Ranges kepler_range_{};
  Ranges glonass_range_{};
  bool built_ = true;
};

}  // namespace canyon::gnss
