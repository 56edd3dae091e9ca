#pragma once
// π, once for the whole project: <cmath>'s M_PI is POSIX, not standard C++17, and std::numbers::pi
// arrives only with C++20.

namespace wae {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace wae
