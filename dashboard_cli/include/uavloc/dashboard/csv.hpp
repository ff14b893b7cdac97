#pragma once
// The CSV export (RFC 4180: comma separated, CRLF-free '\n' line ends, fields with a comma, quote,
// CR or LF quoted with doubled quotes): one header line, then one row per GD and algorithm, GDs in
// snapshot order, algorithms in name order (every algorithm of the snapshot plus the primary). A
// GD without an estimate by an algorithm gets a row with status "none". Unknown numbers are empty
// fields; positions in metres with 3 decimals, covariances in m^2 with 6.
//
//   gd_id,truth_x_m,truth_y_m,truth_z_m,algorithm,primary,status,x_m,y_m,error_m,bound_m,n,
//   cov_xx_m2,cov_xy_m2,cov_yy_m2,stamp_ns,last_range_ns,reason
#include <string>

#include "uavloc/dashboard/snapshot.hpp"

namespace uavloc::dashboard {

// The CSV of a finalized snapshot.
std::string render_csv(const Snapshot& s, const std::string& primary);

// One CSV field, quoted when it must be.
std::string csv_field(std::string_view v);

}  // namespace uavloc::dashboard
