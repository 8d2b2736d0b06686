//! physics.md 8 row 1: the equilibrium collision rate of the NTC scheme against kinetic theory,
//! and the Monte Carlo <sigma c_r> check of the cross-section (physics.md 6.1).
use rarefoam::verification::dsmc::collision_box::*;
use rarefoam::verification::dsmc::collision_rate::*;

/// H2O with Bird's set at 300 K and 1e21 m^-3: nu = 8.41e5 s^-1 (physics.md 6.2; three figures,
/// so the closed form must agree to half a unit of the last one, 0.06 %).
#[test]
fn h2o_collision_frequency_is_the_quoted_one() {
    let text = properties_text(&[H2O_BIRD], "VariableHardSphere", "Tref 273;");
    let nu = nu_single(&text, 1e21, 300.0).unwrap();
    assert!((nu / 8.41e5 - 1.0).abs() < 0.0006, "nu = {nu}");
}

/// <sigma_T c_r> over Maxwellian pairs: the sample mean against the closed form within 4 standard
/// errors of the sample mean (omega 0.81 argon, 0.75, and the unlike Ar-He pair with its reduced
/// mass and pair-mean d, omega).
#[test]
fn monte_carlo_mean_sigma_cr() {
    let ar = properties_text(&[AR_SPARTA], "VariableHardSphere", "Tref 273.15;");
    let ar75 = properties_text(
        &["Ar { mass 66.3e-27; diameter 4.17e-10; internalDegreesOfFreedom 0; omega 0.75; }"],
        "VariableHardSphere",
        "Tref 273;",
    );
    let mix = properties_text(&[AR_SPARTA, HE_BIRD], "VariableSoftSphere", "Tref 273.15;");
    for (text, p, q, t) in [
        (&ar, 0, 0, 300.0),
        (&ar75, 0, 0, 1000.0),
        (&mix, 0, 1, 300.0),
        (&mix, 1, 1, 300.0),
    ] {
        let (r, s) = mc_mean_sigma_cr(text, p, q, t, 400_000, 5).unwrap();
        eprintln!("pair ({p},{q}) T {t}: MC/closed form = {r:.5} +- {s:.5}");
        assert!((r - 1.0).abs() < 4.0 * s, "ratio {r} sigma {s}");
    }
}

fn check_rate(text: &str, frac: &[f64], cells: usize, steps: u64) {
    let pop = Population {
        fractions: frac,
        cells,
        ppc: 20,
        n: 1e21,
    };
    let r = collision_rate_run(text, &pop, 300.0, steps, 3).unwrap();
    eprintln!(
        "collisions {} expected {:.1}: ratio {:.5} +- {:.5} ({:.2} s)",
        r.collisions,
        r.expected,
        r.ratio(),
        r.sigma(),
        r.wall_s
    );
    // 4 sigma of the Poisson count: a false failure once in ~16000 runs.
    assert!((r.ratio() - 1.0).abs() < 4.0 * r.sigma());
}

#[test]
fn vhs_h2o_rate() {
    check_rate(
        &properties_text(&[H2O_BIRD], "VariableHardSphere", "Tref 273;"),
        &[1.0],
        4000,
        100,
    );
}

#[test]
fn vhs_argon_rate() {
    check_rate(
        &properties_text(&[AR_SPARTA], "VariableHardSphere", "Tref 273.15;"),
        &[1.0],
        4000,
        100,
    );
}

#[test]
fn vss_argon_rate() {
    check_rate(
        &properties_text(&[AR_SPARTA], "VariableSoftSphere", "Tref 273.15;"),
        &[1.0],
        4000,
        100,
    );
}

#[test]
fn vss_mixture_rate() {
    check_rate(
        &properties_text(&[AR_SPARTA, HE_BIRD], "VariableSoftSphere", "Tref 273.15;"),
        &[0.5, 0.5],
        4000,
        100,
    );
}
