// SPDX-License-Identifier: MIT
#pragma once
/// \file spp.hpp
/// Single-point positioning (SPP) from code pseudoranges and Doppler / pseudorange rates with
/// broadcast ephemerides: the front end every canyon method shares and the epoch-wise baseline.
///
/// Two layers, each its own header (this umbrella includes both, with the settings
/// gnss/spp_settings.hpp and the result gnss/spp_result.hpp):
///  - gnss/spp_measurements.hpp: `prepare_epoch(...)` turns one epoch of an ObservationLog into
///    `PreparedMeasurement`s: one signal per satellite (priority list per system), satellite state
///    at transmission (satellite_state.hpp), pseudorange corrected for the satellite clock
///    (relativity and group delay included), Klobuchar ionosphere scaled to the carrier and
///    Saastamoinen troposphere at a given receiver position, elevation / azimuth, masks, goGPS sigma
///    (paper §III-B, eq. (4)). The factor-graph methods call it with their own receiver position and
///    build their factors from exactly these records.
///  - gnss/spp_solver.hpp: `solve_spp_epoch(...)` / `solve_spp(...)`, Gauss-Newton weighted least
///    squares on ECEF position and one receiver clock per constellation present, chi-square global
///    test with iterative exclusion of the largest normalised residual (RAIM-like fault detection
///    and exclusion), then velocity and clock drift from range rates by weighted least squares, DOPs,
///    per-satellite residuals. `solve_spp` returns exactly one result per input epoch, with a status.
///
/// Measurement model (same as canyon's PseudorangeFactor / DopplerFactor, so the records plug in):
///   corrected_pseudorange = P + c (dt^s - TGD) - I - T = |p^s - p_r| + s(p_r) + c dt_r,sys + e
///   corrected_range_rate  = rr + c ddt^s              = e_LOS^T (v^s - v_r) + ds/dt + c ddt_r + e
/// with p^s, v^s in the ECEF frame of transmission and s the first-order Sagnac term
/// omega_e (x^s y_r - y^s x_r) / c, omega_e of the satellite's system (gnss/range_model.hpp).
///
/// Noise: sigma^2 = goGPS(C/N0, E) (weighting.hpp, with its sigma0) + optional broadcast-model terms
/// (URA, a fraction of the ionospheric correction, a troposphere term), see `SppSettings`.
/// Only the Eigen core and the standard library are used; no factor-graph engine.

#include <canyon/gnss/range_model.hpp>
#include <canyon/gnss/spp_measurements.hpp>
#include <canyon/gnss/spp_result.hpp>
#include <canyon/gnss/spp_settings.hpp>
#include <canyon/gnss/spp_solver.hpp>
#include <canyon/gnss/statistics.hpp>
