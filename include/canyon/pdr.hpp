// SPDX-License-Identifier: MIT
#pragma once
/// \file pdr.hpp
/// Pedestrian dead reckoning: orientation, step detection, stride length, heading and the pipeline
/// that turns an IMU recording into a track (pdr/). Component canyon::pdr (Eigen only).

#include <canyon/pdr/attitude_filter.hpp>
#include <canyon/pdr/gait.hpp>
#include <canyon/pdr/heading.hpp>
#include <canyon/pdr/imu_plausibility.hpp>
#include <canyon/pdr/imu_preprocess.hpp>
#include <canyon/pdr/imu_sample.hpp>
#include <canyon/pdr/low_pass.hpp>
#include <canyon/pdr/magnetic_model.hpp>
#include <canyon/pdr/orientation.hpp>
#include <canyon/pdr/pdr_pipeline.hpp>
#include <canyon/pdr/pdr_track.hpp>
#include <canyon/pdr/stationarity.hpp>
#include <canyon/pdr/step_detector.hpp>
#include <canyon/pdr/stride_length.hpp>
