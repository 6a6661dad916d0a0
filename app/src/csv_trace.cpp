#include "csv_trace.hpp"

#include <array>
#include <cstdio>
#include <string>

namespace decotune::cli {

void write_trace_header(std::ostream& out, Channel channel) {
  const std::string p(position_unit(channel));
  const std::string v = p + "_per_s";
  const std::string a = p + "_per_s2";
  out << "t_s,x1_" << p << ",x2_" << v << ",sigma_" << a << ",h_" << a << ",d_" << p << ",y1_" << p
      << ",y2_" << v << ",xh1_" << p << ",xh2_" << v << ",xh3_" << v << ",xh4_" << a << '\n';
}

void write_trace_row(std::ostream& out, const TraceSample& s) {
  const std::array<double, 12> values{s.t,  s.x1, s.x2,  s.sigma, s.h,   s.d,
                                      s.y1, s.y2, s.xh1, s.xh2,   s.xh3, s.xh4};
  char buffer[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    const int n = std::snprintf(buffer, sizeof buffer, "%.10g", values[i]);
    if (i) out.put(',');
    out.write(buffer, n);
  }
  out.put('\n');
}

}  // namespace decotune::cli
