#include "uavloc/mavlink/geodesy.hpp"
