#pragma once
#include "b_detail.hpp"
