//! `eom tank`: the equivalent pendulum model of the liquid in a tank: the
//! flat-bottomed cylinder's closed form (the paper's Eq. 1, corrected:
//! `docs/errata.md`), or the finite-element sloshing solution for a domed
//! tank, a sphere or a wall contour.

use super::{Fail, emit};
use eom_models::tank::{Choice, Contour, Damping, PendulumModel, Resolution, Shape, TankError, pendulum_model};

/// The tank's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ShapeArg {
    /// A flat-bottomed cylinder of `--diameter`.
    Flat,
    /// A cylinder of `--diameter` and whole inside `--height`, closed by two
    /// elliptical domes `--dome-ratio` × radius high.
    Dome,
    /// A sphere of `--diameter`.
    Sphere,
}

/// How the modes are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The closed form for a flat cylinder, the finite-element solution otherwise.
    Auto,
    /// The finite-element solution for every shape (a flat cylinder too).
    Numerical,
}

/// The command line of `eom tank`. Heights and positions are measured
/// along the tank axis from the tank's lowest inside point, positive toward
/// the free surface, m.
#[derive(clap::Args)]
pub struct Args {
    /// The tank's shape (ignored with `--contour`).
    #[arg(long, value_enum, default_value_t = ShapeArg::Flat)]
    pub shape: ShapeArg,
    /// Inside diameter, m (of the cylinder, or of the sphere).
    #[arg(long)]
    pub diameter: Option<f64>,
    /// The whole inside height of a domed tank, domes included, m.
    #[arg(long)]
    pub height: Option<f64>,
    /// Dome height over the radius for `--shape dome` (1: hemispheres), the same at both ends.
    #[arg(long, default_value_t = 1.0)]
    pub dome_ratio: f64,
    /// The wall as a CSV file with columns `r,z` (m), from the lowest point up.
    #[arg(long, value_name = "FILE.csv")]
    pub contour: Option<std::path::PathBuf>,
    /// Liquid depth above the tank's lowest point, m.
    #[arg(long)]
    pub fill_height: f64,
    /// Liquid density, kg/m³.
    #[arg(long)]
    pub density: f64,
    /// Number of slosh modes.
    #[arg(long)]
    pub modes: usize,
    /// Axial acceleration for the frequencies, m/s² (default standard gravity).
    #[arg(long, default_value_t = 9.80665)]
    pub acceleration: f64,
    /// Damping ratio of every mode.
    #[arg(long, default_value_t = 0.0)]
    pub damping: f64,
    /// The closed form where it exists (auto), or the finite-element solution always.
    #[arg(long, value_enum, default_value_t = MethodArg::Auto)]
    pub method: MethodArg,
    /// Finite-element cells across the radius (and rows to a wall arc of one radius).
    #[arg(long, default_value_t = Resolution::default().radial)]
    pub mesh: usize,
    /// Print JSON: {"method", "liquid_mass", "liquid_center", "modes": [{"mass", "length", "hinge", "bob",
    /// "frequency_hz", "damping_ratio"}], "fixed": {"mass", "position", "inertia"}}, positions from the
    /// lowest point.
    #[arg(long)]
    pub json: bool,
}

fn bad(e: TankError) -> Fail {
    Fail(2, e.to_string())
}

/// The shape the arguments describe.
fn shape(a: &Args) -> Result<Shape, Fail> {
    if let Some(path) = &a.contour {
        let text = std::fs::read_to_string(path).map_err(|e| Fail(2, format!("{}: {e}", path.display())))?;
        let c = Contour::from_csv(&text).map_err(|e| Fail(2, format!("{}: {e}", path.display())))?;
        return Ok(Shape::Contour(c));
    }
    let need = |v: Option<f64>, flag: &str| v.ok_or_else(|| Fail(2, format!("--shape {:?} needs {flag}", a.shape)));
    let diameter = need(a.diameter, "--diameter")?;
    Ok(match a.shape {
        ShapeArg::Flat => Shape::Cylinder { diameter, height: a.height.unwrap_or(f64::INFINITY) },
        ShapeArg::Dome => Shape::Domed { diameter, height: need(a.height, "--height")?, dome_ratio: a.dome_ratio },
        ShapeArg::Sphere => Shape::Sphere { diameter },
    })
}

/// The model the arguments ask for.
pub fn model(a: &Args) -> Result<PendulumModel, Fail> {
    let choice = match a.method {
        MethodArg::Auto => Choice::Auto,
        MethodArg::Numerical => Choice::Numerical,
    };
    let resolution = Resolution { radial: a.mesh, axial: a.mesh };
    let damping = Damping::Ratio(a.damping);
    pendulum_model(&shape(a)?, a.fill_height, a.density, a.modes, a.acceleration, &damping, choice, resolution)
        .map_err(bad)
}

/// Runs `eom tank`.
pub fn run(a: Args) -> Result<(), Fail> {
    let m = model(&a)?;
    if a.json {
        emit(format!("{}\n", serde_json::to_string_pretty(&m.report()).unwrap_or_default()));
    } else {
        emit(format!("{m}\n"));
    }
    Ok(())
}
