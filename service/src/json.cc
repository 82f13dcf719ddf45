#include "service/json.h"

namespace service {

std::string_view StatusKindName(linerides::StatusKind kind) {
  switch (kind) {
    case linerides::STATUS_HEARTBEAT:
      return "heartbeat";
    case linerides::STATUS_ACCEPTED:
      return "accepted";
    case linerides::STATUS_REJECTED:
      return "rejected";
    case linerides::STATUS_ROBOT_RESET:
      return "robot_reset";
    case linerides::STATUS_STOPPING:
      return "stopping";
  }
  return "unknown";
}

std::string_view CommandKindName(linerides::CommandKind kind) {
  switch (kind) {
    case linerides::COMMAND_NONE:
      return "none";
    case linerides::COMMAND_DRIVE:
      return "drive";
    case linerides::COMMAND_STUNT:
      return "stunt";
  }
  return "unknown";
}

nlohmann::json ToJson(const linerides::ServiceStatus& s) {
  const linerides::Health& h = s.counters();
  const linerides::CommandLimits& l = s.limits();
  return {{"type", "status"},
          {"kind", StatusKindName(s.kind())},
          {"command", CommandKindName(s.command())},
          {"client_id", s.client_id()},
          {"request_id", s.request_id()},
          {"command_seq", s.command_seq()},
          {"reason", s.reason()},
          {"sim_time", s.sim_time()},
          {"status_seq", s.status_seq()},
          {"stunts", s.stunts()},
          {"limits",
           {{"speed", {l.speed_min(), l.speed_max()}},
            {"yaw_rate", {l.yaw_rate_min(), l.yaw_rate_max()}},
            {"rho", {l.rho_min(), l.rho_max()}}}},
          {"counters",
           {{"steps", h.steps()},
            {"resets", h.resets()},
            {"falls", h.falls()},
            {"blow_ups", h.blow_ups()},
            {"drive_accepted", h.drive_accepted()},
            {"drive_rejected", h.drive_rejected()},
            {"stunts_accepted", h.stunts_accepted()},
            {"stunts_rejected", h.stunts_rejected()},
            {"results_published", h.results_published()},
            {"real_time_factor", h.real_time_factor()}}}};
}

nlohmann::json ToJson(const linerides::StuntResult& r) {
  return {{"type", "result"},
          {"stunt", r.stunt()},
          {"success", r.success()},
          {"failure_reason", r.failure_reason()},
          {"client_id", r.client_id()},
          {"request_id", r.request_id()},
          {"trigger_time", r.trigger_time()},
          {"end_time", r.end_time()},
          {"duration", r.duration()},
          {"apex_height", r.apex_height()},
          {"airborne_length", r.airborne_length()},
          {"airborne_time", r.airborne_time()},
          {"pitch_at_15cm_deg",
           r.pitch_at_15cm_valid() ? nlohmann::json(r.pitch_at_15cm_deg()) : nlohmann::json()},
          {"mean_distance", r.mean_distance()},
          {"max_distance", r.max_distance()},
          {"traveled", r.traveled()},
          {"waypoints_reached", r.waypoints_reached()},
          {"waypoints_total", r.waypoints_total()}};
}

}  // namespace service
