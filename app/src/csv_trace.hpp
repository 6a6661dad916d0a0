#pragma once
// The simulation trace as CSV: a header row with units, one row per traced estimator sample.

#include <ostream>

#include "decotune/engine/parameters.hpp"
#include "decotune/engine/simulator.hpp"

namespace decotune::cli {

/// Writes the header row. Position-like columns carry "m" for x, y, z and "rad" for the
/// attitude channels.
void write_trace_header(std::ostream& out, Channel channel);
/// Writes one row, with enough digits to recover every value to 1e-10 relative.
void write_trace_row(std::ostream& out, const TraceSample& s);

}  // namespace decotune::cli
