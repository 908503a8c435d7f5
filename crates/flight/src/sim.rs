//! One flight: the compiled launcher model driven by the environment,
//! propulsion, aerodynamics, guidance and control, as a first-order system.
//!
//! State: the launcher model's coordinates (position in the site's NED
//! frame, m; attitude quaternion, body → NED; slosh angles ψ_z[j,k],
//! ψ_y[j,k], rad; bending coordinates η, m) and velocities (u, v, w in m/s
//! and p, q, r in rad/s, body axes; the angle and modal rates), then the
//! control engine's gimbal angles δp, δy (rad) and the integrated attitude
//! errors (rad s).
//!
//! Forces, in body axes about the model's origin (the system's centre of
//! mass at equilibrium):
//! * gravity (WGS-84 with J2, plus the centrifugal term) through the model's
//!   gN, gE, gD; the Coriolis force −2 M Ω × v at the centre of mass
//!   ([`crate::environment::earth`]);
//! * the engines ([`crate::propulsion`]) at the thrust point, displaced and
//!   turned by bending;
//! * aerodynamics ([`crate::aerodynamics`]) with the air velocity `V − C W`
//!   (W the wind), at the centre of pressure;
//! * modal forces: each lateral force times the mode shape at its point.
//!
//! Slosh loads for output: [`crate::slosh`].
//!
//! A case with `slosh = false` locks the pendulums at rest (ψ = ψ̇ = 0: the
//! liquid moves with the tank as a rigid body) and one with `elasticity =
//! false` the bending modes; locked velocities are removed from the solve
//! (the reduced system `M_ff a_f = f_f` is the constrained motion).
//!
//! Quasi-static (residualized) bending modes (`quasi_static_modes` of a
//! case): a mode far above the control and slosh bands follows its loads
//! with no dynamics of its own. Its modal velocity and acceleration are
//! held at zero (locked, as above; the state's η stays 0) and its
//! coordinate is the static deflection of the free–free structure under
//! the modal force, with inertia relief (mean axes):
//!
//! `M_b ω_b² η_b = Q_b(η)`,   `Q_b = F_e,⊥ Φ_b(X_E) + F_a,⊥ Φ_b(X_cp)`,
//!
//! solved in closed form in each plane at every evaluation
//! ([`crate::closed_loop::bending_in_effect`]: the engine's lateral force is
//! affine in the thrust line's slope, a follower force).
//! Neglected, against the dynamic mode: the mode's own inertia and damping,
//! and the part of its equation that couples it to the pendulums (their
//! reaction `Σ m_s L Φ ψ̈`, about 1 % of the engine's modal force here) and
//! to the rotation of the axes (`−q² M_b η`, 10⁻⁶ of the stiffness). The
//! pendulums then see no elastic hinge acceleration from that mode.

use crate::aerodynamics::AirData;
use crate::closed_loop::{Frozen, LoopOutput, LoopState, closed_loop};
use crate::environment::atmosphere::{Air, us76};
use crate::environment::earth::Earth;
use crate::environment::wind::Wind;
use crate::guidance::{PitchCommand, Steering};
use crate::launcher::{Launcher, LauncherInputs, LauncherParameters, LauncherRates};
use crate::propulsion::{self, Thrust};
use crate::scenario::{Case, MODEL_BENDING, MODEL_MODES, MODEL_TANKS, Scenario};
use crate::slosh::{self, Bob, BodyMotion, Rates, SloshLoads};
use crate::vehicle::beam::Mode;
use crate::vehicle::schedule::{Rated, Schedule, q};
use eom_runtime::{Energy, EvalError, Model, System};
use nalgebra::{Quaternion, SMatrix, SVector, UnitQuaternion, Vector3};

/// Coordinates of the launcher model (its generated layout).
pub const NQ: usize = Launcher::NQ;
/// Velocities of the launcher model.
pub const NV: usize = Launcher::NV;
/// Whole flight state: model state, the two gimbal angles and the two
/// integrated attitude errors.
pub const NX: usize = NQ + NV + 4;
/// Index of the position's north component `xn` in the state (east `yn`
/// and down `zn` follow).
pub const XN: usize = Launcher::Q_XN.offset;
/// Index of the attitude quaternion's scalar part `e0` in the state
/// (`e1`, `e2`, `e3` follow).
pub const E0: usize = Launcher::Q_E0.offset;
/// Index of the first velocity (u) in the state.
pub const U: usize = NQ + Launcher::W_U.offset;
/// Index of the first pitch slosh angle ψ_z[0,0] in the state.
pub const PSI_Z: usize = Launcher::Q_PSI_Z.offset;
/// Index of the first yaw slosh angle ψ_y[0,0].
pub const PSI_Y: usize = Launcher::Q_PSI_Y.offset;
/// Index of the first bending coordinate η_y[0].
pub const ETA_Y: usize = Launcher::Q_ETA_Y.offset;
/// Index of the first bending coordinate η_z[0].
pub const ETA_Z: usize = Launcher::Q_ETA_Z.offset;
/// The velocity (index into `w`) of coordinate `c`, one of the slosh and
/// bending coordinates (index `PSI_Z` on): they keep their ordinary
/// velocities, in coordinate order, after the quasi-velocities.
pub const fn velocity_of(c: usize) -> usize {
    Launcher::W_PSI_Z.offset + (c - PSI_Z)
}

