// SPDX-License-Identifier: MIT
#pragma once
/// \file method.hpp
/// The methods of the paper (Section IV.B) and the two baselines, with exactly the paper's names, and
/// canyon's two with time-differenced carrier phase (FGO-TDCP-CV-SMM, FGO-PDR-TDCP-CV-SMM).

#include <algorithm>
#include <array>
#include <string>

#include <canyon/util/error.hpp>

namespace canyon::methods {

enum class Method {
  WLS,            ///< single-point weighted least squares per epoch (baseline)
  PDR,            ///< dead reckoning alone from the first WLS fix (baseline)
  FGO,            ///< pseudorange + Doppler FGO [16]
  EKF_PDR,        ///< extended Kalman filter with pseudorange, Doppler and PDR updates
  FGO_CV,         ///< + constant-velocity factor
  FGO_CV_SMM,     ///< + CV and smoothness-driven motion model
  FGO_PDR,        ///< + PDR factor
  FGO_PDR_SMM,    ///< + PDR and SMM
  FGO_PDR_CV,     ///< + PDR and CV
  FGO_PDR_CV_SMM,  ///< + PDR, CV and SMM (the paper's full method)
  FGO_TDCP_CV_SMM,     ///< FGO-CV-SMM + time-differenced carrier phase (canyon's addition)
  FGO_PDR_TDCP_CV_SMM  ///< FGO-PDR-CV-SMM + time-differenced carrier phase (canyon's addition)
};

inline constexpr std::array<Method, 12> kAllMethods{Method::WLS,        Method::PDR,        Method::FGO,
                                                    Method::EKF_PDR,    Method::FGO_CV,     Method::FGO_CV_SMM,
                                                    Method::FGO_PDR,    Method::FGO_PDR_SMM, Method::FGO_PDR_CV,
                                                    Method::FGO_PDR_CV_SMM, Method::FGO_TDCP_CV_SMM,
                                                    Method::FGO_PDR_TDCP_CV_SMM};

inline const char* method_name(Method m) {
  switch (m) {
    case Method::WLS: return "WLS";
    case Method::PDR: return "PDR";
    case Method::FGO: return "FGO";
    case Method::EKF_PDR: return "EKF-PDR";
    case Method::FGO_CV: return "FGO-CV";
    case Method::FGO_CV_SMM: return "FGO-CV-SMM";
    case Method::FGO_PDR: return "FGO-PDR";
    case Method::FGO_PDR_SMM: return "FGO-PDR-SMM";
    case Method::FGO_PDR_CV: return "FGO-PDR-CV";
    case Method::FGO_PDR_CV_SMM: return "FGO-PDR-CV-SMM";
    case Method::FGO_TDCP_CV_SMM: return "FGO-TDCP-CV-SMM";
    case Method::FGO_PDR_TDCP_CV_SMM: return "FGO-PDR-TDCP-CV-SMM";
  }
  return "?";
}

/// The method names, comma separated ("WLS, PDR, FGO, ...").
inline std::string method_names_list() {
  std::string list;
  for (Method m : kAllMethods) list += std::string(list.empty() ? "" : ", ") + method_name(m);
  return list;
}

/// The method called `name`, ignoring case ("fgo-cv" is FGO-CV); canyon::Error listing the valid
/// names otherwise.
inline Method parse_method(const std::string& name) {
  auto upper = [](char c) { return c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c; };
  for (Method m : kAllMethods) {
    const std::string canonical = method_name(m);
    if (canonical.size() == name.size() &&
        std::equal(name.begin(), name.end(), canonical.begin(), [&](char a, char b) { return upper(a) == b; }))
      return m;
  }
  throw Error("unknown method '" + name + "' (one of " + method_names_list() + "; case does not matter)");
}

/// Which factors a method's graph holds.
struct MethodFactors {
  bool fgo = false;  ///< a factor graph at all (else WLS, PDR or EKF)
  bool pdr = false;
  bool cv = false;
  bool smm = false;
  bool tdcp = false;  ///< time-differenced carrier phase by default (methods/tdcp_factors.hpp; key `tdcp`)
};
inline MethodFactors factors_of(Method m) {
  switch (m) {
    case Method::FGO: return {true, false, false, false};
    case Method::FGO_CV: return {true, false, true, false};
    case Method::FGO_CV_SMM: return {true, false, true, true};
    case Method::FGO_PDR: return {true, true, false, false};
    case Method::FGO_PDR_SMM: return {true, true, false, true};
    case Method::FGO_PDR_CV: return {true, true, true, false};
    case Method::FGO_PDR_CV_SMM: return {true, true, true, true};
    case Method::FGO_TDCP_CV_SMM: return {true, false, true, true, true};
    case Method::FGO_PDR_TDCP_CV_SMM: return {true, true, true, true, true};
    default: return {};
  }
}
inline bool needs_imu(Method m) { return m == Method::PDR || m == Method::EKF_PDR || factors_of(m).pdr; }

}  // namespace canyon::methods
