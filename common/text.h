#pragma once

// Numbers, durations and times as text: the one place each of these is written, so that every
// command and file prints them alike.

#include <string>

namespace swarmgrid {

// The shortest text that reads back as the same double ("0.1", not "0.10000000000000001").
std::string shortest_text(double value);
// printf("%.*f"): `digits` places after the point.
std::string fixed_text(double value, int digits);
// A duration for people, rounded to whole seconds: "42s", "3m 07s", "2h 05m", "3d 04h";
// "?" when it is negative or not finite.
std::string duration_text(double seconds);
// A count with its noun in the right number: "1 thread", "0 threads", "2 threads".
std::string count_text(long long n, const char* one, const char* many);

// Seconds since the Unix epoch, with sub-second precision (the store's time unit).
double unix_now();
// A Unix time as "2026-12-13 16:30:47 UTC".
std::string utc_text(double unix_seconds);

}  // namespace swarmgrid
