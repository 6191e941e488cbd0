//! The trends of seed Figs. 10–13: the tip travel of a uniformly wetted strip against the strain
//! loading, the saturation (through the strain and through the modulus), and the scale of the
//! fluid-conveying term, with the centrelines of Figs. 10, 12 and 13 for the plots.

use serde::Serialize;

use crate::beam::kinematics::Pose;
use crate::beam::statics::StaticSolver;
use crate::materials::section::{seed_groups, BilayerSection, Layer};
use crate::sim::{strip::StripModel, ValveSpec};

/// Named curves of one figure: `(figure stem, [(legend, centreline points)])`.
pub type Shapes = Vec<(String, Vec<(String, Vec<(f64, f64)>)>)>;

#[derive(Debug, Serialize)]
pub struct Trend {
    pub figure: &'static str,
    pub varies: &'static str,
    pub parameter: Vec<f64>,
    /// Tip travel of the (fully wet or mid-wetting) strip, mm.
    pub tip_travel_mm: Vec<f64>,
    pub paper_trend: &'static str,
    pub model_trend: String,
    pub agrees: bool,
    pub note: String,
}

/// Tip travel and centreline `(x, z)` (mm) of a strip of length `length` with uniform curvature.
fn arc(curvature: f64, length: f64) -> (f64, Vec<(f64, f64)>) {
    let points: Vec<(f64, f64)> = (0..=100)
        .map(|k| Pose::default().advance(length * k as f64 / 100.0, curvature))
        .map(|p| (p.x * 1e3, p.z * 1e3))
        .collect();
    (points.last().map_or(0.0, |p| p.1), points)
}

fn increasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] >= w[0]) && v.last() > v.first()
}

/// The trends of Figs. 10–13, with the centrelines of Figs. 10, 12 and 13 for the plots.
/// The strain levels and saturations of the uniform-strip trends.
const LEVELS: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];

pub(super) fn trends(spec: &ValveSpec) -> (Vec<Trend>, Shapes) {
    let mut strip = UniformStrip { spec, shapes: Vec::new() };
    let out = vec![fig10(&mut strip), fig11(spec), fig12(&mut strip), fig13(&mut strip)];
    (out, strip.shapes)
}

/// A strip wetted uniformly: its tip travel and shape for each of [`LEVELS`].
struct UniformStrip<'a> {
    spec: &'a ValveSpec,
    shapes: Shapes,
}

impl UniformStrip<'_> {
    fn paper(&self, modulus: f64, strain: f64) -> Layer {
        Layer { modulus, thickness: self.spec.laminate.paper.thickness, eigenstrain: strain }
    }

    fn travel(&mut self, name: &str, layers: &dyn Fn(&Self, f64) -> Layer, label: &dyn Fn(f64) -> String) -> Vec<f64> {
        let lam = self.spec.laminate;
        let tape = Layer { modulus: lam.tape.modulus, thickness: lam.tape.thickness, eigenstrain: 0.0 };
        let mut travel = Vec::new();
        let mut lines = Vec::new();
        for &a in &LEVELS {
            let k = BilayerSection::new(tape, layers(self, a), lam.width).eigencurvature;
            let (tip, points) = arc(k, self.spec.strip_length);
            travel.push(tip);
            lines.push((label(a), points));
        }
        self.shapes.push((name.to_string(), lines));
        travel
    }
}

fn fig10(strip: &mut UniformStrip) -> Trend {
    let lam = strip.spec.laminate;
    let eps = lam.paper.hygro_strain_at(1.0, &lam.fluid);
    let zeta = seed_groups(&lam, strip.spec.strip_length).zeta;
    let fig10 = strip.travel("fig10", &|s, f| s.paper(lam.paper.modulus_wet, f * eps), &|f| format!("{f:.1} x strain"));
    Trend {
        figure: "Fig. 10",
        varies: "strain loading: 0, 0.2, ..., 1 x the hygro strain (the paper's 0..1 x zeta), fully wet strip",
        parameter: LEVELS.to_vec(),
        paper_trend: "deflection grows with the strain loading",
        model_trend: format!(
            "tip travel grows with the strain, {} (zeta = {zeta:.3} with the bonded section)",
            proportion_text(&fig10, "x", "the curvature is proportional to the strain")
        ),
        agrees: increasing(&fig10),
        note: "bmac's driver is the mismatch curvature, not the paper's axial tension zeta (which with its sign would reduce the deflection)".into(),
        tip_travel_mm: fig10,
    }
}

