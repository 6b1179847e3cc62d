// SPDX-License-Identifier: MIT
#pragma once
/// \file methods.hpp
/// The paper's methods (WLS, PDR, EKF-PDR and the factor-graph configurations), batch and
/// streaming, with their input preparation, integrity checks, evaluation and writers (methods/).
/// Component canyon::methods. The JSON configuration file, methods/method_config_json.hpp, needs
/// nlohmann-json and is left out: include it with component canyon::methods_json.

#include <canyon/methods/baselines.hpp>
#include <canyon/methods/consistency.hpp>
#include <canyon/methods/doppler_stride_scale.hpp>
#include <canyon/methods/ekf_pdr.hpp>
#include <canyon/methods/epoch_factors.hpp>
#include <canyon/methods/epoch_solution.hpp>
#include <canyon/methods/evaluation.hpp>
#include <canyon/methods/fgo.hpp>
#include <canyon/methods/gnss_models.hpp>
#include <canyon/methods/integrity.hpp>
#include <canyon/methods/method.hpp>
#include <canyon/methods/method_config.hpp>
#include <canyon/methods/prepare.hpp>
#include <canyon/methods/run_method.hpp>
#include <canyon/methods/solution_io.hpp>
#include <canyon/methods/streaming.hpp>
#include <canyon/methods/streaming_options.hpp>
#include <canyon/methods/tdcp_factors.hpp>
