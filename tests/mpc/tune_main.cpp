// Tuning tool: runs the in-process closed loop for a controller kind with optional overrides and
// prints the measures of DESIGN.md §6. Usage: mpc_tune KIND ['ControllerConfig text'] [wall_offset_m]
// [stiffness_scale] [series.csv]
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fixtures/closed_loop.h"

int main(int argc, char** argv) {
  using namespace foresight;
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s KIND [overrides] [wall_offset_m] [stiffness_scale] [csv]\n", argv[0]);
    return 2;
  }
  fixtures::ClosedLoopOptions o;
  o.controller = fixtures::controller_config(argv[1], argc > 2 ? argv[2] : "");
  if (argc > 3) o.wall_offset_m = std::atof(argv[3]);
  if (argc > 4) o.stiffness_scale = std::atof(argv[4]);
  o.time_steps = true;
  const fixtures::ClosedLoopResult r = fixtures::run_closed_loop(o);
  std::printf("%-12s %s clamped %llu%s\n", argv[1], fixtures::measures_line(r.measures).c_str(),
              static_cast<unsigned long long>(r.clamped), r.finite ? "" : (r.plant_failed ? " PLANT-NAN" : " NON-FINITE"));
  if (argc > 5) {
    FILE* f = std::fopen(argv[5], "w");
    if (!f) return 1;
    std::fprintf(f, "t,x,y,fn,xd,yd,fd,tau1,tau2,wall,fmeas,iter\n");
    const auto& s = r.series;
    for (size_t i = 0; i < s.size(); ++i)
      std::fprintf(f, "%.4f,%.7f,%.7f,%.4f,%.6f,%.6f,%.3f,%.4f,%.4f,%.7f,%.4f,%.0f\n", s.t_s[i], s.x_m[i], s.y_m[i],
                   s.fn_n[i], s.xd_m[i], s.yd_m[i], s.fd_n[i], r.tau1_nm[i], r.tau2_nm[i], r.wall_x_m[i],
                   r.force_meas_n[i], r.iterations[i]);
    std::fclose(f);
  }
  return 0;
}
