//! The exact sharp-front fields of the Lucas–Washburn model on the HSMAC grid: uniform flux
//! behind the front; the pressure falls from the inlet head by the Darcy drop `Q R(x)` and the
//! hydrostatic head `ρ g H(x)` to `−P_c` at the front; atmospheric ahead. They are what HSMAC
//! converges to, so tests and `--fields` of the reduced model use them.

use super::grid::Grid;
use super::hsmac::FlowSnapshot;
use super::washburn::WashburnPath;

/// The exact fields at time `t` on `grid`, for the front model `front`, fluid viscosity
/// `viscosity` (Pa·s), density `density` (kg/m³) and inlet head `inlet_pressure` (Pa).
pub fn exact_snapshot(
    grid: &Grid,
    front: &WashburnPath,
    (viscosity, density): (f64, f64),
    inlet_pressure: f64,
    t: f64,
) -> FlowSnapshot {
    let s = front.position_at(t);
    let full = s >= front.length();
    let moving = !full && s < front.reach();
    let flux = if moving { front.flux_at_front(s) } else { 0.0 };
    let n = grid.cells.len();
    let (mut centres, mut pressure, mut saturation) =
        (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
    let mut darcy_velocity = Vec::with_capacity(n + 1);
    let mut upstream = inlet_pressure;
    for c in &grid.cells {
        let centre = c.start + c.length / 2.0;
        let drop = |d: f64| flux * c.resistance(d, viscosity) - density * c.gravity_along * d;
        let wet_to_centre = (s.min(centre) - c.start).max(0.0);
        centres.push(centre);
        pressure.push(if centre < s || full { upstream - drop(wet_to_centre) } else { 0.0 });
        saturation.push(((s - c.start) / c.length).clamp(0.0, 1.0));
        darcy_velocity.push(if c.start < s && moving { flux / c.area } else { 0.0 });
        upstream -= drop((s.min(c.start + c.length) - c.start).max(0.0));
    }
    darcy_velocity.push(0.0);
    let faces = grid.cells.iter().map(|c| c.start).chain(std::iter::once(grid.length())).collect();
    FlowSnapshot { time: t, centres, pressure, saturation, faces, darcy_velocity }
}
