//! The command line (clap derive). Quantities take the units users think in; see
//! [`tailless_formats::units`] for what each accepts.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use tailless_formats::cellfile::DEFAULT_CELL;
use tailless_formats::units::{self, Current};

#[derive(Debug, Parser)]
#[command(
    name = "tailless",
    version,
    about = "Design and fly small electric flying wings."
)]
pub struct Cli {
    /// Print one JSON object on stdout instead of text.
    #[arg(long, global = true)]
    pub json: bool,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once per run; boxing buys nothing
pub enum Command {
    /// The standard atmosphere at an altitude.
    Atmosphere(AtmosphereArgs),
    /// Battery cells: discharge curves, state of charge, fitting to measured logs.
    #[command(subcommand)]
    Battery(BatteryCommand),
    /// The battery-to-propeller circuit at one operating point, or swept.
    Propulsion(PropulsionArgs),
    /// The whole chain (Xfoil, parasite drag, AVL, stall, drive) into the core's bundle.
    Tables(TablesArgs),
    /// Stall speed and CLmax at an altitude (Xfoil clmax, trimmed AVL; cached).
    Stall(StallArgs),
    /// The aircraft in AVL: trimmed level flight or stick fixed, with stability.
    Aero(AeroArgs),
    /// Airfoil polars from Xfoil: cl, cd, cm against α per Reynolds number, with fits.
    Polar(PolarArgs),
    /// Propellers from their geometry: one point, a map, checks against data.
    #[command(subcommand)]
    Prop(PropCommand),
    /// Fly a mission: segments in order, every step recorded.
    Mission(MissionArgs),
    /// The wing's geometry from an aircraft file: area, span, MAC, centroid, C-point.
    Geometry(GeometryArgs),
    /// The mass table of an aircraft file: total, CG, inertia; AVL .mass export.
    Mass(MassArgs),
    /// Pack the battery cells into the wing's packing regions.
    Pack(PackArgs),
    /// Write a vehicle as the bundle the core (wasm, firmware) reads.
    Bundle(BundleArgs),
    /// Point performance: maximum speed, climb, ceiling, stall, Breguet.
    #[command(subcommand)]
    Performance(PerformanceCommand),
    /// Replay a log through the on-board estimator beside PX4's and ArduPilot's methods,
    /// scored against the log's own end where it runs to empty.
    Estimate(EstimateArgs),
    /// A drive against thrust-stand data.
    #[command(subcommand)]
    Drive(DriveCommand),
    /// A motor from thrust-stand data.
    #[command(subcommand)]
    Motor(MotorCommand),
    /// A fixed vehicle and mission flown against uncertain conditions (temperature,
    /// empty-weight fraction, secondary current, loiter altitude, cell age, headwind),
    /// sampled by Latin hypercube, every case in the core: the responses' distributions
    /// and what matters most.
    Robustness(RobustnessArgs),
    /// A design study: every case of a study file through the whole chain (geometry,
    /// packing, mass, Xfoil, AVL, propeller map, bundle, mission), one record per case as
    /// it completes; resumable, and shardable over a cluster (`merge` joins the shards).
    Explore(ExploreArgs),
    /// An endurance's error budget: each modelling choice (wing drag, pod allowance,
    /// propeller, cell, secondary load, end condition) switched to its other options one
    /// at a time, every case through the tables and the mission, and each one's share of
    /// the distance to the budget's targets.
    Budget(BudgetArgs),
}

#[derive(Debug, Args)]
pub struct BudgetArgs {
    /// Budget file (TOML): the aircraft, the targets, each choice's other options (see
    /// tables/itu-tailless/budget.toml).
    pub budget: PathBuf,
    /// Output directory: budget.md, budget.csv, budget.svg, budget.json, and each case's
    /// files and runs under cases/.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Where Xfoil and AVL results are cached by content (default `OUT/cache`).
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Also write the table into this Markdown file, between its
    /// `<!-- tailless budget: begin -->` and `<!-- tailless budget: end -->` lines.
    #[arg(long)]
    pub readme: Option<PathBuf>,
    #[command(flatten)]
    pub tools: ToolArgs,
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct ExploreArgs {
    #[command(subcommand)]
    pub command: Option<ExploreCommand>,
    #[command(flatten)]
    pub run: ExploreRunArgs,
}

#[derive(Debug, Subcommand)]
pub enum ExploreCommand {
    /// Join the records of a study's shards (or of runs of it) into one, checked: the same
    /// study, no case twice with different results; says which cases are missing.
    Merge(ExploreMergeArgs),
    /// The study's analysis as one static HTML page and its SVGs: filters, the filtered
    /// optimum against the baseline, the Pareto front, response surfaces and their
    /// sensitivities, the responses against the variables, the planforms.
    Report(ExploreReportArgs),
}

#[derive(Debug, Args)]
pub struct ExploreReportArgs {
    /// Record files (`records*.jsonl`) or output directories holding them.
    #[arg(required = true, num_args = 1..)]
    pub records: Vec<PathBuf>,
    /// The study file the records are of (its variables, filters and baseline).
    #[arg(long)]
    pub study: PathBuf,
    /// More filters, `name op number` (SI), beside the study's.
    #[arg(long)]
    pub filter: Vec<String>,
    /// The baseline's record (default: the first `baseline.json` in a directory given or
    /// beside a records file given, where `tailless explore` writes it).
    #[arg(long)]
    pub baseline: Option<PathBuf>,
    /// Output directory: report.html and its SVGs.
    #[arg(long, short = 'o', default_value = "explore-report")]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct ExploreRunArgs {
    /// Study file (TOML): the baseline aircraft, the variables, the sampling, the filters
    /// (see tables/itu-tailless/explore.toml).
    #[arg(required = true)]
    pub study: Option<PathBuf>,
    /// Output directory: records (`records.jsonl`, or `records-K-of-N.jsonl` for a
    /// shard), `records.csv`, the shared cache and each failed case's runs.
    #[arg(long, short = 'o', default_value = "explore-run")]
    pub out: PathBuf,
    /// Run only this deterministic share of the cases, `K/N` (case i is shard
    /// `i mod N + 1`).
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Where Xfoil and AVL results are cached by content (default `OUT/cache`): shards
    /// on one file system can share one.
    #[arg(long)]
    pub cache: Option<PathBuf>,
    /// Stop after this many new cases (the rest is left for a resumed run).
    #[arg(long)]
    pub limit: Option<usize>,
    /// Cases in flight at once, each with its own AVL process (default: the cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Keep every case's work directory (AVL deck, optvl request and reply), not only
    /// the failed cases'.
    #[arg(long)]
    pub keep_work: bool,
    #[command(flatten)]
    pub tools: ToolArgs,
}

#[derive(Debug, Args)]
pub struct ExploreMergeArgs {
    /// Record files (`records*.jsonl`) or output directories holding them.
    #[arg(required = true, num_args = 1..)]
    pub records: Vec<PathBuf>,
    /// The merged records (JSON lines); a CSV beside it with the same stem.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("--shard {s}: K/N, e.g. 2/8"))?;
    let k: usize = k.trim().parse().map_err(|_| format!("--shard {s}: K/N"))?;
    let n: usize = n.trim().parse().map_err(|_| format!("--shard {s}: K/N"))?;
    if n == 0 || k == 0 || k > n {
        return Err(format!("--shard {s}: 1 ≤ K ≤ N"));
    }
    Ok((k, n))
}

#[derive(Debug, Args)]
pub struct RobustnessArgs {
    /// Study file (TOML): `vehicle`, `mission`, `cases`, `seed` and `[[parameter]]`s (see
    /// tables/itu-tailless/robustness.toml).
    pub study: PathBuf,
    /// Override the study's number of cases.
    #[arg(long)]
    pub cases: Option<usize>,
    /// Override the study's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write one row per case: the inputs, every response, the failure if any.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write the responses' histograms and the parameters' rankings as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Write the study as a static page (report.html, robustness.svg, cases.csv) here.
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum MotorCommand {
    /// Kv, R0, I0 (and R2, i1, i2 where the data carry them) with their uncertainties,
    /// and the ESC's throttle law, from bench runs of one motor; writes a motor file.
    Fit(MotorFitArgs),
}

/// Which of a log's steps (in throttle order) to take.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum HalfArg {
    All,
    /// The first, third, fifth, … step.
    Odd,
    /// The second, fourth, … step.
    Even,
}

/// `--blade-sections`: what the blade's elements read where no one section is given
/// (None: the style's one section).
pub fn blade_sections(choice: &str) -> anyhow::Result<Option<tailless_rotor::recipe::Sections>> {
    use anyhow::Context as _;
    use tailless_design::blade::family::Family;
    use tailless_rotor::recipe::Sections;
    match choice {
        "single" => Ok(None),
        "family" => Ok(Some(Sections::Committed(
            tailless_rotor::sections::family()?
        ))),
        path => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("--blade-sections: cannot read family CSV {path}"))?;
            Ok(Some(Sections::Own(std::sync::Arc::new(Family::parse_csv(
                &text, path,
            )?))))
        }
    }
}

