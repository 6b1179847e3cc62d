// SPDX-License-Identifier: MIT
#pragma once
/// \file io.hpp
/// Readers and writers of real formats: GnssLogger, RINEX observation and navigation, SP3, GSDC,
/// smartLoc, RTKLIB .pos, IMU and truth CSV (io/). Component canyon::io (Eigen only).

#include <canyon/io/android_gnss_logger.hpp>
#include <canyon/io/android_gnss_logger_writer.hpp>
#include <canyon/io/csv.hpp>
#include <canyon/io/gsdc.hpp>
#include <canyon/io/imu_csv.hpp>
#include <canyon/io/observation_order.hpp>
#include <canyon/io/output_file.hpp>
#include <canyon/io/read_report.hpp>
#include <canyon/io/rinex_nav.hpp>
#include <canyon/io/rinex_obs.hpp>
#include <canyon/io/rinex_obs_writer.hpp>
#include <canyon/io/rtklib_pos.hpp>
#include <canyon/io/smartloc.hpp>
#include <canyon/io/sp3.hpp>
#include <canyon/io/spp_csv.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/io/truth.hpp>