/// Fig. 11: the fluid-conveying term scaled, mid-wetting (front moving at psi/(2 l)).
fn fig11(spec: &ValveSpec) -> Trend {
    let (lam, length) = (spec.laminate, spec.strip_length);
    let wetted = 0.5 * length;
    let medium = spec.path.segments[spec.path.segments.len() - 1].medium;
    let flux = medium.porosity * medium.washburn() / (2.0 * wetted) * lam.width * lam.paper.thickness;
    let scales = [0.0, 1e-4, 1e-3, 1e-2, 1e-1, 1.0];
    let travel_at = |scale: f64| {
        let mut s = spec.clone();
        s.dynamic_pressure_scale = scale;
        let strip = StripModel::new(&s);
        StaticSolver::new(200).solve(&strip.profile(wetted, flux)).map(|shape| shape.pose_at(strip.length).z * 1e3)
    };
    let fig11: Vec<f64> = scales.iter().map(|&s| travel_at(s).unwrap_or(f64::NAN)).collect();
    let change = fig11[5] - fig11[0];
    Trend {
        figure: "Fig. 11",
        varies: "scale of the dynamic pressure (fluid-conveying term m_f u^2): 0, 1e-4 ... 1, strip wet to mid-length",
        parameter: scales.to_vec(),
        paper_trend: "deflection falls as the dynamic pressure falls and settles at a minimum (the static response)",
        model_trend: format!(
            "the travel rises with the scale and settles on the static {:.6} mm; at the seed's own scale 1 the term adds {change:.3e} mm ({:.1e} relative)",
            fig11[0],
            change / fig11[0]
        ),
        agrees: fig11.windows(2).all(|w| w[1] >= w[0]) && change > 0.0,
        note: "the effect is real but negligible for paper (the paper scaled it up to see it)".into(),
        tip_travel_mm: fig11,
    }
}

/// Whether the travel at the last of [`LEVELS`] is in proportion to the first step, in words
/// with both numbers: an arc's tip `(1 − cos κL)/κ` grows less than its curvature `κ`.
fn proportion_text(travel: &[f64], unit: &str, driver: &str) -> String {
    let (first, last) = (LEVELS[1], LEVELS[LEVELS.len() - 1]);
    let proportional = travel[1] / first * last;
    let at_end = travel[travel.len() - 1];
    let deviation = at_end / proportional - 1.0;
    let at = |level: f64| if unit == "x" { format!("{level:.1} x") } else { format!("{unit} {level:.1}") };
    if deviation.abs() <= PROPORTIONAL {
        return format!("in proportion: {at_end:.3} mm at {}", at(last));
    }
    let how = if deviation < 0.0 { "less" } else { "more" };
    format!(
        "{how} than in proportion: {at_end:.3} mm at {}, against {proportional:.3} mm in proportion to its {:.3} mm at {} ({:+.1} %); {driver}, the travel of the arc's tip (1 - cos kL)/k is not",
        at(last),
        travel[1],
        at(first),
        100.0 * deviation
    )
}

/// Largest relative departure from proportion that [`proportion_text`] calls proportional.
const PROPORTIONAL: f64 = 1e-3;

fn fig12(strip: &mut UniformStrip) -> Trend {
    let lam = strip.spec.laminate;
    let fig12 =
        strip.travel("fig12", &|s, a| s.paper(lam.paper.modulus_wet, lam.paper.hygro_strain_at(a, &lam.fluid)), &|a| {
            format!("a = {a:.1}")
        });
    Trend {
        figure: "Fig. 12",
        varies:
            "saturation a = 0 ... 1 through the hygro strain eps_max a^A (seed eq. 9), modulus held wet, whole strip",
        parameter: LEVELS.to_vec(),
        paper_trend: "deflection rises with saturation",
        model_trend: format!("tip travel rises from 0 to {:.3} mm (A = {})", fig12[5], lam.paper.hygro_strain_exponent),
        agrees: increasing(&fig12),
        note: format!(
            "with A = 1 (not published) the hygro strain is proportional to a; the travel grows {}",
            proportion_text(&fig12, "a =", "the curvature is proportional to a")
        ),
        tip_travel_mm: fig12,
    }
}

fn fig13(strip: &mut UniformStrip) -> Trend {
    let lam = strip.spec.laminate;
    let eps = lam.paper.hygro_strain_at(1.0, &lam.fluid);
    let fig13 = strip.travel("fig13", &|s, a| s.paper(lam.paper.modulus_at(a), eps), &|a| format!("a = {a:.1}"));
    let b = lam.paper.softening_exponent();
    let peak_modulus = lam.tape.modulus * (lam.tape.thickness / lam.paper.thickness).powi(2);
    Trend {
        figure: "Fig. 13",
        varies: "saturation a = 0 ... 1 through the modulus E_dry e^(-B a) (seed eq. 10), full hygro strain, whole strip",
        parameter: LEVELS.to_vec(),
        paper_trend: "deflection rises with saturation (the modulus falls)",
        model_trend: format!(
            "tip travel rises from {:.3} mm (dry modulus) to {:.3} mm (wet)",
            fig13[0], fig13[5]
        ),
        agrees: increasing(&fig13),
        note: format!(
            "not through the rigidity: the curvature is largest at E_p h_p^2 = E_t h_t^2 (E_p = {:.2} MPa, a = {:.3}) and falls again beyond; the seed's wet 20 MPa sits just past it",
            peak_modulus * 1e-6,
            (lam.paper.modulus_dry / peak_modulus).ln() / b
        ),
        tip_travel_mm: fig13,
    }
}
