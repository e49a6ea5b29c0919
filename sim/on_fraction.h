#pragma once
// How much light a sensor row collects from an on-off keyed LED: the exact
// fraction of the row's exposure window during which the LED was on. Rows
// whose window straddles a switching edge get an intermediate value, the
// partially exposed rows of the calibration paper's Fig. 5.

namespace vlp::sim {

// The LED is a square wave of 50% duty: on during [phase_s + k / f,
// phase_s + (k + 0.5) / f) for every integer k, off otherwise.
struct SquareWave {
  double frequency_hz = 0.0;
  double phase_s = 0.0;
};

// Seconds the wave is on within [start_s, end_s] (0 if end_s <= start_s).
// Closed form: no sampling, exact up to rounding for any window length.
double on_time_s(const SquareWave& wave, double start_s, double end_s);

// on_time_s over [start_s, start_s + window_s] divided by window_s, in [0, 1].
// A non-positive window is an instantaneous sample: 1 if on at start_s.
double on_fraction(const SquareWave& wave, double start_s, double window_s);

}  // namespace vlp::sim
