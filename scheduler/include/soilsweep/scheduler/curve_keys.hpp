#pragma once
// The CURVE key code lives in transport/ (soilsweep/transport/curve_keys.hpp, target
// soilsweep_transport), so that the worker uses it without depending on the scheduler. The scheduler's
// API names it `scheduler::curve` (curve_auth.hpp, client.hpp); this alias keeps that spelling, and
// this header keeps cli/ code that includes it compiling. New code includes the transport header.
#include "soilsweep/transport/curve_keys.hpp"

namespace soilsweep::scheduler {
namespace curve = transport::curve;
}  // namespace soilsweep::scheduler
