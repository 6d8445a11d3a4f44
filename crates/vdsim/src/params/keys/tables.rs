//! The key definitions of the config's sections: the body, the run, the
//! initial state, the driver's selectors, the path and the log. (The tires'
//! keys are beside the tires, each law's beside its law.)

use super::{Fallback, Key, Kind};

use Fallback::{None as Absent, Required, Value};
use Kind::*;

const POSITIVE: &str = "finite and > 0";

/// `[vehicle]`: the body's keys (the tires' are [`crate::tire::KEYS`]).
#[rustfmt::skip]
pub const VEHICLE: [Key; 20] = [
    Key::new("vehicle", "m", Number, "kg", Required, POSITIVE, "vehicle mass"),
    Key::new("vehicle", "Izz", Number, "kg m^2", Required, POSITIVE, "yaw moment of inertia about the CG"),
    Key::new("vehicle", "L", Number, "m", Required, "finite, > 0, equal to a + b", "wheelbase"),
    Key::new("vehicle", "a", Number, "m", Required, POSITIVE, "CG to front axle"),
    Key::new("vehicle", "b", Number, "m", Required, POSITIVE, "CG to rear axle"),
    Key::new("vehicle", "d", Pair, "m", Absent, POSITIVE, "track widths [front, rear]; needed by fourwheel and load transfer"),
    Key::new("vehicle", "Re", Number, "m", Absent, POSITIVE, "effective rolling radius; needed by longitudinal = true"),
    Key::new("vehicle", "Jw", PerWheel, "kg m^2", Absent, POSITIVE, "spin inertia of each wheel; needed by longitudinal = true"),
    Key::new("vehicle", "drag", Number, "kg/m", Value("0.0"), ">= 0", "aerodynamic drag Cd A rho / 2: F = drag Ux^2, against the motion"),
    Key::new("vehicle", "CdA", Number, "m^2", Absent, ">= 0", "drag area Cd A, in place of drag: drag = rho_air CdA / 2"),
    Key::new("vehicle", "rho_air", Number, "kg/m^3", Value("1.225"), POSITIVE, "air density, with CdA and ClA"),
    Key::new("vehicle", "ClA", Number, "m^2", Value("0.0"), ">= 0", "downforce area Cl A: F_z = rho_air ClA Ux^2 / 2 on the axles (the loads, the lap's grip)"),
    Key::new("vehicle", "aero_front", Number, "1", Absent, "in [0, 1]", "the front axle's share of the downforce (absent: b / L, the static weight's)"),
    Key::new("vehicle", "rolling", Number, "1", Value("0.0"), ">= 0", "rolling-resistance coefficient: F = rolling m g"),
    Key::new("vehicle", "h", Number, "m", Absent, POSITIVE, "CG height; needed by load transfer"),
    Key::new("vehicle", "roll_share_front", Number, "1", Value("0.5"), "in [0, 1]", "front share of the roll stiffness (lateral load transfer)"),
    Key::new("vehicle", "width", Number, "m", Absent, POSITIVE, "overall body width; needed by the ISO 3888 courses"),
    Key::new("vehicle", "length", Number, "m", Absent, POSITIVE, "overall body length, for cone checks (absent: L + 1.5 m)"),
    Key::new("vehicle", "front_overhang", Number, "m", Absent, "finite", "front bumper ahead of the front axle, for cone checks (absent: the body centred on the CG)"),
    Key::new("vehicle", "steering_ratio", Number, "1", Absent, POSITIVE, "handwheel angle over road-wheel angle; needed where handwheel angles are spoken of"),
];

const INTEGRATORS: &[&str] = &["euler", "heun", "rk4", "dopri5"];
const DOPRI5: &[(&str, &str)] = &[("integrator", "dopri5")];