/// The coordinate of velocity `v` (index into `w`), from `W_PSI_Z` on:
/// the inverse of [`velocity_of`].
pub const fn coordinate_of(v: usize) -> usize {
    PSI_Z + (v - Launcher::W_PSI_Z.offset)
}

// The position's and the quaternion's components are adjacent, and the
// ordinary velocities follow their coordinates' order, so that
// `velocity_of` holds for every slosh and bending coordinate.
const _: () = {
    assert!(Launcher::Q_YN.offset == XN + 1 && Launcher::Q_ZN.offset == XN + 2);
    assert!(Launcher::Q_E1.offset == E0 + 1 && Launcher::Q_E2.offset == E0 + 2 && Launcher::Q_E3.offset == E0 + 3);
    assert!(Launcher::W_V.offset == Launcher::W_U.offset + 1 && Launcher::W_R.offset == Launcher::W_U.offset + 5);
    let (q, w) = (Launcher::Q_PSI_Z.offset, Launcher::W_PSI_Z.offset);
    assert!(Launcher::Q_PSI_Y.offset - q == Launcher::W_PSI_Y.offset - w);
    assert!(Launcher::Q_ETA_Y.offset - q == Launcher::W_ETA_Y.offset - w);
    assert!(Launcher::Q_ETA_Z.offset - q == Launcher::W_ETA_Z.offset - w);
    assert!(Launcher::Q_ETA_Z.offset + Launcher::Q_ETA_Z.len() == NQ);
    assert!(Launcher::W_ETA_Z.offset + Launcher::W_ETA_Z.len() == NV);
};

/// Index of the pitch gimbal angle in the state.
pub const DELTA_P: usize = NQ + NV;
/// Index of the integrated pitch attitude error in the state.
pub const INTEGRAL: usize = DELTA_P + 2;

/// Everything one evaluation computes besides the state rates.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    /// Geodetic altitude, m.
    pub altitude: f64,
    /// Air.
    pub air: Air,
    /// Air data (Mach, dynamic pressure, α, β).
    pub air_data: AirData,
    /// Wind in body axes, m/s.
    pub wind_body: Vector3<f64>,
    /// Wind in NED, m/s.
    pub wind_ned: Vector3<f64>,
    /// Pitch command (θ_c, rad; q_c, rad/s).
    pub command: PitchCommand,
    /// Attitude error, rad (body axes).
    pub attitude_error: Vector3<f64>,
    /// Gimbal commands (pitch, yaw), rad.
    pub delta_cmd: [f64; 2],
    /// Gimbal rates (pitch, yaw), rad/s.
    pub delta_rate: [f64; 2],
    /// Engine thrust, N.
    pub thrust: Thrust,
    /// Total mass, kg.
    pub mass: f64,
    /// Axial specific force (thrust and drag over mass), m/s².
    pub axial_acceleration: f64,
    /// Slosh loads (zero unless asked for).
    pub slosh: SloshLoads,
    /// Ground-relative velocity in NED, m/s.
    pub velocity_ned: Vector3<f64>,
    /// Gravity (gravitation and centrifugal), NED, m/s².
    pub gravity_ned: Vector3<f64>,
    /// The bending coordinates in effect, m (per unit mode shape), y then
    /// z plane: the state's for a dynamic mode, the static deflection for a
    /// quasi-static one.
    pub eta: [[f64; MODEL_BENDING]; 2],
}

/// The bending modes' shapes at the pendulums' hinges, from one node of the
/// schedule: for each tank and slosh mode (`hinges`: the schedule's index
/// of each one's mass, length, hinge), each bending mode, `φ(X)` with its
/// rates `φ′ Ẋ` and `φ″ Ẋ² + φ′ Ẍ`, at the hinge's station `X = x0 + X_cm`
/// (from the aft end, m; `x0` is measured from the centre of mass). The
/// schedule interpolates them as it does `x0`, so a flight evaluates no
/// shape: they were 24 exponentials and sines a right-hand side, 8 % of an
/// elastic flight's instructions (docs/notes/speed-history.md "Elastic flights").
fn hinge_shapes(modes: &[Mode], hinges: &[usize], node: &[Rated]) -> Vec<Rated> {
    let cm = node[q::CM];
    let mut out = Vec::with_capacity(hinges.len() * modes.len());
    for &i in hinges {
        let h = node[i + 2];
        let (x, v, a) = (h.value + cm.value, h.rate + cm.rate, h.rate2 + cm.rate2);
        for m in modes {
            let (d1, d2) = (m.slope(x), m.curvature(x));
            out.push(Rated { value: m.shape(x), rate: d1 * v, rate2: d2 * v * v + d1 * a });
        }
    }
    out
}

