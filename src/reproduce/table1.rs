//! Seed Table 1's groups for the fully wet seed strip: as printed, with the paper's `Σ E_i I_i`
//! and corrected inputs, and with the bonded section bmac uses.

use serde::Serialize;

use crate::materials::section::seed_groups;
use crate::materials::GRAVITY;
use crate::sim::ValveSpec;

#[derive(Debug, Serialize)]
pub struct Groups {
    pub zeta: f64,
    pub eta_s2: f64,
    pub q_per_m: f64,
    pub flexural_rigidity_n_m2: f64,
    pub axial_rigidity_n: f64,
    pub strain: f64,
    pub mass_per_length_kg_m: f64,
}

#[derive(Debug, Serialize)]
pub struct Table1 {
    /// The paper's groups as printed (its r_F = Σ E_i I_i, its ε_o = 2.5e-6 and its misprinted
    /// densities 1.44e-3 and 85e-3 kg/m³).
    pub paper_literal: Groups,
    /// The paper's Σ E_i I_i with the corrected inputs (ε_max = 0.008, tape 1440 kg/m³, paper
    /// 85 g/m², the liquid in the pores).
    pub sum_ei: Groups,
    /// The bonded transformed section about the modulus-weighted neutral axis (bmac).
    pub bonded: Groups,
    pub rigidity_ratio_bonded_over_sum: f64,
    pub paper_values_printed: bool,
    pub explanation: &'static str,
}

pub(super) fn table1(spec: &ValveSpec) -> Table1 {
    let lam = spec.laminate;
    let length = spec.strip_length;
    let bonded = seed_groups(&lam, length);
    let wet = lam.section_at(1.0);
    let sum_ei = wet.unbonded_rigidity();
    let axial = wet.axial_rigidity;
    let strain = lam.paper.hygro_strain_at(1.0, &lam.fluid);
    let mass = lam.mass_per_length(1.0);
    let paper_area = lam.width * lam.paper.thickness;
    let fluid_load = |r: f64| lam.fluid.density * GRAVITY * lam.paper.porosity * paper_area * length.powi(4) / r;
    let groups = |r: f64, eps: f64, m: f64, q: f64| Groups {
        zeta: axial * eps * length * length / r,
        eta_s2: m * length.powi(4) / r,
        q_per_m: q,
        flexural_rigidity_n_m2: r,
        axial_rigidity_n: axial,
        strain: eps,
        mass_per_length_kg_m: m,
    };
    // The paper as printed: eps_o = 2.5e-6, rho_t = 1.44e-3, rho_p = 85e-3 kg/m^3, rho_f = 1000,
    // q with the whole paper area A_p.
    let literal_mass = lam.width * (1.44e-3 * lam.tape.thickness + 85e-3 * lam.paper.thickness);
    let literal_q = 1000.0 * GRAVITY * paper_area * length.powi(4) / sum_ei;
    Table1 {
        paper_literal: groups(sum_ei, 2.5e-6, literal_mass, literal_q),
        sum_ei: groups(sum_ei, strain, mass, fluid_load(sum_ei)),
        bonded: Groups { zeta: bonded.zeta, eta_s2: bonded.eta, q_per_m: bonded.fluid_load, ..groups(bonded.bending_rigidity, strain, mass, 0.0) },
        rigidity_ratio_bonded_over_sum: bonded.bending_rigidity / sum_ei,
        paper_values_printed: false,
        explanation: "Sum E_i I_i bends each layer about its own centroid, as if the paper and the tape slid on each other (an unbonded stack). Bonded layers bend about one modulus-weighted neutral axis, and each layer adds its parallel-axis term E_i A_i d_i^2; for the wet seed strip that makes r_F 4.0 times larger. Every group divides by r_F, so zeta, eta and q are 4.0 times smaller with the bonded section. The paper prints the expressions only, not values; its literal inputs (eps_o = 2.5e-6, densities 1.44e-3 and 85e-3 kg/m^3) are misprints (docs/errata.md).",
    }
}
