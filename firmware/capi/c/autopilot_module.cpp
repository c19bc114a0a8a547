// How an autopilot holds and feeds the estimator: a C++ translation unit that compiles
// against tailless.h alone (tested with g++ -std=c++17). docs/autopilot-integration.md
// shows where each call goes in PX4 and in ArduPilot; the shapes below are theirs —
// PX4's `battery_status_s` fields (timestamp µs, voltage_v, current_a, temperature °C)
// and ArduPilot's `AP_BattMonitor::BattMonitor_State` (voltage, current_amps,
// temperature) — with no autopilot header needed to build it.
#include "tailless.h"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace tailless {

class BatteryEstimator {
 public:
  // The bundle is the vehicle's (`tailless tables` writes it), kept in flash; the pack
  // as wired on this aircraft (0, 0: as the bundle says).
  bool init(const uint8_t *bundle, size_t len, uint16_t series, uint16_t parallel) {
    if (tailless_estimator_size() > TAILLESS_ESTIMATOR_SIZE ||
        tailless_vehicle_size() > TAILLESS_VEHICLE_SIZE) {
      return false;  // a library built against another header
    }
    ok_ = tailless_vehicle_load(&vehicle_, bundle, len) == TAILLESS_STATUS_OK &&
          tailless_estimator_init(&estimator_, &vehicle_, series, parallel) == TAILLESS_STATUS_OK;
    return ok_;
  }

  // PX4: call from the module's Run() on each new battery_status sample.
  bool on_battery_status(uint64_t timestamp_us, float voltage_v, float current_a, float temperature_c,
                         float airspeed_m_s, float altitude_amsl_m) {
    if (!ok_) {
      return false;
    }
    TaillessMeasurement m{};
    m.time_s = static_cast<double>(timestamp_us) * 1e-6;
    m.pack_voltage_v = voltage_v;
    m.pack_current_a = current_a;
    m.temperature_k = kAirK;
    // PX4 reports NaN (older releases 0) where no sensor is on the pack.
    m.cell_temperature_k = (std::isfinite(temperature_c) && temperature_c != 0.0f) ? temperature_c + 273.15f : NAN;
    m.airspeed_m_s = airspeed_m_s;
    m.altitude_m = altitude_amsl_m;
    m.throttle = NAN;
    m.headwind_m_s = NAN;     // a module would take the wind estimate along the way home
    m.home_distance_m = NAN;  // and the distance to the home position
    return tailless_estimator_update(&estimator_, &m, &last_) == TAILLESS_STATUS_OK;
  }

  // ArduPilot: call from a battery-monitor backend's read(), with the state the analog
  // backend has just filled (time in ms since boot).
  bool on_battmonitor_state(uint32_t now_ms, float voltage, float current_amps) {
    return on_battery_status(static_cast<uint64_t>(now_ms) * 1000u, voltage, current_amps, NAN, NAN, NAN);
  }

  // What a battery_status publisher or a BATTERY_STATUS MAVLink message takes from it.
  float remaining_fraction() const { return last_.state_of_charge; }
  float time_remaining_s() const { return last_.remaining_s; }
  float remaining_to_cutoff_mah() const { return last_.remaining_ah * 1000.0f; }
  bool last_sample_flagged() const { return last_.flags != 0; }

 private:
  static constexpr float kAirK = 288.15f;  // a module would take the air data's temperature
  // ~12 KB of tables and ~0.5 KB of filter: static storage, never on the stack.
  TaillessVehicle vehicle_{};
  TaillessEstimator estimator_{};
  TaillessEstimate last_{};
  bool ok_ = false;
};

// One instance, as a module's singleton would be.
static BatteryEstimator g_estimator;

}  // namespace tailless

// What a C-only caller (a scripting binding) would be handed.
extern "C" float tailless_sketch_time_remaining_s(void) { return tailless::g_estimator.time_remaining_s(); }