/// `[simulation]`.
#[rustfmt::skip]
pub const SIMULATION: [Key; 32] = [
    Key::new("simulation", "vmodel", Choice(&["bike", "fourwheel"]), "", Value("\"bike\""), "", "vehicle model"),
    Key::new("simulation", "tmodel", Choice(&["linear", "fiala", "fiala_coupled", "pacejka"]), "", Value("\"linear\""), "", "tire model"),
    Key::new("simulation", "speed", Other, "m/s", Value("20.0"), "finite and > 0", "forward speed Ux: a number, a table { t = [...], Ux = [...] } or { s = [...], Ux = [...] } (or from a file), or \"profile\" (the friction-limited speed along the path)"),
    Key::new("simulation", "g", Number, "m/s^2", Value("9.81"), POSITIVE, "gravitational acceleration"),
    Key::new("simulation", "dt", Number, "s", Value("0.001"), POSITIVE, "time step (the output grid's spacing)"),
    Key::new("simulation", "t_start", Other, "s", Value("0.0"), "finite, < t_end", "start time: a number, or \"data\" (the steer table's first time)"),
    Key::new("simulation", "t_end", Other, "s", Value("3.0"), "finite, > t_start", "end time: a number, or \"data\" (the steer table's last time)"),
    Key::new("simulation", "integrator", Choice(INTEGRATORS), "", Value("\"euler\""), "", "integration method"),
    Key::new("simulation", "small_angle", Flag, "", Value("false"), "", "slip angles by the small-angle approximation (no atan)"),
    Key::new("simulation", "v_low", Number, "m/s", Value("1.0"), POSITIVE, "speed below which slips are held finite (the low-speed treatment)"),
    Key::new("simulation", "output", Choice(&["grid", "steps"]), "", Value("\"grid\""), "", "what the adaptive method records: the dt grid, or every step"),
    Key::new("simulation", "longitudinal", Flag, "", Value("false"), "", "Ux and each wheel's spin as states (torques, slip ratios, Fx)"),
    Key::new("simulation", "loads", Choice(&["static", "transfer", "transfer_lagged", "transfer_state"]), "", Value("\"static\""), "", "normal loads: static, or with load transfer"),
    Key::new("simulation", "body", Choice(&["rigid", "roll_static", "roll", "roll_pitch"]), "", Value("\"rigid\""), "", "the sprung body: rigid (transfer split by roll_share_front), rolling quasi-statically on its roll stiffness and roll centres, rolling as a degree of freedom (states phi, p), or rolling and pitching (and theta, q)"),
    Key::new("simulation", "path_states", Flag, "", Value("false"), "", "the path coordinates s, e, dpsi as states instead of projections"),
    Key::new("simulation", "relaxation", Flag, "", Value("false"), "", "tire relaxation: the slips the tires see lag the kinematic ones"),
    Key::new("simulation", "output_format", Choice(&["csv", "parquet", "both"]), "", Value("\"csv\""), "", "the history's file format"),
    Key::new("simulation", "record_every", Count, "1", Value("1"), ">= 1", "record every n-th grid point"),
    Key::new("simulation", "record", Other, "", Absent, "names of the model's columns", "the columns to record (absent: all)"),
    Key::new("simulation", "rtol", Number, "1", Value("1e-6"), POSITIVE, "relative error tolerance of the adaptive method").with(DOPRI5),
    Key::new("simulation", "atol", Number, "1", Value("1e-9"), POSITIVE, "absolute error tolerance of the adaptive method").with(DOPRI5),
    Key::new("simulation", "h_max", Number, "s", Absent, POSITIVE, "largest step of the adaptive method (absent: no bound)").with(DOPRI5),
    Key::new("simulation", "h_init", Number, "s", Absent, POSITIVE, "first step of the adaptive method (absent: chosen from the problem)").with(DOPRI5),
    Key::new("simulation", "stop_when_stiff", Flag, "", Value("true"), "", "stop a run the adaptive method finds stiff").with(DOPRI5),
    Key::new("simulation", "mu_profile", Number, "1", Value("0.9"), "in (0, 1]", "share of the tires' friction the speed profile and the lap use"),
    Key::new("simulation", "v_max", Number, "m/s", Value("50.0"), POSITIVE, "the speed profile's and the lap's top speed"),
    Key::new("simulation", "ax_max", Number, "m/s^2", Value("3.0"), POSITIVE, "the speed profile's and the lap's largest drive acceleration"),
    Key::new("simulation", "ax_min", Number, "m/s^2", Value("-8.0"), "finite and < 0", "the speed profile's and the lap's largest braking (negative)"),
    Key::new("simulation", "gg_exponent", Number, "1", Value("2.0"), "in [1, 2]", "the g-g limit's combination exponent: 1 a diamond, 2 an ellipse (profile and lap)"),
    Key::new("simulation", "ggv", File, "", Absent, "CSV v_mps, ax_max_mps2, ay_max_mps2", "a g-g-v table in place of mu_profile times the tires' friction (profile and lap)"),
    Key::new("simulation", "drive_limit", File, "", Absent, "CSV v_mps, ax_max_machines_mps2", "the drive's largest acceleration against speed, in place of ax_max (profile and lap)"),
    Key::new("simulation", "P_max", Number, "W", Absent, POSITIVE, "the drive's largest power: a <= P_max / (m v) (profile and lap; absent: no limit)"),
];

