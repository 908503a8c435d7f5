//! `eom._eom.tank`: the equivalent pendulum model of one tank's liquid, as
//! `eom tank --json` prints it (positions from the tank's lowest point).

use crate::{detached, errors};
use eom::models::tank::{Choice, Contour, Damping, Resolution, Shape, pendulum_model};
use pyo3::prelude::*;

/// The model of the liquid `fill_height` m deep in a tank of `shape`
/// (`"flat"`, `"dome"`, `"sphere"`; or the wall `contour`, `(r, z)` points
/// in m from the lowest point up, or `contour_csv`, the text of a CSV file
/// of them with columns `r,z`), as JSON text.
#[pyfunction]
#[pyo3(signature = (fill_height, density, modes, shape = "flat", diameter = None, height = None,
    dome_ratio = 1.0, contour = None, contour_csv = None, acceleration = 9.80665, damping = 0.0, method = "auto", mesh = None))]
#[allow(clippy::too_many_arguments)]
pub fn tank(
    py: Python<'_>,
    fill_height: f64,
    density: f64,
    modes: usize,
    shape: &str,
    diameter: Option<f64>,
    height: Option<f64>,
    dome_ratio: f64,
    contour: Option<Vec<(f64, f64)>>,
    contour_csv: Option<&str>,
    acceleration: f64,
    damping: f64,
    method: &str,
    mesh: Option<usize>,
) -> PyResult<String> {
    let bad = |key: &str, msg: String| errors::input(py, &format!("{key}: {msg}"), &[(key.into(), msg.clone())]);
    let shape = match (contour, contour_csv) {
        (Some(points), _) => Shape::Contour(Contour::new(&points).map_err(|e| bad("contour", e.to_string()))?),
        (None, Some(text)) => Shape::Contour(Contour::from_csv(text).map_err(|e| bad("contour", e.to_string()))?),
        (None, None) => {
            let need = |v: Option<f64>, key: &str| v.ok_or_else(|| bad(key, format!("shape `{shape}` needs it")));
            match shape {
                "flat" => {
                    Shape::Cylinder { diameter: need(diameter, "diameter")?, height: height.unwrap_or(f64::INFINITY) }
                }
                "dome" => {
                    Shape::Domed { diameter: need(diameter, "diameter")?, height: need(height, "height")?, dome_ratio }
                }
                "sphere" => Shape::Sphere { diameter: need(diameter, "diameter")? },
                other => return Err(bad("shape", format!("expected flat, dome or sphere, got `{other}`"))),
            }
        }
    };
    let choice = match method {
        "auto" => Choice::Auto,
        "numerical" => Choice::Numerical,
        other => return Err(bad("method", format!("expected auto or numerical, got `{other}`"))),
    };
    let n = mesh.unwrap_or(Resolution::default().radial);
    let resolution = Resolution { radial: n, axial: n };
    let damping = Damping::Ratio(damping);
    let model = detached::run(py, || {
        pendulum_model(&shape, fill_height, density, modes, acceleration, &damping, choice, resolution)
    })?
    .map_err(|e| errors::input(py, &e.to_string(), &[(String::new(), e.to_string())]))?;
    Ok(serde_json::to_string(&model.report()).unwrap_or_default())
}
