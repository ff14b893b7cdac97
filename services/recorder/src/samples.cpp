#include "uavloc/recording/samples.hpp"

#include <cstring>

#include "uavloc/runtime/dds.hpp"
#include "uavloc/runtime/topics.hpp"

namespace uavloc::recording {

using dds::copy_str;

void to_proto(const uavloc_DronePose& in, DronePose& out) {
  out.set_drone_id(in.drone_id);
  out.set_stamp_ns(in.stamp_ns);
  out.set_x_m(in.x_m);
  out.set_y_m(in.y_m);
  out.set_z_m(in.z_m);
  out.set_lat_deg(in.lat_deg);
  out.set_lon_deg(in.lon_deg);
  out.set_alt_amsl_m(in.alt_amsl_m);
  out.set_alt_rel_m(in.alt_rel_m);
  out.set_vx_mps(in.vx_mps);
  out.set_vy_mps(in.vy_mps);
  out.set_vz_mps(in.vz_mps);
  out.set_fix_type(in.fix_type);
  out.set_h_acc_m(in.h_acc_m);
  out.set_v_acc_m(in.v_acc_m);
  out.set_link(static_cast<LinkState>(in.link));
  out.set_usable(in.usable);
  out.set_armed(in.armed);
  out.set_seq(in.seq);
  out.set_run_id(in.run_id);
}

void from_proto(const DronePose& in, uavloc_DronePose& out) {
  std::memset(&out, 0, sizeof out);
  copy_str(out.drone_id, in.drone_id());
  out.stamp_ns = in.stamp_ns();
  out.x_m = in.x_m();
  out.y_m = in.y_m();
  out.z_m = in.z_m();
  out.lat_deg = in.lat_deg();
  out.lon_deg = in.lon_deg();
  out.alt_amsl_m = in.alt_amsl_m();
  out.alt_rel_m = in.alt_rel_m();
  out.vx_mps = in.vx_mps();
  out.vy_mps = in.vy_mps();
  out.vz_mps = in.vz_mps();
  out.fix_type = static_cast<uint8_t>(in.fix_type());
  out.h_acc_m = in.h_acc_m();
  out.v_acc_m = in.v_acc_m();
  out.link = static_cast<uavloc_LinkState>(in.link());
  out.usable = in.usable();
  out.armed = in.armed();
  out.seq = in.seq();
  out.run_id = in.run_id();
}

void to_proto(const uavloc_RangeSample& in, RangeSample& out) {
  out.set_drone_id(in.drone_id);
  out.set_gd_id(in.gd_id);
  out.set_stamp_ns(in.stamp_ns);
  out.set_slant_m(in.slant_m);
  out.set_quality(in.quality);
  out.set_seq(in.seq);
  out.set_uwb_address(in.uwb_address);
  out.set_source(in.source);
  out.set_run_id(in.run_id);
}

void from_proto(const RangeSample& in, uavloc_RangeSample& out) {
  std::memset(&out, 0, sizeof out);
  copy_str(out.drone_id, in.drone_id());
  copy_str(out.gd_id, in.gd_id());
  out.stamp_ns = in.stamp_ns();
  out.slant_m = in.slant_m();
  out.quality = static_cast<uint8_t>(in.quality());
  out.seq = in.seq();
  out.uwb_address = static_cast<uint16_t>(in.uwb_address());
  copy_str(out.source, in.source());
  out.run_id = in.run_id();
}

void to_proto(const uavloc_GroundTruth& in, GroundTruth& out) {
  out.set_gd_id(in.gd_id);
  out.set_uwb_address(in.uwb_address);
  out.set_x_m(in.x_m);
  out.set_y_m(in.y_m);
  out.set_z_m(in.z_m);
  out.set_run_id(in.run_id);
}

void from_proto(const GroundTruth& in, uavloc_GroundTruth& out) {
  std::memset(&out, 0, sizeof out);
  copy_str(out.gd_id, in.gd_id());
  out.uwb_address = static_cast<uint16_t>(in.uwb_address());
  out.x_m = in.x_m();
  out.y_m = in.y_m();
  out.z_m = in.z_m();
  out.run_id = in.run_id();
}

void to_proto(const uavloc_DroneTruth& in, DroneTruth& out) {
  out.set_drone_id(in.drone_id);
  out.set_stamp_ns(in.stamp_ns);
  out.set_x_m(in.x_m);
  out.set_y_m(in.y_m);
  out.set_z_m(in.z_m);
  out.set_rolling_x_m(in.rolling_x_m);
  out.set_rolling_y_m(in.rolling_y_m);
  out.set_altitude_err_m(in.altitude_err_m);
  out.set_seq(in.seq);
  out.set_run_id(in.run_id);
}

void from_proto(const DroneTruth& in, uavloc_DroneTruth& out) {
  std::memset(&out, 0, sizeof out);
  copy_str(out.drone_id, in.drone_id());
  out.stamp_ns = in.stamp_ns();
  out.x_m = in.x_m();
  out.y_m = in.y_m();
  out.z_m = in.z_m();
  out.rolling_x_m = in.rolling_x_m();
  out.rolling_y_m = in.rolling_y_m();
  out.altitude_err_m = in.altitude_err_m();
  out.seq = in.seq();
  out.run_id = in.run_id();
}

void to_proto(const uavloc_MissionState& in, MissionState& out) {
  out.set_mission_id(in.mission_id);
  out.set_phase(static_cast<MissionPhase>(in.phase));
  out.set_stamp_ns(in.stamp_ns);
  out.set_altitude_m(in.altitude_m);
  out.set_gd_height_m(in.gd_height_m);
  out.set_speed_mps(in.speed_mps);
  out.set_scan_spacing_m(in.scan_spacing_m);
  out.set_waypoint_interval_m(in.waypoint_interval_m);
  out.set_area_x_min_m(in.area_x_min_m);
  out.set_area_x_max_m(in.area_x_max_m);
  out.set_area_y_min_m(in.area_y_min_m);
  out.set_area_y_max_m(in.area_y_max_m);
  out.set_eps_s_m(in.eps_s_m);
  out.set_gamma_d_m(in.gamma_d_m);
  out.set_gamma_h_m(in.gamma_h_m);
  out.set_gd_count(in.gd_count);
  out.set_run_id(in.run_id);
}

void from_proto(const MissionState& in, uavloc_MissionState& out) {
  std::memset(&out, 0, sizeof out);
  copy_str(out.mission_id, in.mission_id());
  out.phase = static_cast<uavloc_MissionPhase>(in.phase());
  out.stamp_ns = in.stamp_ns();
  out.altitude_m = in.altitude_m();
  out.gd_height_m = in.gd_height_m();
  out.speed_mps = in.speed_mps();
  out.scan_spacing_m = in.scan_spacing_m();
  out.waypoint_interval_m = in.waypoint_interval_m();
  out.area_x_min_m = in.area_x_min_m();
  out.area_x_max_m = in.area_x_max_m();
  out.area_y_min_m = in.area_y_min_m();
  out.area_y_max_m = in.area_y_max_m();
  out.eps_s_m = in.eps_s_m();
  out.gamma_d_m = in.gamma_d_m();
  out.gamma_h_m = in.gamma_h_m();
  out.gd_count = in.gd_count();
  out.run_id = in.run_id();
}

void to_proto(const uavloc_PositionEstimate& in, PositionEstimate& out) {
  out.set_gd_id(in.gd_id);
  out.set_algorithm(in.algorithm);
  out.set_stamp_ns(in.stamp_ns);
  out.set_x_m(in.x_m);
  out.set_y_m(in.y_m);
  out.set_z_m(in.z_m);
  out.set_cov_xx(in.cov_xx);
  out.set_cov_xy(in.cov_xy);
  out.set_cov_yy(in.cov_yy);
  out.set_bound_m(in.bound_m);
  out.set_crb_m(in.crb_m);
  out.set_measurements(in.measurements);
  out.set_status(static_cast<EstimateStatus>(in.status));
  out.set_reason(in.reason);
  out.set_run_id(in.run_id);
}

void from_proto(const PositionEstimate& in, uavloc_PositionEstimate& out) {
  std::memset(&out, 0, sizeof out);
  copy_str(out.gd_id, in.gd_id());
  copy_str(out.algorithm, in.algorithm());
  out.stamp_ns = in.stamp_ns();
  out.x_m = in.x_m();
  out.y_m = in.y_m();
  out.z_m = in.z_m();
  out.cov_xx = in.cov_xx();
  out.cov_xy = in.cov_xy();
  out.cov_yy = in.cov_yy();
  out.bound_m = in.bound_m();
  out.crb_m = in.crb_m();
  out.measurements = in.measurements();
  out.status = static_cast<uavloc_EstimateStatus>(in.status());
  copy_str(out.reason, in.reason());
  out.run_id = in.run_id();
}

void to_proto(const uavloc_ServiceHealth& in, ServiceHealth& out) {
  out.set_service_id(in.service_id);
  out.set_kind(in.kind);
  out.set_state(static_cast<ServiceState>(in.state));
  out.set_stamp_ns(in.stamp_ns);
  out.set_pid(in.pid);
  out.clear_counters();
  for (uint32_t i = 0; i < in.counters._length; ++i) {
    auto* c = out.add_counters();
    c->set_name(in.counters._buffer[i].name);
    c->set_value(in.counters._buffer[i].value);
  }
  out.set_last_error(in.last_error);
}

void from_proto(const ServiceHealth& in, uavloc_ServiceHealth& out,
                std::vector<uavloc_Counter>& storage) {
  std::memset(&out, 0, sizeof out);
  copy_str(out.service_id, in.service_id());
  copy_str(out.kind, in.kind());
  out.state = static_cast<uavloc_ServiceState>(in.state());
  out.stamp_ns = in.stamp_ns();
  out.pid = in.pid();
  storage.clear();
  for (const auto& c : in.counters()) {
    if (storage.size() == uavloc::kMaxHealthCounters) break;  // the IDL bound
    uavloc_Counter k;
    std::memset(&k, 0, sizeof k);
    copy_str(k.name, c.name());
    k.value = c.value();
    storage.push_back(k);
  }
  out.counters._buffer = storage.data();
  out.counters._length = out.counters._maximum = static_cast<uint32_t>(storage.size());
  out.counters._release = false;  // storage owns the buffer
  copy_str(out.last_error, in.last_error());
}

}  // namespace uavloc::recording
