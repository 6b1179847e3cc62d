// scratch: not registered
#include <cstdio>
#include "canyon/io/imu_csv.hpp"
#include "canyon/io/rtklib_pos.hpp"
#include "canyon/pdr/pdr_pipeline.hpp"
using namespace canyon;
#include <vector>
struct Cad { double t, step_lag, step_r, stride_lag, stride_r; };
std::vector<Cad> cadence(const std::vector<double>& v, double dt, double win_s);
int main(int argc, char** argv) {
  auto imu = io::read_walk_imu_csv(std::string(CANYON_DATA_DIR) + "/walk-imu-rtk/imu_1730.csv");
  auto pos = io::read_rtklib_pos(std::string(CANYON_DATA_DIR) + "/walk-imu-rtk/gnss_1730_sf.pos");
  std::printf("rows %zu accel %zu trunc %zu; pos %zu\n", imu.counts.rows, imu.counts.accel, imu.counts.truncated_rows, pos.records.size());
  std::printf("rtk length 1s %.2f  0.25s %.2f 2s %.2f\n", io::horizontal_path_length_m(pos.records, 1.0), io::horizontal_path_length_m(pos.records, 0.2), io::horizontal_path_length_m(pos.records, 2.0));
  pdr::PdrPipeline::Settings s;
  if (argc > 1) s.steps.adaptive = std::atoi(argv[1]);
  if (argc > 2) s.steps.adaptive_fraction = std::atof(argv[2]);
  if (argc > 3) s.steps.min_depth_mps2 = std::atof(argv[3]);
  if (argc > 4) s.gravity_time_constant_s = std::atof(argv[4]);
  if (argc > 7) s.accel_filter.alpha = std::atof(argv[7]);
  if (argc > 8) s.steps.rearm_fraction = std::atof(argv[8]);
  pdr::PdrPipeline p(s);
  auto r = p.run(imu.log);
  std::printf("steps %zu distance %.2f sat %zu gaps %zu dup %zu ooo %zu rate %.1f\n", r.track.steps().size(), r.track.total_distance_m(), r.report.accel.saturated, r.report.accel.gaps, r.report.accel.duplicates, r.report.accel.out_of_order, r.report.accel.median_rate_hz);
  double t0 = r.signals.t0_s;
  if (argc > 5) {
    for (size_t i = 0; i < r.signals.vertical_mps2.size(); i += 5) std::printf("V %.2f %.3f\n", r.signals.t_s(i) - t0, r.signals.vertical_mps2[i]);
  }
  if (argc > 6 && std::atof(argv[6]) > 0) { auto cs = cadence(r.signals.vertical_mps2, r.signals.dt_s, std::atof(argv[6])); for (auto& c : cs) std::printf("C %.1f step %.2f r %.2f stride %.2f r %.2f\n", c.t, c.step_lag, c.step_r, c.stride_lag, c.stride_r); }
  for (auto& d : r.detections) std::printf("S %.2f dt %.2f amax %.2f amin %.2f depth %.2f thr %.2f\n", d.t_s - t0, d.t_s - d.t_begin_s, d.a_max_mps2, d.a_min_mps2, d.depth_mps2, d.threshold_depth_mps2);
}
// autocorrelation cadence
std::vector<Cad> cadence(const std::vector<double>& v, double dt, double win_s) {
  std::vector<Cad> out;
  size_t w = win_s / dt;
  for (size_t s = 0; s + w <= v.size(); s += w / 2) {
    double m = 0; for (size_t i = s; i < s + w; ++i) m += v[i]; m /= w;
    auto ac = [&](size_t lag) { double a = 0, b = 0, c = 0; for (size_t i = s; i + lag < s + w; ++i) { a += (v[i]-m)*(v[i+lag]-m); b += (v[i]-m)*(v[i]-m); c += (v[i+lag]-m)*(v[i+lag]-m);} return a / std::sqrt(b*c); };
    Cad c{ (s + w/2) * dt, 0, -1, 0, -1};
    for (size_t lag = 0.35/dt; lag <= 0.8/dt; ++lag) { double r = ac(lag); if (r > c.step_r) { c.step_r = r; c.step_lag = lag*dt; } }
    for (size_t lag = 0.8/dt; lag <= 1.6/dt; ++lag) { double r = ac(lag); if (r > c.stride_r) { c.stride_r = r; c.stride_lag = lag*dt; } }
    out.push_back(c);
  }
  return out;
}