/// The most quantities a schedule node of the model's vehicle holds: the
/// vehicle's five, each tank's two, each pendulum's three and, in elastic
/// cases, its hinge's shape in each bending mode ([`hinge_shapes`]).
const SCHEDULE_WIDTH: usize =
    q::TANKS + 2 * MODEL_TANKS + 3 * MODEL_TANKS * MODEL_MODES + MODEL_TANKS * MODEL_MODES * MODEL_BENDING;

/// The schedule at one time, on the stack (the evaluation allocates
/// nothing): the first `len` of `buf` ([`Schedule::width`]).
#[derive(Clone, Copy)]
struct Row {
    buf: [Rated; SCHEDULE_WIDTH],
    len: usize,
}

impl std::ops::Deref for Row {
    type Target = [Rated];
    fn deref(&self) -> &[Rated] {
        &self.buf[..self.len]
    }
}

/// What the equations and the loads take from [`Flight::looped`]: the
/// schedule at `t`, the loop's output and gravity (m/s², NED).
struct Looped {
    s: Row,
    lp: LoopOutput<f64>,
    g_ned: Vector3<f64>,
}

/// The last evaluation's time and state, with what it computed on the way
/// to the equations (the schedule, the loop's output, gravity and the
/// model's parameters): [`Flight::loads_at`] at a step's end, where the
/// integrator has just evaluated the flight (Dormand–Prince's seventh
/// stage, at the new solution to rounding), takes them from here instead
/// of computing them again.
struct Memo {
    t: f64,
    x: [f64; NX],
    kept: Option<(Looped, LauncherParameters)>,
}

/// The flight of one case, as a first-order system.
pub struct Flight {
    case: Case,
    schedule: Schedule,
    earth: Earth,
    wind: Wind,
    steering: Steering,
    /// In elastic cases, the schedule's column of the first of the mode
    /// shapes at the pendulums' hinges ([`hinge_shapes`]).
    hinge_shapes: Option<usize>,
    /// Mode shapes and slopes at the thrust point and the shapes at the
    /// centre of pressure (fixed points of the structure): [`Frozen`]'s.
    fixed_point_shapes: [[f64; MODEL_BENDING]; 3],
    sc: Scenario,
    locked: [bool; NV],
    quasi_static: [bool; MODEL_BENDING],
    azimuth: f64,
    /// Kept by every evaluation once [`Flight::remember_evaluations`] asks.
    memo: Option<std::cell::RefCell<Box<Memo>>>,
}

impl Flight {
    /// A flight of `case` guided by `steering` (the scenario is checked).
    pub fn new(sc: &Scenario, case: &Case, steering: Steering) -> Result<Flight, String> {
        let vehicle = crate::vehicle::mass_model(sc).map_err(|e| e.to_string())?;
        let mut schedule = Schedule::new(&vehicle, sc.flight.duration).map_err(|e| e.to_string())?;
        let mut locked = [false; NV];
        let slosh = velocity_of(PSI_Z)..velocity_of(ETA_Y);
        let quasi_static: [bool; MODEL_BENDING] =
            std::array::from_fn(|b| case.elasticity && case.quasi_static_modes.contains(&b));
        for (i, l) in locked.iter_mut().enumerate() {
            *l = if slosh.contains(&i) {
                !case.slosh
            } else {
                i >= slosh.end && (!case.elasticity || quasi_static[(i - slosh.end) % MODEL_BENDING])
            };
        }
        let wind = if case.wind { sc.wind.clone() } else { Wind::default() };
        let modes: Vec<Mode> = (0..MODEL_BENDING).map(|i| Mode::free_free(i, sc.vehicle.length)).collect();
        let hinges: Vec<usize> = (0..MODEL_TANKS)
            .flat_map(|j| (0..MODEL_MODES).map(move |k| (j, k)))
            .map(|(j, k)| schedule.slosh(j, k))
            .collect();
        let hinge_shapes = case.elasticity.then(|| schedule.append(|node| hinge_shapes(&modes, &hinges, node)));
        if schedule.width() > SCHEDULE_WIDTH {
            return Err(format!(
                "the vehicle's schedule has {} quantities, the model's at most {SCHEDULE_WIDTH}",
                schedule.width()
            ));
        }
        let (x_e, x_cp) = (sc.propulsion.position, sc.aerodynamics.center_of_pressure);
        let fixed_point_shapes = [
            std::array::from_fn(|b| modes[b].shape(x_e)),
            std::array::from_fn(|b| modes[b].slope(x_e)),
            std::array::from_fn(|b| modes[b].shape(x_cp)),
        ];
        Ok(Flight {
            case: case.clone(),
            schedule,
            earth: Earth::at(sc.site.latitude_deg.to_radians()),
            wind,
            steering,
            hinge_shapes,
            fixed_point_shapes,
            sc: sc.clone(),
            locked,
            quasi_static,
            azimuth: sc.site.azimuth_deg.to_radians(),
            memo: None,
        })
    }

