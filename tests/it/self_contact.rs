//! Issue 19, item 7: a strip that curls past a full turn passes through itself, and the run
//! says so (`self-contact`, with the time it first happens), against the closed-form geometry
//! of arcs and straight parts.

use crate::common;

use std::f64::consts::PI;

use bmac::beam::contact::{self_contact, Contact};
use bmac::beam::ArcPiece;
use bmac::sim::{self, reduced, ReducedModel, RunOptions};
use common::{parse, rel, seed_with};

const R: f64 = 0.023;

fn arc(turn: f64) -> ArcPiece {
    ArcPiece { length: turn * R, curvature: 1.0 / R }
}

fn straight(length: f64) -> ArcPiece {
    ArcPiece { length, curvature: 0.0 }
}

#[test]
fn an_arc_touches_itself_when_it_closes_and_a_tangent_tail_never_meets_it() {
    // An arc of curvature κ and length l overlaps itself from κl = 2π. The chord polygon
    // (1° chords) touches within 1e-3 rad of it.
    assert_eq!(self_contact(&[arc(2.0 * PI - 1e-3)]), None);
    assert!(matches!(self_contact(&[arc(2.0 * PI + 1e-9)]), Some(Contact::FullTurn(_))));
    // Wet arc then a straight dry tail: the tail is tangent to the arc's circle at their
    // junction, and a tangent meets its circle only there, so however long the tail and
    // however far the arc has turned short of 2π, the centreline never meets itself.
    for turn in [PI + 0.1, 1.5 * PI, 1.9 * PI, 2.0 * PI - 1e-3] {
        for tail in [0.1 * R, R, 10.0 * R, 100.0 * R] {
            assert_eq!(self_contact(&[arc(turn), straight(tail)]), None, "turn {turn}, tail {tail}");
        }
    }
    // Straight dry part then a wet arc (tip-fed): the dry part is tangent to the circle too.
    for dry in [0.1 * R, 10.0 * R] {
        assert_eq!(self_contact(&[straight(dry), arc(2.0 * PI - 1e-3)]), None);
        assert!(self_contact(&[straight(dry), arc(2.0 * PI + 1e-9)]).is_some());
    }
}

#[test]
fn a_hook_crosses_its_own_shank_exactly_when_its_tail_reaches_it() {
    // A shank of length a along x, an arc of radius R turning 3π/2 (centre (a, R); it ends at
    // (a − R, R) heading −z), then a tail of length d: the tail reaches the shank (z = 0) at
    // x = a − R after d = R.
    let a = 3.0 * R;
    let hook = |d: f64| self_contact(&[straight(a), arc(1.5 * PI), straight(d)]);
    assert_eq!(hook(R * (1.0 - 1e-3)), None);
    let Some(Contact::Crossing(s1, s2)) = hook(R * (1.0 + 1e-3)) else { panic!("{:?}", hook(R * 1.001)) };
    // The arc lengths are the starts of the two chords that cross: the shank's and the tail's
    // (a straight part is one chord).
    assert_eq!(s1, 0.0);
    assert!(rel(s2, a + 1.5 * PI * R) < 1e-12, "{s2}");
}

/// The seed strip `length_mm` long, run to `t_end_s`, fed at `side`.
fn long_seed(length_mm: f64, t_end_s: f64, side: &str) -> String {
    seed_with("length_mm = 20.0", &format!("length_mm = {length_mm}"))
        .replace("t_end_s = 300.0", &format!("t_end_s = {t_end_s}"))
        .replace("side = \"clamp\"", &format!("side = \"{side}\""))
        .replace("fidelity = \"auto\"", "fidelity = \"reduced\"")
}

/// The first self-contact of `text`'s reduced model, and the run's warning.
fn contact_of(text: &str) -> (Option<reduced::SelfContact>, Option<String>) {
    let spec = parse(text).unwrap().spec;
    let found = reduced::events(&ReducedModel::new(&spec), spec.gap, spec.t_end).self_contact;
    let plan = sim::plan(&spec, &RunOptions::default()).unwrap();
    let warning = plan.choice.warnings.iter().find(|w| w.code == "self-contact").map(|w| w.message.clone());
    (found, warning)
}

#[test]
fn a_150_mm_seed_strip_warns_when_its_wet_arc_closes() {
    // tools/reference/statics.json, case 1: κ = 43.1624 1/m; level Washburn front l² = ψ t. The
    // wet arc closes at l = 2π/κ = 145.571 mm, reached at t = l²/ψ = 2539.66 s; the strip
    // wets fully at 2696.5 s, so only a run past that sees it.
    let (kappa, psi) = (43.162372001738504, 8.344e-6);
    let l = 2.0 * PI / kappa;
    let t = l * l / psi;
    for side in ["clamp", "tip"] {
        let (found, warning) = contact_of(&long_seed(150.0, 3000.0, side));
        let found = found.unwrap_or_else(|| panic!("{side}: no contact"));
        println!("{side}-fed: contact at {:.6} s ({:.4} mm), closed form {t:.6} s", found.time, found.wetted * 1e3);
        assert!(rel(found.wetted, l) < 1e-9 && rel(found.time, t) < 1e-9, "{found:?}");
        let warning = warning.expect("a self-contact warning");
        assert!(warning.contains(&format!("t = {:.6e} s", found.time)), "{warning}");
        // The same strip under a vanishing axial force takes the elastica and its chords:
        // the first contact is bisected between the samples to within 1e-5 of the closed form.
        let loaded = long_seed(150.0, 3000.0, side).replace("[solver]", "[load]\naxial_tension_n = 1e-9\n\n[solver]");
        let found = contact_of(&loaded).0.expect("a contact of the elastica");
        println!("  elastica: {:.6} s, {:.2e} from the closed form", found.time, rel(found.time, t));
        assert!(rel(found.time, t) < 1e-5, "{found:?}");
    }
}

#[test]
fn the_seed_and_a_strip_short_of_a_full_turn_do_not_warn() {
    let seed = std::fs::read_to_string(common::design_path("seed-bmac.toml")).unwrap();
    for text in [seed.clone(), seed.replace("gravity = \"none\"", "gravity = \"toward-tape\"")] {
        assert_eq!(contact_of(&text), (None, None));
    }
    // The 150 mm strip by the seed's t_end of 300 s is wet over √(ψ t) = 50.0 mm: it has turned
    // κl = 2.16 rad, its largest travel 136.8 mm at a quarter turn, and has not touched itself.
    assert_eq!(contact_of(&long_seed(150.0, 300.0, "clamp")), (None, None));
}
