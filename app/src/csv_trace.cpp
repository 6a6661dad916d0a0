#include "csv_trace.hpp"

#include <array>
#include <cstdio>
#include <string>

#include "decotune/engine/number_format.hpp"

namespace decotune::cli {

void write_trace_header(std::ostream& out, Channel channel) {
  const std::string p(position_unit(channel));
  const std::string v = p + "_per_s";
  const std::string a = p + "_per_s2";
  out << "t_s,x1_" << p << ",x2_" << v << ",sigma_" << a << ",h_" << a << ",d_" << p << ",y1_" << p
      << ",y2_" << v << ",xh1_" << p << ",xh2_" << v << ",xh3_" << v << ",xh4_" << a << '\n';
}

namespace {

/// `values` as one CSV row, 10 significant digits each.
template <std::size_t N>
void write_row(std::ostream& out, const std::array<double, N>& values) {
  char buffer[32];
  for (std::size_t i = 0; i < N; ++i) {
    const int n = decotune::c_snprintf(buffer, sizeof buffer, "%.10g", values[i]);
    if (i) out.put(',');
    out.write(buffer, n);
  }
  out.put('\n');
}

}  // namespace

void write_trace_row(std::ostream& out, const TraceSample& s) {
  write_row(out, std::array<double, 12>{s.t, s.x1, s.x2, s.sigma, s.h, s.d, s.y1, s.y2, s.xh1,
                                        s.xh2, s.xh3, s.xh4});
}

void write_flight_trace_header(std::ostream& out) {
  out << "t_s,x_m,y_m,z_m,vx_m_per_s,vy_m_per_s,vz_m_per_s,psi_rad,theta_rad,phi_rad,"
         "psi_dot_rad_per_s,theta_dot_rad_per_s,phi_dot_rad_per_s,xd_m,yd_m,zd_m";
  struct Column {
    const char* name;
    bool rate;   // the unit per s
    bool force;  // N or N m rather than m or rad
  };
  constexpr Column kPerChannel[] = {{"y1", false, false},       {"y2", true, false},
                                    {"xh1", false, false},      {"xh2", true, false},
                                    {"delta_hat", false, true}, {"delta", false, true}};
  for (const Column& c : kPerChannel) {
    for (Channel ch : kAllChannels) {
      out << ',' << c.name << '_' << to_string(ch) << '_';
      if (c.force) {
        out << (is_angular(ch) ? "N_m" : "N");
      } else {
        out << position_unit(ch) << (c.rate ? "_per_s" : "");
      }
    }
  }
  out << ",kf_x_m,kf_y_m,kf_z_m,f1_N,f2_N,f3_N,f4_N\n";
}

void write_flight_trace_row(std::ostream& out, const FlightSample& s) {
  std::array<double, 59> v{};
  std::size_t i = 0;
  const QuadrotorState& q = s.state;
  for (double x : {s.t, q.x, q.y, q.z, q.vx, q.vy, q.vz, q.psi, q.theta, q.phi, q.psi_dot,
                   q.theta_dot, q.phi_dot, s.desired.x, s.desired.y, s.desired.z}) {
    v[i++] = x;
  }
  for (const std::array<double, 6>* a : {&s.y1, &s.y2, &s.xh1, &s.xh2, &s.delta_hat, &s.delta}) {
    for (double x : *a) v[i++] = x;
  }
  for (double x : s.baseline) v[i++] = x;
  for (double x : {s.forces.f1, s.forces.f2, s.forces.f3, s.forces.f4}) v[i++] = x;
  write_row(out, v);
}

}  // namespace decotune::cli