    /// The case flown.
    pub fn case(&self) -> &Case {
        &self.case
    }

    /// The velocities held at zero (locked pendulums and bending modes), in
    /// the model's velocity order.
    pub fn locked(&self) -> &[bool; NV] {
        &self.locked
    }

    /// The scenario flown.
    pub fn scenario(&self) -> &Scenario {
        &self.sc
    }

    /// The mass-property schedule.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// The state at lift-off: at the site, standing vertical with body z
    /// toward the azimuth, at rest, pendulums hanging, no deformation, gimbal
    /// centred.
    pub fn initial_state(&self) -> Vec<f64> {
        let mut x = vec![0.0; NX];
        let e = UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, self.azimuth);
        x[E0..E0 + 4].copy_from_slice(&[e.w, e.i, e.j, e.k]);
        x
    }

    /// The state rates at `(t, x)` into `dx`, and the diagnostics with the
    /// slosh loads.
    pub fn evaluate(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<Diagnostics, EvalError> {
        self.evaluate_with(t, x, dx, true)
    }

    /// [`Flight::evaluate`]; the slosh loads only if `slosh_loads` (the
    /// integrator does not need them).
    pub fn evaluate_with(
        &self,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        slosh_loads: bool,
    ) -> Result<Diagnostics, EvalError> {
        let mut d = Diagnostics::default();
        let looped = self.looped(t, x, &mut d)?;
        let Looped { s, lp, g_ned } = &looped;
        let u = Self::inputs(lp, g_ned);
        // model parameters and rates
        let (p, r) = self.parameters(s, d.axial_acceleration.max(1.0));
        let (qv, wv) = Self::model_state_with(x, lp);
        let mut dyn_ = Launcher::dynamics(t, &qv, &wv, &p, &r, &u);
        // locked in place: a copy of M in `solve` was a tenth of the
        // evaluation's memory traffic
        self.lock(&mut dyn_.mass, &mut dyn_.forces);
        let acc = Launcher::solve_mass(&dyn_.mass, &dyn_.forces)?;
        dx[..NQ].copy_from_slice(dyn_.rates.as_slice());
        dx[NQ..NQ + NV].copy_from_slice(acc.as_slice());
        dx[DELTA_P..DELTA_P + 2].copy_from_slice(&lp.delta_rate);
        dx[INTEGRAL..INTEGRAL + 2].copy_from_slice(&lp.integral_rate);
        if slosh_loads {
            d.slosh = self.loads(x, acc.as_slice(), s, lp, &p, g_ned);
        }
        if let Some(memo) = &self.memo
            && x.len() == NX
        {
            let mut m = memo.borrow_mut();
            m.t = t;
            m.x.copy_from_slice(x);
            m.kept = Some((looped, p));
        }
        Ok(d)
    }

    /// From now on every evaluation keeps what [`Flight::loads_at`] needs
    /// ([`Memo`]): for loads at the integrator's steps.
    pub fn remember_evaluations(&mut self) {
        let m = Memo { t: f64::NAN, x: [0.0; NX], kept: None };
        self.memo = Some(std::cell::RefCell::new(Box::new(m)));
    }

    /// The diagnostics at `(t, x)` that need no accelerations: everything
    /// of [`Flight::evaluate`]'s but the slosh loads (zero), without the
    /// launcher's equations.
    pub fn diagnostics(&self, t: f64, x: &[f64]) -> Result<Diagnostics, EvalError> {
        let mut d = Diagnostics::default();
        self.looped(t, x, &mut d)?;
        Ok(d)
    }

    /// The slosh loads at `(t, x)` from the state's derivative `dx` there
    /// (`f(t, x)`, e.g. the integrator's: its accelerations
    /// `dx[NQ..NQ + NV]` are used, not computed): [`Flight::evaluate`]'s
    /// loads where `dx` is its rates.
    pub fn loads_at(&self, t: f64, x: &[f64], dx: &[f64]) -> Result<SloshLoads, EvalError> {
        if dx.len() != x.len() {
            return Err(EvalError::Callback(format!(
                "the state derivative has {} components, the state {}",
                dx.len(),
                x.len()
            )));
        }
        if dx.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite { what: "state derivative".into() });
        }
        let acc = &dx[NQ..NQ + NV];
        if let Some(memo) = &self.memo {
            let m = memo.borrow();
            // the last evaluation was at this point (to rounding)
            if let Some((Looped { s, lp, g_ned }, p)) = &m.kept
                && m.t == t
                && eom_runtime::same_point(&m.x, x)
            {
                return Ok(self.loads(x, acc, s, lp, p, g_ned));
            }
        }
        let mut d = Diagnostics::default();
        let Looped { s, lp, g_ned } = self.looped(t, x, &mut d)?;
        let (p, _) = self.parameters(&s, d.axial_acceleration.max(1.0));
        Ok(self.loads(x, acc, &s, &lp, &p, &g_ned))
    }

    /// The schedule, environment and loop at `(t, x)`: the diagnostics
    /// they give into `d` (all but the slosh loads, which it leaves), and
    /// the schedule, the loop's output and gravity (m/s², NED) for the
    /// equations and the loads. Inlined: it is most of the flight's
    /// evaluation ([`Flight::evaluate_with`]), which had it in its body.
    #[inline(always)]
    fn looped(&self, t: f64, x: &[f64], d: &mut Diagnostics) -> Result<Looped, EvalError> {
        if x.iter().any(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite { what: "state".into() });
        }
        let mut s = Row { buf: [Rated::default(); SCHEDULE_WIDTH], len: self.schedule.width() };
        self.schedule.at_into(t, &mut s.buf[..s.len]);
        d.mass = s[q::TOTAL].value;
        let (frozen, g_ned) = self.frozen(t, x, &s);
        let lp = closed_loop(&self.sc, &frozen, &Self::loop_state(x), None);
        if lp.eta_y.iter().chain(&lp.eta_z).any(|v| !v.is_finite()) {
            return Err(EvalError::Callback(
                "quasi-static bending: static divergence (the follower thrust's loop gain reached 1)".into(),
            ));
        }
        d.eta = [lp.eta_y, lp.eta_z];
        d.altitude = frozen.altitude;
        d.gravity_ned = g_ned;
        d.air = frozen.air;
        d.wind_ned = frozen.wind_ned;
        d.thrust = frozen.thrust;
        d.command = frozen.command;
        d.velocity_ned = lp.velocity_ned;
        d.wind_body = lp.wind_body;
        d.air_data = lp.air_data;
        d.attitude_error = lp.attitude_error;
        d.delta_cmd = lp.delta_cmd;
        d.delta_rate = lp.delta_rate;
        d.axial_acceleration = lp.axial_acceleration;
        Ok(Looped { s, lp, g_ned })
    }

    /// The slosh loads at state `x` with the accelerations `acc` (the
    /// model's velocities' rates, `NV` of them), the schedule `s`, the
    /// loop `lp`, the parameters `p` and gravity `g_ned` (m/s², NED).
    fn loads(
        &self,
        x: &[f64],
        acc: &[f64],
        s: &[Rated],
        lp: &LoopOutput<f64>,
        p: &LauncherParameters,
        g_ned: &Vector3<f64>,
    ) -> SloshLoads {
        let att = UnitQuaternion::from_quaternion(Quaternion::new(x[E0], x[E0 + 1], x[E0 + 2], x[E0 + 3]));
        let v_body = Vector3::new(x[U], x[U + 1], x[U + 2]);
        let om = Vector3::new(x[U + 3], x[U + 4], x[U + 5]);
        let body = BodyMotion {
            velocity: v_body,
            omega: om,
            velocity_rate: Vector3::new(acc[0], acc[1], acc[2]),
            omega_rate: Vector3::new(acc[3], acc[4], acc[5]),
            gravity: att.inverse_transform_vector(g_ned),
        };
        let rated = |v: Rated| Rates { value: v.value, rate: v.rate, rate2: v.rate2 };
        let bobs = (0..MODEL_TANKS).flat_map(|j| (0..MODEL_MODES).map(move |k| (j, k))).map(|(j, k)| {
            let i = self.schedule.slosh(j, k);
            let (iz, iy) = (PSI_Z + j * MODEL_MODES + k, PSI_Y + j * MODEL_MODES + k);
            let angle = |c: usize| Rates { value: x[c], rate: x[NQ + velocity_of(c)], rate2: acc[velocity_of(c)] };
            // the hinge's elastic displacement Σ Φ η, rate and acceleration
            // (a quasi-static mode's rate and acceleration are zero)
            let elastic = [0, 1, 2].map(|n| {
                let of = |first: usize, eta: &[f64; MODEL_BENDING], phi: &[f64; MODEL_BENDING]| -> f64 {
                    (0..MODEL_BENDING)
                        .map(|b| {
                            let c = first + b;
                            phi[b] * [eta[b], x[NQ + velocity_of(c)], acc[velocity_of(c)]][n]
                        })
                        .sum()
                };
                Vector3::new(0.0, of(ETA_Y, &lp.eta_y, &p.Phy[j][k]), of(ETA_Z, &lp.eta_z, &p.Phz[j][k]))
            });
            Bob {
                mass: s[i].value,
                length: rated(s[i + 1]),
                hinge: rated(s[i + 2]),
                damping: p.cs[j][k],
                psi_z: angle(iz),
                psi_y: angle(iy),
                elastic,
            }
        });
        slosh::loads(bobs, &body, !self.case.slosh)
    }

    /// What the loop holds fixed at `(t, x)` ([`Frozen`]), and gravity,
    /// m/s², NED. `s` is the schedule at `t`.
    pub fn frozen(&self, t: f64, x: &[f64], s: &[Rated]) -> (Frozen, Vector3<f64>) {
        let (altitude, g_ned) = self.earth.altitude_and_gravity(&Vector3::new(x[XN], x[XN + 1], x[XN + 2]));
        let air = us76(altitude);
        let wind_ned = self.wind.at(altitude);
        let x_cm = s[q::CM].value;
        let pr = &self.sc.propulsion;
        let mut f = Frozen {
            x_cm,
            mass: s[q::TOTAL].value,
            air,
            wind_ned,
            earth: self.earth,
            thrust: propulsion::thrust(pr, air.pressure),
            command: PitchCommand::default(),
            azimuth: self.azimuth,
            shape_thrust: [0.0; MODEL_BENDING],
            slope_thrust: [0.0; MODEL_BENDING],
            shape_cp: [0.0; MODEL_BENDING],
            static_stiffness: [None; MODEL_BENDING],
            altitude,
        };
        if self.case.elasticity {
            [f.shape_thrust, f.slope_thrust, f.shape_cp] = self.fixed_point_shapes;
            for b in 0..MODEL_BENDING {
                if self.quasi_static[b] {
                    let (mass, omega) = self.modal_mass_and_frequency(s, b);
                    f.static_stiffness[b] = Some(mass * omega * omega);
                }
            }
        }
        let att = UnitQuaternion::from_quaternion(Quaternion::new(x[E0], x[E0 + 1], x[E0 + 2], x[E0 + 3]));
        let v_air_ned = att.transform_vector(&Vector3::new(x[U], x[U + 1], x[U + 2])) - wind_ned;
        f.command = self.steering.command(t, &v_air_ned, g_ned.norm(), self.azimuth);
        (f, g_ned)
    }

    /// The loop's part of the flight state `x`.
    pub fn loop_state(x: &[f64]) -> LoopState<f64> {
        LoopState {
            attitude: Quaternion::new(x[E0], x[E0 + 1], x[E0 + 2], x[E0 + 3]),
            velocity: Vector3::new(x[U], x[U + 1], x[U + 2]),
            omega: Vector3::new(x[U + 3], x[U + 4], x[U + 5]),
            eta_y: std::array::from_fn(|b| x[ETA_Y + b]),
            eta_z: std::array::from_fn(|b| x[ETA_Z + b]),
            delta: [x[DELTA_P], x[DELTA_P + 1]],
            integral: [x[INTEGRAL], x[INTEGRAL + 1]],
        }
    }

    /// The model's inputs from the loop's output and gravity `g_ned`.
    pub fn inputs(lp: &LoopOutput<f64>, g_ned: &Vector3<f64>) -> LauncherInputs {
        LauncherInputs {
            Fx: lp.force.x,
            Fy: lp.force.y,
            Fz: lp.force.z,
            Mx: lp.moment.x,
            My: lp.moment.y,
            Mz: lp.moment.z,
            gN: g_ned.x,
            gE: g_ned.y,
            gD: g_ned.z,
            Qy: lp.modal_y,
            Qz: lp.modal_z,
        }
    }

    /// The launcher model's coordinates and velocities from the flight
    /// state; the model sees the unit quaternion (the state's drifts slowly
    /// between renormalizations, see `project`).
    pub fn model_state(x: &[f64]) -> (SVector<f64, NQ>, SVector<f64, NV>) {
        let att = UnitQuaternion::from_quaternion(Quaternion::new(x[E0], x[E0 + 1], x[E0 + 2], x[E0 + 3]));
        let mut qv = SVector::<f64, NQ>::from_column_slice(&x[..NQ]);
        qv.fixed_rows_mut::<4>(3).copy_from_slice(&[att.w, att.i, att.j, att.k]);
        (qv, SVector::<f64, NV>::from_column_slice(&x[NQ..NQ + NV]))
    }

    /// [`Flight::model_state`] with the bending coordinates in effect in
    /// the loop's output `lp` (the quasi-static modes' deflection).
    fn model_state_with(x: &[f64], lp: &LoopOutput<f64>) -> (SVector<f64, NQ>, SVector<f64, NV>) {
        let (mut qv, wv) = Self::model_state(x);
        qv.fixed_rows_mut::<MODEL_BENDING>(ETA_Y).copy_from_slice(&lp.eta_y);
        qv.fixed_rows_mut::<MODEL_BENDING>(ETA_Z).copy_from_slice(&lp.eta_z);
        (qv, wv)
    }

    /// The bending modes treated quasi-statically (by mode index).
    pub fn quasi_static(&self) -> &[bool; MODEL_BENDING] {
        &self.quasi_static
    }

    /// Generalized mass, kg, and frequency, rad/s, of bending mode `b` with
    /// the schedule `s`: a uniform beam's modal mass with ∫φ² dX = ℓ is the
    /// whole mass.
    fn modal_mass_and_frequency(&self, s: &[Rated], b: usize) -> (f64, f64) {
        (s[q::TOTAL].value, 2.0 * std::f64::consts::PI * self.sc.bending.frequencies_hz[b])
    }

    /// The model's parameters and rates from the schedule, with the slosh
    /// damping `c = 2 ζ ms L² ω`, `ω = √(a/L)` at axial specific force `a`.
    pub fn parameters(&self, s: &[Rated], axial: f64) -> (LauncherParameters, LauncherRates) {
        let sc = &self.sc;
        let mut p = LauncherParameters {
            m: s[q::RIGID].value,
            Ixx: s[q::IXX].value,
            Iyy: s[q::IYY].value,
            Izz: s[q::IYY].value,
            ..Default::default()
        };
        let mut r = LauncherRates {
            m: s[q::RIGID].rate,
            Ixx: s[q::IXX].rate,
            Iyy: s[q::IYY].rate,
            Izz: s[q::IYY].rate,
            ..Default::default()
        };
        for j in 0..MODEL_TANKS {
            for k in 0..MODEL_MODES {
                let i = self.schedule.slosh(j, k);
                let (ms, l, x0) = (s[i], s[i + 1], s[i + 2]);
                p.ms[j][k] = ms.value;
                p.L[j][k] = l.value;
                p.x0[j][k] = x0.value;
                r.ms[j][k] = [ms.rate, ms.rate2];
                r.L[j][k] = [l.rate, l.rate2];
                r.x0[j][k] = [x0.rate, x0.rate2];
                let omega = (axial / l.value).sqrt();
                p.cs[j][k] = 2.0 * sc.vehicle.tanks[j].damping_ratio * ms.value * l.value * l.value * omega;
                if let Some(first) = self.hinge_shapes {
                    for b in 0..MODEL_BENDING {
                        let phi = s[first + (j * MODEL_MODES + k) * MODEL_BENDING + b].value;
                        p.Phy[j][k][b] = phi;
                        p.Phz[j][k][b] = phi;
                    }
                }
            }
        }
        for b in 0..sc.bending.frequencies_hz.len() {
            (p.Mb[b], p.wb[b]) = self.modal_mass_and_frequency(s, b);
            p.zb[b] = sc.bending.damping_ratio;
        }
        (p, r)
    }

    /// Every symbol value of the launcher model at `(t, x)` of this flight,
    /// by the model's names (`ms[0,1]`, `der(ms[0,1])`, `der(der(ms[0,1]))`,
    /// `psi_z[1,2]`, `der(psi_z[1,2])`, `u`, `Fx`, ...): the parameters and
    /// rates from the schedule, the inputs (thrust, control, aerodynamic
    /// forces and gravity) from the closed loop, the coordinates and
    /// velocities from the state (unit quaternion). What `eom state` writes
    /// as a state file, for `eom eval`, `eom simulate` and `eom fmu`.
    pub fn model_values(&self, t: f64, x: &[f64]) -> Vec<(String, f64)> {
        let s = self.schedule.at(t);
        let (frozen, g_ned) = self.frozen(t, x, &s);
        let lp = closed_loop(&self.sc, &frozen, &Self::loop_state(x), None);
        let (p, r) = self.parameters(&s, lp.axial_acceleration.max(1.0));
        let u = Self::inputs(&lp, &g_ned);
        let (qv, wv) = Self::model_state_with(x, &lp);
        let mut out = Vec::new();
        let to_value = |v: serde_json::Result<serde_json::Value>| v.unwrap_or(serde_json::Value::Null);
        let params = to_value(serde_json::to_value(&p));
        flatten_named(&params, &mut out);
        let rates = to_value(serde_json::to_value(&r));
        if let (serde_json::Value::Object(rm), serde_json::Value::Object(pm)) = (&rates, &params) {
            for (name, v) in rm {
                let depth = |mut v: &serde_json::Value| {
                    let mut d = 0;
                    while let serde_json::Value::Array(a) = v {
                        d += 1;
                        v = &a[0];
                    }
                    d
                };
                let orders = depth(v) > pm.get(name).map(depth).unwrap_or(0);
                let mut flat = Vec::new();
                flatten(v, &mut Vec::new(), &mut flat);
                for (idx, val) in flat {
                    let (elem, order) =
                        if orders { (&idx[..idx.len() - 1], idx[idx.len() - 1] + 1) } else { (&idx[..], 1) };
                    let mut n = element(name, elem);
                    for _ in 0..order {
                        n = format!("der({n})");
                    }
                    out.push((n, val));
                }
            }
        }
        flatten_named(&to_value(serde_json::to_value(&u)), &mut out);
        for (i, name) in Launcher::COORDINATES.iter().enumerate() {
            out.push((name.to_string(), qv[i]));
        }
        for (i, name) in Launcher::VELOCITIES.iter().enumerate() {
            let n = if Launcher::COORDINATES.contains(name) { format!("der({name})") } else { name.to_string() };
            out.push((n, wv[i]));
        }
        out
    }

    /// `M a = f` with the locked velocities held at zero acceleration: their
    /// rows and columns are replaced by those of the identity and their
    /// forces by zero, so that the free accelerations solve `M_ff a_f = f_f`
    /// exactly (the constrained motion), with the model's generated factorization.
    pub fn solve(&self, m: &SMatrix<f64, NV, NV>, f: &SVector<f64, NV>) -> Result<SVector<f64, NV>, EvalError> {
        let (mut m, mut f) = (*m, *f);
        self.lock(&mut m, &mut f);
        Launcher::solve_mass(&m, &f)
    }

    /// Holds the locked velocities ([`Flight::locked`]) in `M a = f`, in
    /// place: their rows and columns of `M` zeroed, a unit pivot, no force,
    /// so their accelerations are zero.
    pub fn lock(&self, m: &mut SMatrix<f64, NV, NV>, f: &mut SVector<f64, NV>) {
        for (i, &l) in self.locked.iter().enumerate() {
            if l {
                m.row_mut(i).fill(0.0);
                m.column_mut(i).fill(0.0);
                m[(i, i)] = 1.0;
                f[i] = 0.0;
            }
        }
    }
}

