// The polynomial coefficients of deco_fast_powf (firmware/decotune_estimators.c, DECO_FAST_POW;
// docs/firmware.md section 2.2), derived here by the Remez exchange algorithm in long double and
// rounded to the fixed-point formats the firmware evaluates them in. It also evaluates both
// polynomials exactly as the firmware does (the same integer operations) over every reduced
// argument and prints the largest error of each.
//
//   g++ -std=c++20 -O2 -o /tmp/fast_pow_coefficients scripts/fast_pow_coefficients.cpp
//   /tmp/fast_pow_coefficients [log-degree] [exp-degree]     (defaults 5 5)
//
// log2: m in [1, 2) is reduced to u = m r - 1 in [0, 1/4) with r one of 1, 13/16, 11/16, 5/8
// (exact in integers), and log2(1 + u) = u P(u), P of degree log-degree, minimising the absolute
// error of u P(u). exp2: f in [0, 1), 2^f = 1 + f Q(f), Q of degree exp-degree, minimising the
// relative error of 1 + f Q(f).
#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>

namespace {

using Real = long double;
using Fn = std::function<Real(Real)>;

Real poly(const std::vector<Real>& c, Real x) {
  Real s = 0;
  for (std::size_t k = c.size(); k-- > 0;) s = s * x + c[k];
  return s;
}

// Solves a x = b in place by Gaussian elimination with partial pivoting.
std::vector<Real> solve(std::vector<std::vector<Real>> a, std::vector<Real> b) {
  const std::size_t n = b.size();
  for (std::size_t col = 0; col < n; ++col) {
    std::size_t piv = col;
    for (std::size_t r = col + 1; r < n; ++r) {
      if (std::fabs(a[r][col]) > std::fabs(a[piv][col])) piv = r;
    }
    std::swap(a[col], a[piv]);
    std::swap(b[col], b[piv]);
    for (std::size_t r = col + 1; r < n; ++r) {
      const Real f = a[r][col] / a[col][col];
      for (std::size_t k = col; k < n; ++k) a[r][k] -= f * a[col][k];
      b[r] -= f * b[col];
    }
  }
  std::vector<Real> x(n);
  for (std::size_t r = n; r-- > 0;) {
    Real s = b[r];
    for (std::size_t k = r + 1; k < n; ++k) s -= a[r][k] * x[k];
    x[r] = s / a[r][r];
  }
  return x;
}

struct Fit {
  std::vector<Real> c;  // c[k] multiplies x^k
  Real error;           // the levelled error |E|
};

// Minimax p of degree n for max over [lo, hi] of |w(x) (p(x) - g(x))| by the Remez exchange.
// w may vanish at lo (the reference points stay inside (lo, hi]).
Fit remez(const Fn& g, const Fn& w, Real lo, Real hi, int n) {
  const int m = n + 2;
  std::vector<Real> ref(m);
  for (int i = 0; i < m; ++i) {  // Chebyshev extrema, the first moved off lo
    ref[i] = lo + (hi - lo) * (1 - std::cos(static_cast<Real>(M_PI) * i / (m - 1))) / 2;
  }
  ref[0] = lo + (hi - lo) * 1e-4L;
  const int grid = 200000;
  Fit fit{std::vector<Real>(n + 1), 0};
  for (int iter = 0; iter < 60; ++iter) {
    std::vector<std::vector<Real>> a(m, std::vector<Real>(m));
    std::vector<Real> b(m);
    for (int i = 0; i < m; ++i) {
      Real p = 1;
      for (int k = 0; k <= n; ++k, p *= ref[i]) a[i][k] = p;
      a[i][n + 1] = (i % 2 ? -1 : 1) / w(ref[i]);
      b[i] = g(ref[i]);
    }
    const std::vector<Real> x = solve(a, b);
    fit.c.assign(x.begin(), x.begin() + n + 1);
    fit.error = std::fabs(x[n + 1]);
    const auto err = [&](Real t) { return w(t) * (poly(fit.c, t) - g(t)); };
    // The extremum of each run of one sign on a fine grid, refined by golden-section search.
    std::vector<Real> ext;
    std::vector<Real> val;
    Real best_t = 0, best_v = 0;
    int sign = 0;
    for (int i = 1; i <= grid; ++i) {
      const Real t = lo + (hi - lo) * i / grid;
      const Real v = err(t);
      const int s = v > 0 ? 1 : -1;
      if (s != sign && sign != 0) {
        ext.push_back(best_t);
        val.push_back(best_v);
        best_v = 0;
      }
      sign = s;
      if (std::fabs(v) > std::fabs(best_v)) {
        best_v = v;
        best_t = t;
      }
    }
    ext.push_back(best_t);
    val.push_back(best_v);
    for (std::size_t i = 0; i < ext.size(); ++i) {
      Real l = std::max(lo, ext[i] - (hi - lo) / grid), r = std::min(hi, ext[i] + (hi - lo) / grid);
      for (int k = 0; k < 80; ++k) {
        const Real m1 = l + (r - l) * 0.381966L, m2 = r - (r - l) * 0.381966L;
        if (std::fabs(err(m1)) > std::fabs(err(m2))) {
          r = m2;
        } else {
          l = m1;
        }
      }
      ext[i] = (l + r) / 2;
      val[i] = err(ext[i]);
    }
    while (static_cast<int>(ext.size()) > m) {  // drop the smaller end
      if (std::fabs(val.front()) < std::fabs(val.back())) {
        ext.erase(ext.begin());
        val.erase(val.begin());
      } else {
        ext.pop_back();
        val.pop_back();
      }
    }
    if (static_cast<int>(ext.size()) < m) {
      std::fprintf(stderr, "remez: only %zu alternating extrema for degree %d\n", ext.size(), n);
      std::exit(1);
    }
    Real worst = 0;
    for (Real v : val) worst = std::max(worst, std::fabs(v));
    ref = ext;
    if (worst - fit.error < 1e-6L * worst) {
      fit.error = worst;
      break;
    }
  }
  return fit;
}

// The firmware's fixed-point product: the high 32 bits of a b, less the low 16 x 16 partial
// product (0 to 2 units below the exact high word).
std::uint32_t mulhi(std::uint32_t a, std::uint32_t b) {
  const std::uint32_t a1 = a >> 16, a0 = a & 0xffffu, b1 = b >> 16, b0 = b & 0xffffu;
  return a1 * b1 + ((a1 * b0) >> 16) + ((a0 * b1) >> 16);
}

std::uint32_t to_fixed(Real v, int frac_bits) {
  const Real s = std::ldexp(v, frac_bits);
  if (!(s >= 0 && s < 4294967296.0L)) {
    std::fprintf(stderr, "coefficient %Lg does not fit Q%d\n", v, frac_bits);
    std::exit(1);
  }
  return static_cast<std::uint32_t>(std::llround(s));
}

}  // namespace

