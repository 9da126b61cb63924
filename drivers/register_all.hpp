// hemoscale — drivers/register_all.hpp
/// \file
/// \brief Registers every module this build has. Drivers that want a subset call the
/// register_<key>() functions of their modules instead.
#pragma once
#include "core/registry.hpp"

namespace hemoscale {
void register_all(Registry& r);
}
