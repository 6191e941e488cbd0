//! Paper grades, tapes and fluids as plain SI values; the wet-paper laws; the bilayer section.

pub mod hydraulic;
pub mod laws;
pub mod section;

use section::{BilayerSection, Layer};

/// Acceleration of gravity, m/s².
pub const GRAVITY: f64 = 9.80665;

/// Properties of one paper grade, SI units. Wicking values are for water at 20 °C.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Paper {
    /// Dry thickness, m.
    pub thickness: f64,
    /// Basis weight (dry mass per area), kg/m².
    pub basis_weight: f64,
    /// Porosity, dimensionless, in (0, 1).
    pub porosity: f64,
    /// Dry Young's modulus, Pa.
    pub modulus_dry: f64,
    /// Young's modulus at full saturation `a = 1`, Pa.
    pub modulus_wet: f64,
    /// Hygro-expansion strain at `a = 1`, dimensionless (seed eq. 9, `ε_max`).
    pub hygro_strain_max: f64,
    /// Exponent `A` of seed eq. 9.
    pub hygro_strain_exponent: f64,
    /// Lucas–Washburn coefficient `ψ` for water at 20 °C, m²/s (`l² = ψ t`).
    pub washburn_water: f64,
    /// Darcy permeability, m².
    pub permeability: f64,
}

/// Properties of the tape layer, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tape {
    /// Thickness (backing and adhesive), m.
    pub thickness: f64,
    /// Effective Young's modulus, Pa.
    pub modulus: f64,
    /// Density, kg/m³.
    pub density: f64,
}

impl Tape {
    /// A tape from its properties in SI: thickness, modulus, density.
    pub fn from_si(v: [f64; 3]) -> Tape {
        Tape { thickness: v[0], modulus: v[1], density: v[2] }
    }

    /// The properties in SI, in the order of [`Tape::from_si`].
    pub fn to_si(&self) -> [f64; 3] {
        [self.thickness, self.modulus, self.density]
    }
}

/// Properties of the liquid, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fluid {
    /// Density, kg/m³.
    pub density: f64,
    /// Dynamic viscosity, Pa·s.
    pub viscosity: f64,
    /// Surface tension, N/m.
    pub surface_tension: f64,
    /// Contact angle on cellulose, rad.
    pub contact_angle: f64,
    /// Multiplier on the paper's hygro strain relative to water (brief, section 2).
    pub swelling_factor: f64,
}

impl Fluid {
    /// A fluid from its properties in SI: density, viscosity, surface tension, contact angle
    /// (rad), swelling factor.
    pub fn from_si(v: [f64; 5]) -> Fluid {
        Fluid { density: v[0], viscosity: v[1], surface_tension: v[2], contact_angle: v[3], swelling_factor: v[4] }
    }

    /// The properties in SI, in the order of [`Fluid::from_si`].
    pub fn to_si(&self) -> [f64; 5] {
        [self.density, self.viscosity, self.surface_tension, self.contact_angle, self.swelling_factor]
    }

    /// The capillary pressure of a paper filled with this fluid over water's at 20 °C:
    /// `P_c ∝ σ cos θ` (brief, section 2).
    pub fn wetting_factor(&self) -> f64 {
        self.surface_tension * self.contact_angle.cos() / WATER_20C.surface_tension
    }

    /// The wicking rate `ψ = 2 k P_c/(φ μ)` of this fluid over water's at 20 °C in the same
    /// paper: `ψ ∝ σ cos θ / μ`.
    pub fn washburn_factor(&self) -> f64 {
        self.wetting_factor() * WATER_20C.viscosity / self.viscosity
    }
}

/// Water at 20 °C, the reference fluid of every catalog wicking value.
pub const WATER_20C: Fluid =
    Fluid { density: 998.2, viscosity: 1.002e-3, surface_tension: 72.7e-3, contact_angle: 0.0, swelling_factor: 1.0 };

/// Wicking properties of one paper for one fluid, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WickingMedium {
    /// Darcy permeability, m².
    pub permeability: f64,
    /// Capillary pressure at the wetting front, Pa.
    pub capillary_pressure: f64,
    /// Porosity, dimensionless.
    pub porosity: f64,
    /// Paper thickness, m.
    pub thickness: f64,
    /// Fluid viscosity, Pa·s.
    pub viscosity: f64,
    /// Fluid density, kg/m³.
    pub density: f64,
}