int main(int argc, char** argv) {
  const int log_degree = argc > 1 ? std::atoi(argv[1]) : 5;
  const int exp_degree = argc > 2 ? std::atoi(argv[2]) : 5;
  const Real ln2 = std::log(2.0L);

  // log2(1 + u) = u P(u) on [0, 1/4], absolute error of u P(u): weight u, target log2(1+u)/u.
  const Fn log_target = [&](Real u) { return u == 0 ? 1 / ln2 : std::log1p(u) / ln2 / u; };
  const Fit lf = remez(
      log_target, [](Real u) { return u; }, 0, 0.25L, log_degree);
  // 2^f = 1 + f Q(f) on [0, 1], relative error: weight f / 2^f, target (2^f - 1)/f.
  const Fn exp_target = [&](Real f) { return f == 0 ? ln2 : std::expm1(f * ln2) / f; };
  const Fit ef = remez(
      exp_target, [](Real f) { return f / std::exp2(f); }, 0, 1, exp_degree);
  std::printf(
      "/* log2(1 + u) = u P(u), u in [0, 1/4): P of degree %d, minimax absolute error "
      "%.3Lg */\n",
      log_degree, lf.error);
  std::printf("/* 2^f = 1 + f Q(f), f in [0, 1): Q of degree %d, minimax relative error %.3Lg */\n",
              exp_degree, ef.error);

  // P alternates in sign: P(u) = p0 - u (p1 - u (p2 - ...)), p0 in Q31, the others in Q32.
  std::vector<std::uint32_t> pq(log_degree + 1);
  for (int k = 0; k <= log_degree; ++k) {
    const Real v = k % 2 ? -lf.c[k] : lf.c[k];
    if (!(v > 0)) {
      std::fprintf(stderr, "P's coefficient %d does not alternate in sign\n", k);
      return 1;
    }
    pq[k] = to_fixed(v, k == 0 ? 31 : 32);
  }
  // Q's coefficients are all positive: Q(f) = q0 + f (q1 + f (...)), q0 in Q31, the others Q32.
  std::vector<std::uint32_t> qq(exp_degree + 1);
  for (int k = 0; k <= exp_degree; ++k) {
    if (!(ef.c[k] > 0)) {
      std::fprintf(stderr, "Q's coefficient %d is not positive\n", k);
      return 1;
    }
    qq[k] = to_fixed(ef.c[k], k == 0 ? 31 : 32);
  }
  const Real r[4] = {1, 13.0L / 16, 11.0L / 16, 10.0L / 16};
  std::uint32_t cq[4];
  for (int j = 0; j < 4; ++j) cq[j] = to_fixed(-std::log2(r[j]), 32);

  for (int k = 0; k <= log_degree; ++k) {
    std::printf("#define DECO_FP_P%d 0x%08" PRIx32 "u /* %s%.12Lg, Q%d */\n", k, pq[k],
                k % 2 ? "-" : "", k % 2 ? -lf.c[k] : lf.c[k], k == 0 ? 31 : 32);
  }
  for (int k = 0; k <= exp_degree; ++k) {
    std::printf("#define DECO_FP_Q%d 0x%08" PRIx32 "u /* %.12Lg, Q%d */\n", k, qq[k], ef.c[k],
                k == 0 ? 31 : 32);
  }
  for (int j = 1; j < 4; ++j) {
    std::printf("#define DECO_FP_LOG2_R%d 0x%08" PRIx32 "u /* -log2(%.0Lf/16) = %.12Lg, Q32 */\n",
                j, cq[j], r[j] * 16, -std::log2(r[j]));
  }

  // The firmware's evaluation of log2(m), m = M / 2^23, over every 24-bit mantissa M.
  Real worst_log = 0;
  std::uint32_t worst_m = 0;
  for (std::uint32_t m = 0x800000u; m < 0x1000000u; ++m) {
    const unsigned j = (m >> 21) & 3u;
    const std::uint32_t k = j == 0 ? 16 : j == 1 ? 13 : j == 2 ? 11 : 10;
    const std::uint32_t u = m * (32 * k);  // (m k/16 2^-23 - 1) 2^32: wraps past 2^32 once
    std::uint32_t s = pq[log_degree];
    for (int i = log_degree - 1; i >= 1; --i) s = pq[i] - mulhi(u, s);
    s = pq[0] - (mulhi(u, s) >> 1);                               // Q31
    const std::uint32_t l33 = mulhi(u << 2, s);                   // Q33
    const std::uint32_t l = ((l33 + 1u) >> 1) + (j ? cq[j] : 0);  // Q32
    const Real exact = std::log2(static_cast<Real>(m) / 8388608.0L);
    const Real e = std::fabs(static_cast<Real>(l) / 4294967296.0L - exact);
    if (e > worst_log) {
      worst_log = e;
      worst_m = m;
    }
  }
  std::printf(
      "/* log2(m), every float mantissa: largest absolute error %.3Lg (%.2Lf units of "
      "2^-32), at m = %.9Lg */\n",
      worst_log, worst_log * 4294967296.0L, static_cast<Real>(worst_m) / 8388608.0L);

  // The firmware's evaluation of 2^f, f = F / 2^32, over 2^24 evenly spaced and 2^24 random F
  // and the ends.
  Real worst_exp = 0;
  std::uint32_t worst_f = 0;
  std::mt19937 rng(12345);
  const auto check_exp = [&](std::uint32_t f) {
    std::uint32_t s = qq[exp_degree];
    for (int i = exp_degree - 1; i >= 1; --i) s = qq[i] + mulhi(f, s);
    s = qq[0] + (mulhi(f, s) >> 1);    // Q31
    std::uint32_t frac = mulhi(f, s);  // Q31: 2^f - 1
    if (frac > 0x7fffffffu) frac = 0x7fffffffu;
    const Real approx = 1 + static_cast<Real>(frac) / 2147483648.0L;
    const Real exact = std::exp2(static_cast<Real>(f) / 4294967296.0L);
    const Real e = std::fabs(approx / exact - 1);
    if (e > worst_exp) {
      worst_exp = e;
      worst_f = f;
    }
  };
  for (std::uint32_t i = 0; i < (1u << 24); ++i) check_exp(i << 8);
  for (std::uint32_t i = 0; i < (1u << 24); ++i) check_exp(static_cast<std::uint32_t>(rng()));
  for (std::uint32_t i = 0; i < 4096; ++i) check_exp(0xffffffffu - i);
  std::printf("/* 2^f: largest relative error %.3Lg, at f = %.9Lg */\n", worst_exp,
              static_cast<Real>(worst_f) / 4294967296.0L);
  return 0;
}