/// `[initial]`: the state at the start.
#[rustfmt::skip]
pub const INITIAL: [Key; 9] = [
    Key::new("initial", "Uy", Number, "m/s", Value("0.0"), "finite", "lateral velocity"),
    Key::new("initial", "r", Angle, "rad/s", Value("0.0"), "finite", "yaw rate"),
    Key::new("initial", "Ux", Number, "m/s", Absent, "finite, >= 0", "forward velocity, with longitudinal = true (absent: the speed at t_start)"),
    Key::new("initial", "omega", PerWheel, "rad/s", Absent, "finite, >= 0", "each wheel's spin, with longitudinal = true (absent: rolling freely, Ux / Re)"),
    Key::new("initial", "E", Number, "m", Absent, "finite", "east position (absent: the path's start, or 0)"),
    Key::new("initial", "N", Number, "m", Absent, "finite", "north position (absent: the path's start, or 0)"),
    Key::new("initial", "psi", Angle, "rad", Absent, "finite", "heading, counter-clockwise from E (absent: the path's start, or 0)"),
    Key::new("initial", "phi", Angle, "rad", Value("0.0"), "finite, within +-0.5 rad", "the body's roll angle, with body = \"roll\""),
    Key::new("initial", "p", Angle, "rad/s", Value("0.0"), "finite", "the body's roll rate, with body = \"roll\""),
];

/// `[driver]`: the keys of every law (each mode's own are beside its law).
#[rustfmt::skip]
pub const DRIVER: [Key; 3] = [
    Key::new("driver", "steer_mode", Choice(&["step", "ramp", "sine", "data", "sine_dwell", "lanekeeping"]), "", Required, "", "the steering law"),
    Key::new("driver", "torque_mode", Choice(&["none", "constant", "step", "data", "speed_control"]), "", Value("\"none\""), "", "the torque law"),
    Key::new("driver", "e_abort", Number, "m", Value("10.0"), POSITIVE, "lateral error from the path at which a run stops"),
];

const SHAPE_CHOICES: &[&str] = &["straight", "circle", "iso3888-1", "iso3888-2"];

/// `[path]`: the path a run follows.
#[rustfmt::skip]
pub const PATH: [Key; 6] = [
    Key::new("path", "shape", Choice(SHAPE_CHOICES), "", Absent, "", "a built-in path (or give a file)"),
    Key::new("path", "file", File, "", Absent, "", "a CSV path: columns E, N (m) (or x, y: a raceline.csv), or s (m) and K (1/m)"),
    Key::new("path", "length", Number, "m", Value("1000.0"), POSITIVE, "length of the straight").with(&[("shape", "straight")]),
    Key::new("path", "radius", Number, "m", Required, "finite, not 0", "radius of the circle; positive turns left").with(&[("shape", "circle")]),
    Key::new("path", "line", Choice(&["centre", "least_curvature"]), "", Value("\"centre\""), "", "the line through the lane change's lanes").with(&[("shape", "iso3888-1"), ("shape", "iso3888-2")]),
    Key::new("path", "closed", Flag, "", Value("false"), "", "a path file is a closed track (s wraps around)"),
];

/// `[track]`: a race track (centre line and widths).
#[rustfmt::skip]
pub const TRACK: [Key; 2] = [
    Key::new("track", "file", File, "", Required, "", "the track, a CSV of x_m, y_m, w_tr_right_m, w_tr_left_m (the race-track database's format)"),
    Key::new("track", "closed", Flag, "", Value("true"), "", "the track is a closed circuit"),
];

/// `[log]`: a measured drive to replay and compare with.
#[rustfmt::skip]
pub const LOG: [Key; 6] = [
    Key::new("log", "file", File, "", Required, "", "the log, a CSV or MAT file of measured channels"),
    Key::new("log", "t_column", Text, "", Value("\"t\""), "", "the time column, s"),
    Key::new("log", "delta_column", Text, "", Value("\"delta\""), "", "the road-wheel steer column, rad"),
    Key::new("log", "Ux_column", Text, "", Value("\"Ux\""), "", "the forward speed column, m/s"),
    Key::new("log", "compare", Other, "", Absent, "names of the model's columns", "the channels to compare with the run (absent: every column the log and the model share)"),
    Key::new("log", "min_speed", Number, "m/s", Value("5.0"), ">= 0", "samples slower than this are left out of the comparison"),
];