impl WickingMedium {
    /// The wicking medium of `paper` filled with `fluid`.
    ///
    /// The catalog gives `ψ` for water at 20 °C and the permeability; the capillary pressure
    /// follows from `ψ = 2 k P_c / (φ μ)` (brief, section 2) and scales with `σ cos θ` for
    /// another fluid, so `ψ` scales with `σ cos θ / μ`.
    pub fn new(paper: &Paper, fluid: &Fluid) -> Self {
        let water = WATER_20C;
        let pc_water = paper.washburn_water * paper.porosity * water.viscosity / (2.0 * paper.permeability);
        let wetting = fluid.wetting_factor();
        WickingMedium {
            permeability: paper.permeability,
            capillary_pressure: pc_water * wetting,
            porosity: paper.porosity,
            thickness: paper.thickness,
            viscosity: fluid.viscosity,
            density: fluid.density,
        }
    }

    /// Lucas–Washburn coefficient `ψ = 2 k P_c / (φ μ)`, m²/s.
    pub fn washburn(&self) -> f64 {
        2.0 * self.permeability * self.capillary_pressure / (self.porosity * self.viscosity)
    }

    /// The inertia time of the liquid column, `τ = ρ k / (μ φ)`, s: its momentum per unit pore
    /// volume is `ρ u/φ` for the Darcy velocity `u`, against the drag `μ u/k` (docs/model.md).
    pub fn inertia_time(&self) -> f64 {
        self.density * self.permeability / (self.viscosity * self.porosity)
    }
}

impl Paper {
    /// A paper from its properties in SI, in the order of the design key table
    /// ([`crate::design::keys::PAPER`]).
    pub fn from_si(v: [f64; 9]) -> Paper {
        Paper {
            thickness: v[0],
            basis_weight: v[1],
            porosity: v[2],
            modulus_dry: v[3],
            modulus_wet: v[4],
            hygro_strain_max: v[5],
            hygro_strain_exponent: v[6],
            washburn_water: v[7],
            permeability: v[8],
        }
    }

    /// The properties in SI, in the order of [`Paper::from_si`].
    pub fn to_si(&self) -> [f64; 9] {
        [
            self.thickness,
            self.basis_weight,
            self.porosity,
            self.modulus_dry,
            self.modulus_wet,
            self.hygro_strain_max,
            self.hygro_strain_exponent,
            self.washburn_water,
            self.permeability,
        ]
    }

    /// Softening exponent `B` of seed eq. 10.
    pub fn softening_exponent(&self) -> f64 {
        laws::softening_exponent(self.modulus_dry, self.modulus_wet)
    }

    /// Young's modulus at liquid fraction `a`, Pa (seed eq. 10).
    pub fn modulus_at(&self, saturation: f64) -> f64 {
        laws::paper_modulus(self.modulus_dry, self.softening_exponent(), saturation)
    }

    /// Hygro strain at liquid fraction `a` for `fluid`, dimensionless (seed eq. 9).
    pub fn hygro_strain_at(&self, saturation: f64, fluid: &Fluid) -> f64 {
        fluid.swelling_factor * laws::hygro_strain(self.hygro_strain_max, self.hygro_strain_exponent, saturation)
    }
}

/// The laminate of one paper on one tape, at any saturation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Laminate {
    /// The paper layer.
    pub paper: Paper,
    /// The tape layer.
    pub tape: Tape,
    /// The absorbed liquid.
    pub fluid: Fluid,
    /// Strip width, m.
    pub width: f64,
}

impl Laminate {
    /// Thickness of the laminate, paper and tape, m. The model swells the paper in its plane
    /// only (the hygro strain bends the strip; no law for its thickness): wet or dry, the
    /// section has the dry paper's thickness, and so does the laminate.
    pub fn thickness(&self) -> f64 {
        self.paper.thickness + self.tape.thickness
    }

    /// Bonded section at liquid fraction `a` (modulus and strain from seed eqs. 9–10).
    pub fn section_at(&self, saturation: f64) -> BilayerSection {
        let tape = Layer { modulus: self.tape.modulus, thickness: self.tape.thickness, eigenstrain: 0.0 };
        let paper = Layer {
            modulus: self.paper.modulus_at(saturation),
            thickness: self.paper.thickness,
            eigenstrain: self.paper.hygro_strain_at(saturation, &self.fluid),
        };
        BilayerSection::new(tape, paper, self.width)
    }

    /// Mass per unit length at liquid fraction `a`, kg/m: paper fibres, tape and the liquid
    /// filling a fraction `a` of the pores.
    pub fn mass_per_length(&self, saturation: f64) -> f64 {
        let paper = self.paper.basis_weight;
        let tape = self.tape.density * self.tape.thickness;
        let liquid = self.fluid.density * self.paper.porosity * self.paper.thickness * saturation.clamp(0.0, 1.0);
        self.width * (paper + tape + liquid)
    }

    /// Mass per unit length of the liquid alone at liquid fraction `a`, kg/m (the
    /// fluid-conveying mass `m_f`).
    pub fn liquid_mass_per_length(&self, saturation: f64) -> f64 {
        self.width * self.fluid.density * self.paper.porosity * self.paper.thickness * saturation.clamp(0.0, 1.0)
    }
}
