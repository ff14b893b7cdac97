#include "uavloc/mavlink/time_map.hpp"