/// The steps `h` names.
pub fn half_of(h: HalfArg) -> tailless_analyses::propulsion::motor_fit::Half {
    use tailless_analyses::propulsion::motor_fit::Half;
    match h {
        HalfArg::All => Half::All,
        HalfArg::Odd => Half::Odd,
        HalfArg::Even => Half::Even,
    }
}

/// `--esc-endpoints LOW,HIGH` (µs), or None for `fit`.
pub fn esc_endpoints(
    s: &str,
) -> anyhow::Result<Option<tailless_analyses::propulsion::bench::EscEndpoints>> {
    use tailless_analyses::propulsion::bench::EscEndpoints;
    if s.trim() == "fit" {
        return Ok(None);
    }
    let v: Vec<f64> = s
        .split(',')
        .map(|x| {
            x.trim()
                .trim_end_matches("us")
                .trim_end_matches("µs")
                .parse::<f64>()
        })
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("--esc-endpoints '{s}': two pulse widths in µs, LOW,HIGH"))?;
    match v[..] {
        [low_us, high_us] if high_us > low_us && low_us >= 0.0 => {
            Ok(Some(EscEndpoints { low_us, high_us }))
        }
        _ => anyhow::bail!("--esc-endpoints '{s}': two pulse widths in µs, LOW below HIGH, or fit"),
    }
}

/// The ESC efficiency law a motor fit takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EscFormArg {
    /// One efficiency at every step.
    Constant,
    /// Gong et al.'s `η = a0·δ + b·I + c0` (MODELS (20) at one supply voltage).
    Gong,
}

#[derive(Debug, Args)]
pub struct MotorFitArgs {
    /// Thrust-stand logs of the motor (Tyto/RCbenchmark CSV or plain CSV with units in the
    /// headers); torque is needed.
    #[arg(long, num_args = 1.., required = true)]
    pub bench: Vec<PathBuf>,
    /// The motor's Kv, RPM/V (a datasheet's): the ESC's end points are then fitted. The
    /// stand cannot tell Kv from the ESC's duty, so give this or --esc-endpoints.
    #[arg(long, allow_hyphen_values = true)]
    pub kv: Option<f64>,
    /// The ESC's calibrated end points, µs, `LOW,HIGH`: Kv is then fitted.
    #[arg(long)]
    pub esc_endpoints: Option<String>,
    /// The ESC's efficiency law to fit.
    /// (constant by default: Gong's three terms fitted on a dozen steps of one run can
    /// pass 1 at another run's light loads, which the circuit refuses).
    #[arg(long, value_enum, default_value = "constant")]
    pub esc_efficiency: EscFormArg,
    /// Fit the first-order motor only (skip trying R2, i1, i2).
    #[arg(long)]
    pub first_order: bool,
    /// Which steps to fit on (`odd`/`even`: half of them, to check on the other half with
    /// `tailless drive check --rows`).
    #[arg(long, value_enum, default_value = "all")]
    pub rows: HalfArg,
    /// The motor's rated current (A, mA); default 1.5 × the highest current measured.
    #[arg(long, value_parser = units::current_a, allow_hyphen_values = true)]
    pub max_current: Option<f64>,
    /// Write the motor file here (TOML: `[motor]` and `[esc]`, usable as
    /// `tailless drive check --motor`, or pasted into a drive file).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum DriveCommand {
    /// Each bench step's throttle and bus voltage through the drive model: predicted RPM,
    /// thrust, torque, current and power beside the measured, with the residuals.
    Check(DriveCheckArgs),
}

