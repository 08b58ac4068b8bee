#pragma once

#include <cmath>

namespace rl {

// The one time type: seconds on the clock shared by all streams of a drive (origin arbitrary,
// see the drive-log spec). A double keeps microseconds exact for drives of many days.
struct Timestamp {
  double seconds = 0.0;

  constexpr Timestamp() = default;
  constexpr explicit Timestamp(double s) : seconds(s) {}

  static constexpr Timestamp FromSeconds(double s) { return Timestamp(s); }
  bool IsFinite() const { return std::isfinite(seconds); }

  friend constexpr double operator-(Timestamp a, Timestamp b) { return a.seconds - b.seconds; }
  friend constexpr Timestamp operator+(Timestamp a, double dt_s) { return Timestamp(a.seconds + dt_s); }
  friend constexpr Timestamp operator-(Timestamp a, double dt_s) { return Timestamp(a.seconds - dt_s); }
  friend constexpr bool operator<(Timestamp a, Timestamp b) { return a.seconds < b.seconds; }
  friend constexpr bool operator<=(Timestamp a, Timestamp b) { return a.seconds <= b.seconds; }
  friend constexpr bool operator>(Timestamp a, Timestamp b) { return a.seconds > b.seconds; }
  friend constexpr bool operator>=(Timestamp a, Timestamp b) { return a.seconds >= b.seconds; }
  friend constexpr bool operator==(Timestamp a, Timestamp b) { return a.seconds == b.seconds; }
  friend constexpr bool operator!=(Timestamp a, Timestamp b) { return a.seconds != b.seconds; }
};

// Wall-clock time in seconds since the Unix epoch, for map evidence (first/last seen) and logs.
// Kept apart from Timestamp on purpose: drive clocks have arbitrary origins.
struct UnixTime {
  double seconds = 0.0;
};

}  // namespace rl
