// hemoscale — core/module.cpp
#include "module.hpp"

namespace hemoscale {

const char* phase_name(Phase p)
{
    switch (p) {
    case Phase::Forces: return "forces";
    case Phase::Spread: return "spread";
    case Phase::Fluid: return "fluid";
    case Phase::Interpolate: return "interpolate";
    case Phase::Integrate: return "integrate";
    case Phase::Correct: return "correct";
    case Phase::Count: break;
    }
    return "?";
}

} // namespace hemoscale
