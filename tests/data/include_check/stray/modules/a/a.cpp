// allowed: own folder and core
#include "modules/a/a.hpp"
#include "modules/b/b.hpp"
#include "core/seams.hpp"
#include <vector>
