#pragma once
// The simulation traces as CSV: a header row with units, one row per traced estimator sample
// (double integrator) or control step (quadrotor flight).

#include <ostream>

#include "decotune/engine/flight.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/simulator.hpp"

namespace decotune::cli {

/// Writes the header row. Position-like columns carry "m" for x, y, z and "rad" for the
/// attitude channels.
void write_trace_header(std::ostream& out, Channel channel);
/// Writes one row, with enough digits to recover every value to 1e-10 relative.
void write_trace_row(std::ostream& out, const TraceSample& s);

/// The header row of a flight trace: t_s; the true state x_m .. vz_m_per_s, psi_rad .. phi_rad
/// and their rates; the desired position xd_m, yd_m, zd_m; then per channel (x, y, z, psi,
/// theta, phi, in that order) the readings y1_<c> and y2_<c>, the corrector estimates xh1_<c>
/// and xh2_<c>, the uncertainty estimate delta_hat_<c> and the true delta_<c> (N for x, y, z,
/// N_m for the angles); the Kalman baseline kf_x_m, kf_y_m, kf_z_m (nan when it does not run);
/// the commanded rotor forces f1_N .. f4_N. 59 columns.
void write_flight_trace_header(std::ostream& out);
/// One row of a flight trace, columns as in the header, 10 significant digits.
void write_flight_trace_row(std::ostream& out, const FlightSample& s);

}  // namespace decotune::cli
