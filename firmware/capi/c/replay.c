/* Replays a log's samples through the estimator's C ABI, as an autopilot would call it,
 * and prints each estimate's bits: the Rust replay (`cargo run -p tailless-capi --example
 * replay`) and the firmware under QEMU print the same lines, so a diff shows any bit.
 *
 *   replay BUNDLE SAMPLES.csv SERIES PARALLEL
 *
 * SAMPLES.csv is `tailless estimate --samples-csv`'s: time_s,pack_voltage_v,
 * pack_current_a,temperature_k, each printed exactly (strtof/strtod read the same bits). */
#include "tailless.h"

#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Caller-owned state, static as on an autopilot. */
static TaillessVehicle vehicle;
static TaillessEstimator estimator;
static uint8_t bundle[1 << 20];

static uint32_t bits32(float x) {
  uint32_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

static uint64_t bits64(double x) {
  uint64_t u;
  memcpy(&u, &x, sizeof u);
  return u;
}

int main(int argc, char **argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: %s BUNDLE SAMPLES.csv SERIES PARALLEL\n", argv[0]);
    return 2;
  }
  if (tailless_estimator_size() > TAILLESS_ESTIMATOR_SIZE || tailless_vehicle_size() > TAILLESS_VEHICLE_SIZE) {
    fprintf(stderr, "the library's state is larger than this header says: rebuild against its header\n");
    return 1;
  }
  FILE *f = fopen(argv[1], "rb");
  if (!f) {
    perror(argv[1]);
    return 1;
  }
  size_t len = fread(bundle, 1, sizeof bundle, f);
  fclose(f);
  TaillessStatus s = tailless_vehicle_load(&vehicle, bundle, len);
  if (s != TAILLESS_STATUS_OK) {
    fprintf(stderr, "%s: tailless_vehicle_load: status %d\n", argv[1], (int)s);
    return 1;
  }
  s = tailless_estimator_init(&estimator, &vehicle, (uint16_t)atoi(argv[3]), (uint16_t)atoi(argv[4]));
  if (s != TAILLESS_STATUS_OK) {
    fprintf(stderr, "tailless_estimator_init: status %d\n", (int)s);
    return 1;
  }
  FILE *in = fopen(argv[2], "r");
  if (!in) {
    perror(argv[2]);
    return 1;
  }
  char line[256];
  if (!fgets(line, sizeof line, in)) { /* the header */
    fprintf(stderr, "%s: empty\n", argv[2]);
    return 1;
  }
  size_t k = 0;
  while (fgets(line, sizeof line, in)) {
    char *p = line;
    TaillessMeasurement m;
    m.time_s = strtod(p, &p);
    m.pack_voltage_v = strtof(p + 1, &p);
    m.pack_current_a = strtof(p + 1, &p);
    m.temperature_k = strtof(p + 1, &p);
    m.cell_temperature_k = NAN;
    m.airspeed_m_s = NAN;
    m.altitude_m = NAN;
    m.throttle = NAN;
    m.headwind_m_s = NAN;
    m.home_distance_m = NAN;
    TaillessEstimate e;
    if (tailless_estimator_update(&estimator, &m, &e) != TAILLESS_STATUS_OK) {
      return 1;
    }
    printf("%zu %016" PRIx64 " %016" PRIx64 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32 " %08" PRIx32
           " %08" PRIx32 " %04x\n",
           k, bits64(e.time_s), bits64(e.charge_used_ah), bits32(e.state_of_charge), bits32(e.remaining_ah),
           bits32(e.remaining_s), bits32(e.resistance_scale), bits32(e.loiter_remaining_s), bits32(e.range_m),
           (unsigned)e.flags);
    k++;
  }
  fclose(in);
  return 0;
}