#[derive(Debug, Args)]
pub struct DriveCheckArgs {
    /// Drive file (its battery and wire are replaced by the bench's source).
    #[arg(long)]
    pub drive: PathBuf,
    /// Thrust-stand logs: Tyto/RCbenchmark CSV exports or plain CSV with units in the
    /// headers (`throttle_us,rpm,thrust_n,torque_nm,voltage_v,current_a`).
    #[arg(long, num_args = 1.., required = true)]
    pub bench: Vec<PathBuf>,
    /// The source: `measured` (each row's bus voltage) or a supply `VOLTS[,OHMS]`
    /// (e.g. `24V,0.05ohm`; bare numbers are V and Ω).
    #[arg(long, default_value = "measured")]
    pub supply: String,
    /// The ESC's throttle end points, µs: `drive` (the drive's or motor file's
    /// `esc.throttle_endpoints_us`, else 1000,2000), `LOW,HIGH`; or `fit`: each run's own, from
    /// its steps' duty as the drive's motor shows it (speed and torque through the
    /// motor's equations give its voltage).
    #[arg(long, default_value = "drive")]
    pub esc_endpoints: String,
    /// The ESC's efficiency: `drive` (the drive file's), a constant in (0, 1], or `fit`:
    /// Gong's throttle law (MODELS (20)) fitted on each run, from its steps' efficiency as
    /// the drive's motor shows it (the motor's voltage and current from the measured
    /// speed and torque, over the ESC's input power).
    #[arg(long, default_value = "drive")]
    pub esc_efficiency: String,
    /// A motor file (`tailless motor fit`'s) in place of the drive's motor and its ESC's
    /// law.
    #[arg(long)]
    pub motor: Option<PathBuf>,
    /// Which steps to check (`odd`/`even`: the half a motor fit on the other left out).
    #[arg(long, value_enum, default_value = "all")]
    pub rows: HalfArg,
    /// Air density at the stand, kg/m³ (the logs do not record it).
    #[arg(long, default_value_t = 1.225, allow_hyphen_values = true)]
    pub density: f64,
    /// Air temperature at the stand (C, K, F; bare number: °C).
    #[arg(long, default_value = "15C", value_parser = units::temperature_k, allow_hyphen_values = true)]
    pub temperature: f64,
    /// Write one row per bench step: throttle, bus_voltage_v, measured_/predicted_ pairs.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write measured and predicted RPM, thrust and current against throttle as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct EstimateArgs {
    /// Cell TOML file, or a built-in cell (default li-ion-8000-16c); with --vehicle, the
    /// vehicle's own.
    #[arg(long)]
    pub cell: Option<String>,
    /// Vehicle (TOML or bundle; `--bundle` says the same): its pack, and its tables for
    /// the loiter and cruise times, the range and the return margin.
    #[arg(long, visible_alias = "bundle")]
    pub vehicle: Option<PathBuf>,
    /// The cell file (TOML or built-in) the estimators are given instead of the vehicle's,
    /// which the pack still is: the wrong cell file, a fault case the health flag is for.
    #[arg(long, requires = "vehicle")]
    pub estimator_cell: Option<String>,
    /// 1σ of the current sensor's offset the estimator allows, A (0: the sensor has none,
    /// and the offset is not a state). Default: 0 for a lab discharge CSV (a cycler's
    /// current), 0.5 A for a flight log or a simulated mission (a power module's).
    #[arg(long, value_parser = units::number)]
    pub offset_sigma: Option<f64>,
    /// Which of the cell file's models the estimator filters on: auto (its [ecm] tables
    /// when it has them: the six-state table filter; else Tremblay's), tremblay or ecm.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: CellModelArg,
    /// Cells in series and in parallel (default: the log's `# pack = 4S2P`, a ULog's
    /// `cell_count`, the vehicle's pack, else 1S1P; parallel 1 for a flight log).
    #[arg(long)]
    pub series: Option<u16>,
    #[arg(long)]
    pub parallel: Option<u16>,
    /// The log: discharge CSV (time_s,current_a,voltage_v,temperature_c), PX4 ULog (.ulg:
    /// battery_status) or ArduPilot DataFlash (.bin: BAT), told apart by their first bytes.
    #[arg(long, required_unless_present = "mission", conflicts_with = "mission")]
    pub log: Option<PathBuf>,
    /// Instead of a log: fly this mission through the core with --vehicle and replay what
    /// its sensors would have read (with --noise-*, --current-offset, --temperature-offset).
    #[arg(long, requires = "vehicle")]
    pub mission: Option<PathBuf>,
    /// The simulated sensors' noise, 1σ: pack voltage (V) and pack current (A).
    #[arg(long, default_value = "0.05V", value_parser = units::voltage_v, allow_hyphen_values = true)]
    pub noise_voltage: f64,
    #[arg(long, default_value = "0.3", value_parser = units::number, allow_hyphen_values = true)]
    pub noise_current: f64,
    /// A colder or warmer day for the simulated mission: added to the standard atmosphere's
    /// temperature (K, C, F differences).
    #[arg(long, value_parser = units::temperature_delta_k, allow_hyphen_values = true)]
    pub temperature_offset: Option<f64>,
    /// The air's temperature where a flight log has no battery temperature (C, K, F).
    #[arg(long, default_value = "25C", value_parser = units::temperature_k, allow_hyphen_values = true)]
    pub ambient: f64,
    /// Write the samples as the estimators take them (time_s, pack_voltage_v,
    /// pack_current_a, temperature_k, each exactly) for a C or firmware replay.
    #[arg(long)]
    pub samples_csv: Option<PathBuf>,
    /// Added to the log's current before the estimators see it (A, pack): a biased sensor.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub current_offset: f64,
    /// PX4's BAT1_V_EMPTY and BAT1_V_CHARGED (V a cell) and BAT1_R_INTERNAL (ohm; negative:
    /// estimated online).
    #[arg(long, default_value_t = 3.5, allow_hyphen_values = true)]
    pub px4_v_empty: f64,
    #[arg(long, default_value_t = 4.05, allow_hyphen_values = true)]
    pub px4_v_charged: f64,
    #[arg(long, default_value_t = -1.0, allow_hyphen_values = true)]
    pub px4_r_internal: f64,
    /// One row per sample: time, each estimator's state of charge, remaining charge and
    /// time, and the truth where the log runs to empty.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Predicted against true remaining time.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Each estimator's remaining-charge error (% of the pack) against the log's
    /// discharged fraction, where it runs to empty, as SVG.
    #[arg(long)]
    pub charge_svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct GeometryArgs {
    /// Aircraft file (TOML), e.g. tables/itu-tailless/aircraft.toml.
    pub aircraft: PathBuf,
    /// Write overhead and front views.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct MassArgs {
    /// Aircraft file (TOML).
    pub aircraft: PathBuf,
    /// Leave out every component marked payload.
    #[arg(long)]
    pub without_payload: bool,
    /// Write the mass table as an AVL .mass file.
    #[arg(long)]
    pub avl: Option<PathBuf>,
    /// Write an overhead mass-distribution plot (circles by mass, CG marked).
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PackArgs {
    /// Aircraft file (TOML) with [packing] and [cell].
    pub aircraft: PathBuf,
    /// Write the planform with the regions' cells.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct BundleArgs {
    /// Vehicle file (TOML).
    #[arg(long)]
    pub vehicle: PathBuf,
    /// Output bundle.
    #[arg(short, long)]
    pub output: PathBuf,
}

#[derive(Debug, Args)]
pub struct MissionArgs {
    /// Vehicle file (TOML) or bundle (.bin), e.g. tables/itu-tailless/vehicle.toml.
    #[arg(long)]
    pub vehicle: PathBuf,
    /// Mission file (TOML), e.g. tables/itu-tailless/mission.toml.
    #[arg(long)]
    pub mission: PathBuf,
    /// Write every step as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write altitude, airspeed, cell voltage, pack current and capacity against time.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PerfArgs {
    /// Vehicle file (TOML).
    #[arg(long)]
    pub vehicle: PathBuf,
    /// Geopotential altitude (m, ft, km).
    #[arg(long, default_value = "0", value_parser = units::length_m, allow_hyphen_values = true)]
    pub altitude: f64,
    /// Sea-level temperature above standard (K, C, F).
    #[arg(long, default_value = "0", value_parser = units::temperature_delta_k, allow_hyphen_values = true)]
    pub temperature_offset: f64,
    /// Pack capacity already used (Ah, mAh).
    #[arg(long, default_value = "0", value_parser = units::capacity_ah, allow_hyphen_values = true)]
    pub capacity_used: f64,
    /// Throttle in [0, 1] (max-speed, climb, ceiling).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub throttle: f64,
}

#[derive(Debug, Subcommand)]
pub enum PerformanceCommand {
    /// Maximum level speed at a throttle, with the thrust required and available curves.
    MaxSpeed(PerfArgs),
    /// Steady climb at an airspeed and throttle (default airspeed: minimum power).
    Climb {
        #[command(flatten)]
        common: PerfArgs,
        /// True airspeed (m/s, ft/s, kt, km/h, mph).
        #[arg(long, value_parser = units::speed_m_s, allow_hyphen_values = true)]
        airspeed: Option<f64>,
    },
    /// Service ceiling: where the best climb rate at a throttle falls to 100 ft/min.
    Ceiling(PerfArgs),
    /// Stall, minimum-power and minimum-thrust speeds.
    Stall(PerfArgs),
    /// Electric Breguet endurance and range, with the optimal battery fractions.
    Breguet {
        #[command(flatten)]
        common: PerfArgs,
        /// Fraction of the pack's energy used.
        #[arg(long, default_value_t = 0.8)]
        usable: f64,
    },
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct PropulsionArgs {
    #[command(subcommand)]
    pub sweep: Option<PropulsionCommand>,
    #[command(flatten)]
    pub point: PointArgs,
}

#[derive(Debug, Subcommand)]
pub enum PropulsionCommand {
    /// Sweep airspeed (at a throttle) or throttle (at an airspeed): CSV and SVG.
    Sweep(SweepArgs),
    /// The reduced-order component models: coefficients, valid ranges, R².
    Regressions,
}

#[derive(Debug, Args)]
pub struct FlightArgs {
    /// Drive file (TOML): pack, wire, ESC, motor, gearbox, propeller
    /// (example: tables/itu-tailless/drive.toml).
    #[arg(long)]
    pub drive: Option<PathBuf>,
    /// Geopotential altitude (m, ft, km).
    #[arg(long, default_value = "0", value_parser = units::length_m, allow_hyphen_values = true)]
    pub altitude: f64,
    /// Ambient (and cell) temperature (C, K, F); default: the standard atmosphere's.
    #[arg(long, value_parser = units::temperature_k, allow_hyphen_values = true)]
    pub temperature: Option<f64>,
    /// Pack capacity already used (Ah, mAh).
    #[arg(long, default_value = "0", value_parser = units::capacity_ah, allow_hyphen_values = true)]
    pub capacity_used: f64,
}

#[derive(Debug, Args)]
#[group(id = "prescribed", required = false, multiple = false)]
pub struct PointArgs {
    #[command(flatten)]
    pub flight: FlightArgs,
    /// Total thrust of all drives (N, lbf, kgf, gf).
    #[arg(long, value_parser = units::force_n, group = "prescribed", allow_hyphen_values = true)]
    pub thrust: Option<f64>,
    /// Throttle in [0, 1].
    #[arg(long, group = "prescribed", allow_hyphen_values = true)]
    pub throttle: Option<f64>,
    /// True airspeed (m/s, ft/s, kt, km/h, mph).
    #[arg(long, default_value = "0", value_parser = units::speed_m_s, allow_hyphen_values = true)]
    pub airspeed: f64,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub flight: FlightArgs,
    /// Airspeeds `a..b:step` (m/s unless a unit is given), or one airspeed when sweeping throttle.
    #[arg(long, default_value = "0..30:2")]
    pub airspeed: String,
    /// Throttle `a..b:step`, or one throttle when sweeping airspeed.
    #[arg(long, default_value = "1")]
    pub throttle: String,
    /// Write the sweep as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write thrust, current and efficiency against the swept variable as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct AtmosphereArgs {
    /// Geopotential altitude (m, ft, km; bare number: m).
    #[arg(long, default_value = "0", value_parser = units::length_m, allow_hyphen_values = true)]
    pub altitude: f64,
    /// Sea-level temperature above standard (K, C, F; bare number: K).
    #[arg(long, default_value = "0", value_parser = units::temperature_delta_k, allow_hyphen_values = true)]
    pub temperature_offset: f64,
}

#[derive(Debug, Args)]
pub struct CellArg {
    /// Cell TOML file, or a built-in cell: generic-li-ion, lipo-enertech-2280, molicel-p42a,
    /// li-ion-8000-16c, panasonic-18650pf, efset-18650.
    #[arg(long, default_value = DEFAULT_CELL)]
    pub cell: String,
}

/// Which of a cell file's models answers (`--model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CellModelArg {
    /// The tabulated equivalent circuit when the file has `[ecm]`, else Tremblay's.
    Auto,
    /// Tremblay–Dessaint's `[params]`.
    Tremblay,
    /// The `[ecm]` tables (an error without them).
    Ecm,
}

impl From<CellModelArg> for tailless_formats::cellfile::CellModel {
    fn from(a: CellModelArg) -> Self {
        match a {
            CellModelArg::Auto => Self::Auto,
            CellModelArg::Tremblay => Self::Tremblay,
            CellModelArg::Ecm => Self::Ecm,
        }
    }
}

#[derive(Debug, Subcommand)]
pub enum BatteryCommand {
    /// Constant-current discharge curves of a cell, to its cutoff.
    Curve(CurveArgs),
    /// Capacity used and state of charge from a measured voltage and current.
    Soc(SocArgs),
    /// How well a cell predicts measured discharges (CSV logs).
    Check(CheckArgs),
    /// Fit cell parameters to measured discharges (CSV logs), all files at once.
    Fit(Box<FitArgs>),
    /// Charge and energy a cell delivers to its cutoff at constant loads and temperatures.
    Capacity(CapacityArgs),
}

#[derive(Debug, Args)]
pub struct CapacityArgs {
    #[command(flatten)]
    pub cell: CellArg,
    /// Which of the cell file's models: auto (its [ecm] tables when it has them), tremblay
    /// or ecm.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: CellModelArg,
    /// Discharge current(s): A, mA, or C-rate ("2C"); comma-separated.
    #[arg(long, default_value = "1C", value_parser = units::current, value_delimiter = ',', num_args = 1..)]
    pub current: Vec<Current>,
    /// Cell temperature(s) (C, K, F; bare number: °C); comma-separated.
    #[arg(long, default_value = "25C", value_parser = units::temperature_k, value_delimiter = ',', allow_hyphen_values = true)]
    pub temperature: Vec<f64>,
    /// State of charge to start from, rested: a fraction (0.6) or percent (60%).
    #[arg(long, default_value = "100%", value_parser = fraction)]
    pub from_soc: f64,
    /// Write the answers as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

fn fraction(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (v, scale) = match t.strip_suffix('%') {
        Some(p) => (p.trim(), 0.01),
        None => (t, 1.0),
    };
    let v: f64 = v
        .parse()
        .map_err(|_| format!("'{s}' is not a state of charge such as 0.6 or 60%"))?;
    let v = v * scale;
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("state of charge '{s}' is outside 0–100 %"))
    }
}

#[derive(Debug, Args)]
pub struct CurveArgs {
    #[command(flatten)]
    pub cell: CellArg,
    /// Which of the cell file's models: auto (its [ecm] tables when it has them), tremblay
    /// or ecm.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: CellModelArg,
    /// Discharge current(s): A, mA, or C-rate ("2C"); repeat or separate by commas.
    #[arg(long, default_value = "1C", value_parser = units::current, value_delimiter = ',', num_args = 1..)]
    pub current: Vec<Current>,
    /// Cell temperature (C, K, F; bare number: °C).
    #[arg(long, default_value = "25C", value_parser = units::temperature_k, allow_hyphen_values = true)]
    pub temperature: f64,
    /// Points per curve.
    #[arg(long, default_value_t = 101, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub points: u32,
    /// Write the curves as CSV (current_a,capacity_ah,voltage_v).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Write a plot of the curves.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct SocArgs {
    #[command(flatten)]
    pub cell: CellArg,
    /// Which of the cell file's models: auto (its [ecm] tables when it has them, the
    /// branches settled at the current), tremblay or ecm.
    #[arg(long, value_enum, default_value = "auto")]
    pub model: CellModelArg,
    /// Measured cell terminal voltage (V, mV).
    #[arg(long, value_parser = units::voltage_v, allow_hyphen_values = true)]
    pub voltage: f64,
    /// Cell current while measuring: A, mA or C-rate.
    #[arg(long, value_parser = units::current, allow_hyphen_values = true)]
    pub current: Current,
    /// Cell temperature (C, K, F; bare number: °C).
    #[arg(long, default_value = "25C", value_parser = units::temperature_k, allow_hyphen_values = true)]
    pub temperature: f64,
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    #[command(flatten)]
    pub cell: CellArg,
    /// Discharge logs: CSV with header time_s,current_a,voltage_v,temperature_c (charge
    /// negative; `# pack = 4S2P` for a pack's log).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Write a plot of the model against the data.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Write every sample with the model's voltage and the error, as CSV (a cell with
    /// [ecm] tables: theirs, then the Tremblay cell's in tremblay_v, tremblay_error_mv).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct FitArgs {
    /// Discharge logs of one cell type: CSV with header time_s,current_a,voltage_v,temperature_c
    /// (charge negative; `# pack = 4S2P` for a pack's log).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Nominal capacity (Ah, mAh): the start of the capacity fit.
    #[arg(long, value_parser = units::capacity_ah, allow_hyphen_values = true)]
    pub nominal_capacity: Option<f64>,
    /// Cutoff voltage (V, mV); default: the lowest voltage in the logs.
    #[arg(long, value_parser = units::voltage_v, allow_hyphen_values = true)]
    pub cutoff: Option<f64>,
    /// Maximum continuous discharge rate from the datasheet, 1/h ("10" or "10C").
    #[arg(long, value_parser = c_rating, allow_hyphen_values = true)]
    pub c_rating: Option<f64>,
    /// Datasheet internal resistance (ohm, mohm): the resistance prior.
    #[arg(long, value_parser = units::resistance_ohm, allow_hyphen_values = true)]
    pub resistance: Option<f64>,
    /// Fix the Peukert exponent instead of fitting it.
    #[arg(long, allow_hyphen_values = true)]
    pub peukert: Option<f64>,
    /// Cell mass for the fitted cell file (kg, g, lb, oz).
    #[arg(long, value_parser = units::mass_kg, allow_hyphen_values = true)]
    pub mass: Option<f64>,
    /// Polarization dynamics to fit as well (for logs whose current changes: pulse tests,
    /// drive cycles): none, filter (Tremblay–Dessaint's resistance on the filtered
    /// current), rc (one RC branch), rc2 (two) or both (the filter and one RC branch).
    #[arg(long, default_value = "none", value_parser = ["none", "filter", "rc", "rc2", "both"])]
    pub dynamics: String,
    /// Which model: tremblay (the thesis's equations), ecm (tables of OCV, R0 and RC
    /// branches over charge and temperature, beside the Tremblay fit) or auto (ecm when
    /// the logs carry current steps or several temperatures).
    #[arg(long, default_value = "auto", value_parser = ["auto", "tremblay", "ecm"])]
    pub model: String,
    /// RC branches of the equivalent circuit (1 or 2).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u8).range(1..=2))]
    pub branches: u8,
    /// Write the fitted tables (OCV, R0, R1 against charge, one curve per temperature).
    #[arg(long)]
    pub tables_svg: Option<PathBuf>,
    /// How much each file counts, one per file in order, comma-separated (default 1 each;
    /// a file's count is also evened out by its length).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub weight: Vec<f64>,
    /// Fit the cell's heat capacity and thermal resistance too, its temperature a state
    /// heated by its losses: from a log's `# chamber_c = 25` line as the ambient, its
    /// temperature_c then the cell's measured one (fitted to as well); without that line,
    /// temperature_c is taken as the ambient's (a climate chamber's).
    #[arg(long)]
    pub ambient: bool,
    /// Write the fitted cell as a cell TOML file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Name for the fitted cell.
    #[arg(long, default_value = "fitted cell")]
    pub name: String,
    /// Chemistry for the fitted cell file.
    #[arg(long, default_value = "li-ion")]
    pub chemistry: String,
    /// Write a plot of the fit against the data.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Write every sample with the fitted model's voltage and the error, as CSV (when
    /// the tables are fitted: theirs, then the Tremblay fit's in tremblay_v, tremblay_error_mv).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// A line for the cell file's header comment (where the logs come from); repeatable.
    #[arg(long)]
    pub note: Vec<String>,
}

fn c_rating(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .trim_end_matches(['C', 'c'])
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a C rating such as 10 or 10C"))?;
    if v > 0.0 && v.is_finite() {
        Ok(v)
    } else {
        Err(format!("C rating '{s}' must be positive"))
    }
}

#[derive(Debug, Subcommand)]
pub enum PropCommand {
    /// Thrust, torque, power and efficiency at one airspeed and RPM.
    Point(PropPointArgs),
    /// A map over RPM × airspeed (or × advance ratio) as CSV, with CT/CP/η plots.
    Map(PropMapArgs),
    /// The solver against UIUC wind-tunnel files and APC PER3 tables: error per RPM.
    Check(PropCheckArgs),
    /// The blade geometry (measured or parametric) and its XROTOR deck.
    Geometry(PropGeometryArgs),
    /// A blade-section family from Xfoil: an airfoil re-proportioned to each thickness
    /// and camber, a polar at each Reynolds number, the section model fitted to each (the
    /// CSV `prop` reads along the blade).
    Sections(PropSectionsArgs),
    /// The parametric propeller's regressions: coefficients and R² per style, mass laws.
    Regressions,
}

/// Which propeller, in what air, solved by what.
#[derive(Debug, Args)]
pub struct PropellerArgs {
    /// Measured geometry: UIUC `*_geom.txt`, APC `*-PERF.PE0` or an XROTOR deck (`.xrotor`).
    #[arg(long, conflicts_with_all = ["pitch", "solidity_scale"])]
    pub geometry: Option<PathBuf>,
    /// Diameter (in, m, mm): the parametric propeller's, or a UIUC geometry's whose name
    /// does not say it.
    #[arg(long, value_parser = units::length_m, allow_hyphen_values = true)]
    pub diameter: Option<f64>,
    /// Pitch (in, m, mm) of the parametric propeller.
    #[arg(long, value_parser = units::length_m, requires = "diameter", allow_hyphen_values = true)]
    pub pitch: Option<f64>,
    /// Number of blades (parametric).
    #[arg(long, default_value = "2")]
    pub blades: u32,
    /// Blade style: apce (APC thin electric, the default) or apcsf (APC slow flyer). The
    /// parametric geometry follows its measured shapes; with --geometry it picks the
    /// section model (default: from the file name's prefix).
    #[arg(long)]
    pub style: Option<String>,
    /// Hub radius (in, m, mm); default 15 % of the tip radius.
    #[arg(long, value_parser = units::length_m, allow_hyphen_values = true)]
    pub hub_radius: Option<f64>,
    /// Chord multiplier on the style's chord distribution.
    #[arg(long, allow_hyphen_values = true)]
    pub solidity_scale: Option<f64>,
    /// Fit the parametric regressions without these measured propellers (e.g. apce_11x7),
    /// to check the parametric model on a propeller it has not seen.
    #[arg(long, num_args = 1.., requires = "pitch")]
    pub hold_out: Vec<String>,
    /// Blade material for the mass estimate: plastic, nylon, carbon, wood.
    #[arg(long, default_value = "plastic")]
    pub material: String,
    /// Blade section parameters (TOML with the fields of `prop geometry --json`'s
    /// `section`); default: the style's (Clark Y, thesis Table 15).
    #[arg(long)]
    pub section: Option<PathBuf>,
    /// Xfoil polars (PACC files) of the blade airfoil: the section model is fitted to them.
    #[arg(long, num_args = 1.., conflicts_with = "section")]
    pub polar: Vec<PathBuf>,
    /// Sections along the blade: `family` (the committed Clark Y family read at each
    /// element's thickness and Reynolds number, with rotational stall delay), `single`
    /// (one section model for the whole blade, as before), or a family CSV of
    /// `prop sections`. A deck, --section or --polar gives one section.
    #[arg(long, default_value = "family", conflicts_with_all = ["section", "polar"])]
    pub blade_sections: String,
    /// Geopotential altitude (m, ft, km) of the standard atmosphere.
    #[arg(long, default_value = "0", value_parser = units::length_m, allow_hyphen_values = true)]
    pub altitude: f64,
    /// Sea-level temperature above standard (K, C, F; bare number: K).
    #[arg(long, default_value = "0", value_parser = units::temperature_delta_k, allow_hyphen_values = true)]
    pub temperature_offset: f64,
    /// Run the real XROTOR at this path (default: `xrotor` on PATH if there is one,
    /// else the native solver).
    #[arg(long)]
    pub xrotor: Option<PathBuf>,
    /// Use the native solver even when `xrotor` is on PATH.
    #[arg(long, conflicts_with = "xrotor")]
    pub native: bool,
    /// Longest an XROTOR session may run, s.
    #[arg(long, default_value = "300", allow_hyphen_values = true)]
    pub xrotor_timeout: f64,
    /// Where XROTOR's deck, scripts and outputs are kept (default: beside the output,
    /// or ./xrotor-run).
    #[arg(long)]
    pub work_dir: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PropPointArgs {
    #[command(flatten)]
    pub propeller: PropellerArgs,
    /// Rotational speed, RPM.
    #[arg(long, allow_hyphen_values = true)]
    pub rpm: f64,
    /// True airspeed (m/s, ft/s, kt, km/h, mph).
    #[arg(long, default_value = "0", value_parser = units::speed_m_s, allow_hyphen_values = true)]
    pub airspeed: f64,
}

#[derive(Debug, Args)]
pub struct PropMapArgs {
    #[command(flatten)]
    pub propeller: PropellerArgs,
    /// Speeds `a..b:step`, RPM.
    #[arg(long, default_value = "2000..9000:500")]
    pub rpm: String,
    /// Airspeeds `a..b:step` (m/s unless a unit is given).
    #[arg(long, conflicts_with = "advance_ratio")]
    pub airspeed: Option<String>,
    /// Advance ratios `a..b:step` instead of airspeeds: the same J range at every RPM,
    /// which is what a map for the core wants.
    #[arg(long)]
    pub advance_ratio: Option<String>,
    /// The map CSV (airspeed_m_s,rpm,thrust_n,torque_nm,…), as drive files read it.
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// CT, CP and η against J for several RPMs, as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// UIUC performance files to overlay on the plot, with the solver at their RPMs.
    #[arg(long, num_args = 1..)]
    pub measured: Vec<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PropCheckArgs {
    #[command(flatten)]
    pub propeller: PropellerArgs,
    /// Every propeller of this directory (UIUC runs, `*_geom.txt`, APC `*-PERF.PE0`)
    /// from each geometry source it has: one table of CT, CP and peak-η errors per
    /// source (the propeller options other than air are ignored).
    #[arg(long, conflicts_with_all = ["measured", "apc"])]
    pub survey: Option<PathBuf>,
    /// UIUC performance files (`*_<rpm>.txt`, `*_static_*.txt`).
    #[arg(long, num_args = 1..)]
    pub measured: Vec<PathBuf>,
    /// APC PER3 performance files.
    #[arg(long, num_args = 1..)]
    pub apc: Vec<PathBuf>,
    /// RPM band of the PER3 blocks compared, `a..b`.
    #[arg(long, default_value = "2000..10000")]
    pub apc_rpm: String,
    /// CT and CP against J, measured and computed, as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PropGeometryArgs {
    #[command(flatten)]
    pub propeller: PropellerArgs,
    /// Write the XROTOR deck for this blade here.
    #[arg(long)]
    pub deck: Option<PathBuf>,
    /// c/R and β against r/R as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PropSectionsArgs {
    /// The family's airfoil (Selig or Lednicer .dat).
    pub airfoil: PathBuf,
    /// The family CSV to write (thickness,camber,reynolds,… one row a polar).
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Sheets as `t/c:camber`, comma-separated (default: the committed family's, thin
    /// electric and slow flyer).
    #[arg(long, value_delimiter = ',')]
    pub sheet: Vec<String>,
    /// Reynolds numbers, comma-separated (default: the committed family's, 2e4…6e5).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub re: Vec<f64>,
    /// e^N amplification at which the boundary layer goes turbulent (the committed
    /// family's 7: a propeller blade meets the wake of the one ahead).
    #[arg(long, default_value = "7", allow_hyphen_values = true)]
    pub ncrit: f64,
    /// The xfoil executable (default: `xfoil` on PATH).
    #[arg(long)]
    pub xfoil: Option<PathBuf>,
    /// Longest one Xfoil session may run, s.
    #[arg(long, default_value = "60", allow_hyphen_values = true)]
    pub timeout: f64,
    /// Where each polar's files are kept, and the cache (default ./sections-run).
    #[arg(long, default_value = "sections-run")]
    pub work_dir: PathBuf,
    /// cl0, CDmin and CLmax against Reynolds number per sheet, as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PolarArgs {
    /// Airfoil coordinates (Selig or Lednicer .dat).
    pub airfoil: PathBuf,
    /// Reynolds numbers, comma-separated (e.g. 1e5,2e5,4e5).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "200000",
        allow_hyphen_values = true
    )]
    pub re: Vec<f64>,
    /// Angles of attack `a..b:step`, degrees.
    #[arg(long, default_value = "-4..14:0.5", allow_hyphen_values = true)]
    pub alpha: String,
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    pub mach: f64,
    /// e^N transition amplification (9: a clean wind tunnel).
    #[arg(long, default_value = "9", allow_hyphen_values = true)]
    pub ncrit: f64,
    /// Forced transition on the upper and lower surfaces, chord fractions (1: free).
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    pub xtr_top: f64,
    #[arg(long, default_value = "1", allow_hyphen_values = true)]
    pub xtr_bottom: f64,
    /// Deflect a plain trailing-edge flap (an elevon) by this much, degrees, trailing
    /// edge down positive, before the run.
    #[arg(long, allow_hyphen_values = true)]
    pub flap_deflection: Option<f64>,
    /// The flap's hinge, chord fraction.
    #[arg(long, default_value = "0.75", allow_hyphen_values = true)]
    pub flap_hinge: f64,
    /// End each sweep up this many degrees past the highest cl so far (the first
    /// stall), in (0, 30]: for clmax without Xfoil's slow post-stall points.
    #[arg(long, allow_hyphen_values = true)]
    pub past_stall: Option<f64>,
    /// The xfoil executable (default: `xfoil` on PATH).
    #[arg(long)]
    pub xfoil: Option<PathBuf>,
    /// Longest one Xfoil session may run, s.
    #[arg(long, default_value = "120", allow_hyphen_values = true)]
    pub timeout: f64,
    /// Where each polar's script, output and PACC file are kept (default ./xfoil-run).
    #[arg(long, default_value = "xfoil-run")]
    pub work_dir: PathBuf,
    /// All polars as one CSV (re,alpha_deg,cl,cd,cm).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// cl–α, cd–cl and cm–α per Reynolds number, as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct AeroArgs {
    /// Aircraft file (TOML), e.g. tables/itu-tailless/aircraft.toml.
    pub aircraft: PathBuf,
    /// Trim level flight (pitch by elevon, roll by aileron); otherwise stick fixed at --alpha.
    #[arg(long)]
    pub trim: bool,
    /// True airspeed (m/s, ft/s, kt, km/h, mph).
    #[arg(long, default_value = "20", value_parser = units::speed_m_s, allow_hyphen_values = true)]
    pub airspeed: f64,
    /// Geopotential altitude (m, ft, km).
    #[arg(long, default_value = "0", value_parser = units::length_m, allow_hyphen_values = true)]
    pub altitude: f64,
    /// Bank angle of a trimmed turn (deg, rad): CL = W/(q·S·cos φ), yaw balanced by sideslip.
    #[arg(long, default_value = "0", value_parser = units::angle_rad, allow_hyphen_values = true, requires = "trim")]
    pub bank: f64,
    /// Flight-path angle of a trimmed steady climb (deg, rad): CL = W·cos γ/(q·S).
    #[arg(long, default_value = "0", value_parser = units::angle_rad, allow_hyphen_values = true, requires = "trim")]
    pub climb_angle: f64,
    /// Angle of attack for the stick-fixed case (deg, rad).
    #[arg(long, default_value = "0", value_parser = units::angle_rad, allow_hyphen_values = true)]
    pub alpha: f64,
    /// An AVL executable (default: `avl` on PATH, else optvl).
    #[arg(long)]
    pub avl: Option<PathBuf>,
    /// Python with optvl (default: python3 on PATH).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Longest one AVL process may run, s.
    #[arg(long, default_value = "120", allow_hyphen_values = true)]
    pub timeout: f64,
    /// Where the deck, mass file, request and reply are kept.
    #[arg(long, default_value = "aero-run")]
    pub work_dir: PathBuf,
}

#[derive(Debug, Args)]
pub struct TablesArgs {
    /// Aircraft file (TOML), e.g. tables/itu-tailless/aircraft.toml.
    pub aircraft: PathBuf,
    /// Output directory: bundle.bin, bundle.json, provenance.toml, tables.svg (and the
    /// cache/ and work/ the external runs keep).
    #[arg(long, short = 'o')]
    pub out: PathBuf,
    /// Altitude (m, ft) whose air the trimmed CD table's parasite drag is evaluated in.
    #[arg(long, default_value = "0", value_parser = units::length_m, allow_hyphen_values = true)]
    pub reference_altitude: f64,
    /// Laminar fraction of the wing's chord for skin friction, 0..1.
    #[arg(long, default_value = "0.5", allow_hyphen_values = true)]
    pub laminar_fraction: f64,
    /// Parasite drag not on the wing (pod, motor, gaps), referred to the wing area.
    #[arg(long, default_value = "0.005", allow_hyphen_values = true)]
    pub extra_cd0: f64,
    /// Reynolds number each strip's clmax is read at for stall: the MAC's (MODELS §8) or
    /// the strip's own chord (tips stall first).
    #[arg(long, value_enum, default_value = "mac")]
    pub stall_reynolds: StallReynoldsArg,
    /// The wing's viscous drag in the trimmed CD table: the flat-plate buildup on the MAC
    /// (the same at every CL), or each AVL strip's Xfoil section cd at its own cl and
    /// Reynolds number. bundle.json carries both either way.
    #[arg(long, value_enum, default_value = "buildup")]
    pub viscous: ViscousArg,
    /// How much of each section polar Xfoil is asked for: whole (α −4° to 18° every
    /// 0.5°), or to-stall, only what clmax needs (2° steps to the first stall, then every
    /// 0.5° from 2° below it to 2° past it; a third of the work on MH 78, buildup drag
    /// only). clmax is then the first stall's, which at a low Reynolds number can be below
    /// the whole sweep's when Xfoil finds a higher branch past the stall.
    #[arg(long, value_enum, default_value = "whole")]
    pub polars: PolarsArg,
    #[command(flatten)]
    pub tools: ToolArgs,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum PolarsArg {
    Whole,
    ToStall,
}

impl From<PolarsArg> for tailless_pipeline::PolarExtent {
    fn from(v: PolarsArg) -> Self {
        match v {
            PolarsArg::Whole => Self::Whole,
            PolarsArg::ToStall => Self::ToStall,
        }
    }
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum ViscousArg {
    Buildup,
    Strips,
}

impl From<ViscousArg> for tailless_pipeline::Viscous {
    fn from(v: ViscousArg) -> Self {
        match v {
            ViscousArg::Buildup => Self::Buildup,
            ViscousArg::Strips => Self::Strips,
        }
    }
}

/// The external programs the aerodynamic chain runs.
#[derive(Debug, Clone, Args)]
pub struct ToolArgs {
    /// The xfoil executable (default: `xfoil` on PATH).
    #[arg(long)]
    pub xfoil: Option<PathBuf>,
    /// An AVL executable (default: `avl` on PATH, else optvl).
    #[arg(long)]
    pub avl: Option<PathBuf>,
    /// Python with optvl for AVL (default: python3 on PATH).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Longest one external session may run, s.
    #[arg(long, default_value = "300", allow_hyphen_values = true)]
    pub timeout: f64,
}

#[derive(Debug, Args)]
pub struct StallArgs {
    /// Aircraft file (TOML).
    pub aircraft: PathBuf,
    /// Geopotential altitude (m, ft, km).
    #[arg(long, default_value = "0", value_parser = units::length_m, allow_hyphen_values = true)]
    pub altitude: f64,
    /// Where the runs and their cache are kept (as `tables -o` would).
    #[arg(long, default_value = "tables-run")]
    pub work_dir: PathBuf,
    /// Reynolds number each strip's clmax is read at: the MAC's or the strip's own.
    #[arg(long, value_enum, default_value = "mac")]
    pub stall_reynolds: StallReynoldsArg,
    #[command(flatten)]
    pub tools: ToolArgs,
}

/// Which Reynolds number a strip's clmax is read at for stall (`--stall-reynolds`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StallReynoldsArg {
    /// The flight's Reynolds number on the MAC, for every strip (MODELS §8).
    Mac,
    /// Each strip's own chord: tip strips, at lower Reynolds number, stall first.
    Strip,
}

impl From<StallReynoldsArg> for tailless_analyses::aero::tables::StallReynolds {
    fn from(a: StallReynoldsArg) -> Self {
        match a {
            StallReynoldsArg::Mac => Self::Mac,
            StallReynoldsArg::Strip => Self::Strip,
        }
    }
}