impl System for Flight {
    fn nq(&self) -> usize {
        NQ + 4
    }
    fn nv(&self) -> usize {
        NV
    }
    fn state_names(&self) -> Vec<String> {
        let vel = Launcher::VELOCITIES
            .iter()
            .map(|v| if Launcher::COORDINATES.contains(v) { format!("der({v})") } else { v.to_string() });
        Launcher::COORDINATES
            .iter()
            .map(|s| s.to_string())
            .chain(vel)
            .chain(["delta_p", "delta_y", "integral_pitch_error", "integral_yaw_error"].map(String::from))
            .collect()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), EvalError> {
        self.evaluate_with(t, x, dx, false).map(|_| ())
    }
    fn energy(&self, _t: f64, _x: &[f64]) -> Result<Energy, EvalError> {
        Ok(Energy::default())
    }
    /// Renormalizes the quaternion once its norm has drifted past
    /// `eom_runtime::DRIFT` (the equations are evaluated on the unit
    /// quaternion anyway; a projection restarts the integrator, which loses
    /// its step-size history), and keeps locked coordinates at zero.
    fn project(&self, x: &mut [f64]) -> bool {
        let groups = Launcher::NORM_GROUPS;
        let mut changed = eom_runtime::groups_drifted(x, groups) && eom_runtime::normalize_groups(x, groups);
        for (i, l) in self.locked.iter().enumerate() {
            if *l {
                // a locked velocity and its coordinate stay at zero
                if x[NQ + i] != 0.0 {
                    x[NQ + i] = 0.0;
                    changed = true;
                }
                let coord = coordinate_of(i);
                if i >= 6 && x[coord] != 0.0 {
                    x[coord] = 0.0;
                    changed = true;
                }
            }
        }
        changed
    }
}

/// `name[i,j]` (or `name` without indices).
fn element(name: &str, idx: &[usize]) -> String {
    if idx.is_empty() {
        name.to_string()
    } else {
        format!("{name}[{}]", idx.iter().map(usize::to_string).collect::<Vec<_>>().join(","))
    }
}

/// The numbers of a nested JSON array with their index paths.
fn flatten(v: &serde_json::Value, at: &mut Vec<usize>, out: &mut Vec<(Vec<usize>, f64)>) {
    match v {
        serde_json::Value::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                at.push(i);
                flatten(e, at, out);
                at.pop();
            }
        }
        other => out.push((at.clone(), other.as_f64().unwrap_or(f64::NAN))),
    }
}

/// The elements of a struct serialized as a JSON object of (nested) arrays.
fn flatten_named(v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    if let serde_json::Value::Object(m) = v {
        for (k, e) in m {
            let mut flat = Vec::new();
            flatten(e, &mut Vec::new(), &mut flat);
            out.extend(flat.into_iter().map(|(idx, val)| (element(k, &idx), val)));
        }
    }
}
