//! `rarefoam dsmcInitialise --fromFields`: re-seed a run from its macroscopic fields with half
//! the `nEquivalentParticles`; the particle count doubles, the new state carries the fields'
//! density, velocity and temperature, and `run` continues from it.
#[path = "common/dsmc.rs"]
mod dsmc_common;
use dsmc_common::*;
use rarefoam::foam::field_io::{FieldKind, VolField};
use std::fs;
use std::path::Path;

const KB: f64 = 1.380649e-23;
const MASS: f64 = 66.3e-27;

fn field(dir: &Path, name: &str, n: usize) -> Vec<f64> {
    let f = VolField::read(&dir.join(name)).unwrap();
    f.internal_data().expand(n)
}

fn n_cells(dir: &Path) -> usize {
    // dsmcRhoN is written for every cell.
    let f = VolField::read(&dir.join("dsmcRhoN")).unwrap();
    assert_eq!(f.kind, FieldKind::Scalar);
    f.internal_data().n_elements().unwrap()
}

fn set_n_eq(case: &Path, n_eq: f64) {
    let p = case.join("constant/dsmcProperties");
    let text = fs::read_to_string(&p).unwrap();
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with("nEquivalentParticles") {
                format!("nEquivalentParticles {n_eq:e};")
            } else {
                l.to_string()
            }
        })
        .collect();
    fs::write(&p, out.join("\n") + "\n").unwrap();
}

/// Particles in the header of uniform/dsmcState.
fn state_count(time: &Path) -> u64 {
    let b = fs::read(time.join("uniform/dsmcState")).unwrap();
    let m = b"rarefoam dsmcState 1\n".len();
    u64::from_le_bytes(b[m..m + 8].try_into().unwrap())
}

#[test]
fn reseed_from_fields_with_half_the_weight() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    let n_eq = 2e13;
    box_case(
        &c,
        &BoxCase {
            n_eq,
            end_steps: 10,
            write_steps: 10,
            ..Default::default()
        },
    );
    prepare(&c);
    rarefoam(&c, &["run", "--threads", "2"]);
    let t = c.join("2e-05");
    let n = n_cells(&t);
    let vol = 1e-3 / n as f64; // uniform cells of the 0.1 m box
    let rho = field(&t, "rhoNMean", n);
    let u = field(&t, "UMean", n);
    let tt = field(&t, "translationalT", n);
    let n_old: f64 = field(&t, "dsmcRhoN", n).iter().sum();
    assert_eq!(n_old as u64, state_count(&t));
    assert!(n_old > 3000.0, "{n_old}");

    set_n_eq(&c, n_eq / 2.0);
    let log = rarefoam(&c, &["dsmcInitialise", "--fromFields"]);
    assert!(log.contains("--fromFields"), "{log}");
    let w = n_eq / 2.0 / vol; // molecules per particle per cell volume
    let cnt = field(&t, "dsmcRhoN", n);
    let n_new: f64 = cnt.iter().sum();
    // The old state did not survive: the state holds the new particles.
    assert_eq!(n_new as u64, state_count(&t));
    // The fields the re-seed read stay as they were.
    assert_eq!(field(&t, "rhoNMean", n), rho);

    // Count. Per tet the count is floor(x) + Bernoulli(frac x): variance below the Poisson
    // value, so 4 sqrt(N_exp) is a >= 4 sigma bound. Against the old instantaneous count (an
    // open box: its own Poisson scatter about the window mean) the variance of N_new - 2 N_old
    // is below N_exp + 4 N_old.
    let n_exp: f64 = rho.iter().map(|r| r * vol / (n_eq / 2.0)).sum();
    eprintln!("n_old {n_old} n_new {n_new} n_exp {n_exp}");
    assert!(
        (n_new - n_exp).abs() < 4.0 * n_exp.sqrt(),
        "{n_new} particles for an expected {n_exp}"
    );
    assert!(
        (n_new - 2.0 * n_old).abs() < 4.0 * (n_exp + 4.0 * n_old).sqrt(),
        "{n_new} particles, were {n_old}: not doubled"
    );

    // Velocity and temperature, summed over the cells given the cells' new counts n_c: the
    // momentum sum differs from sum n_c m U_c by a sum of independent Gaussians of variance
    // n_c m k T_c per component; the thermal energy about the field velocity,
    // sum_i m |u_i - U_c|^2 / 2 = E_c - P_c.U_c + n_c m |U_c|^2 / 2 (exact, from the cell sums),
    // from 3/2 n_c k T_c with variance 3/2 n_c (k T_c)^2 (u = U + sigma g, Var |g|^2 = 6).
    let mom = field(&t, "momentum", n);
    let lke = field(&t, "linearKE", n);
    let mut dp = [0.0; 3];
    let mut var_p = 0.0;
    let (mut de, mut var_e) = (0.0, 0.0);
    for cc in 0..n {
        let nc = cnt[cc];
        let uc = [u[3 * cc], u[3 * cc + 1], u[3 * cc + 2]];
        let u2: f64 = uc.iter().map(|x| x * x).sum();
        let kt = KB * tt[cc];
        let mut pu = 0.0;
        for k in 0..3 {
            dp[k] += mom[3 * cc + k] / w - nc * MASS * uc[k];
            pu += mom[3 * cc + k] / w * uc[k];
        }
        var_p += nc * MASS * kt;
        de += lke[cc] / w - pu + 0.5 * nc * MASS * u2 - 1.5 * nc * kt;
        var_e += 1.5 * nc * kt * kt;
    }
    eprintln!(
        "dp {dp:?} sigma {} de {de} sigma {}",
        var_p.sqrt(),
        var_e.sqrt()
    );
    for (k, x) in dp.iter().enumerate() {
        assert!(
            x.abs() < 4.0 * var_p.sqrt(),
            "momentum component {k}: {x} against sigma {}",
            var_p.sqrt()
        );
    }
    assert!(
        de.abs() < 4.0 * var_e.sqrt(),
        "thermal energy {de} against sigma {}",
        var_e.sqrt()
    );
    // The same seed on the same fields gives the same particles (the mean fields were kept).
    let before = fs::read(t.join("uniform/dsmcState")).unwrap();
    rarefoam(&c, &["dsmcInitialise", "--fromFields"]);
    assert!(before == fs::read(t.join("uniform/dsmcState")).unwrap());

    // The run continues from the re-seeded state.
    set_control(&c, "endTime", &format!("{:e}", 20.0 * 2e-6));
    let log = rarefoam(&c, &["run", "--threads", "1"]);
    assert!(log.contains("start time 2e-05"), "{log}");
    let n_end: f64 = field(&c.join("4e-05"), "dsmcRhoN", n).iter().sum();
    assert!(
        (n_end - n_new).abs() < 0.2 * n_new,
        "{n_end} particles after the continued run, {n_new} after the re-seed"
    );
}

#[test]
fn reseed_needs_the_fields() {
    let d = tempfile::tempdir().unwrap();
    let c = d.path().join("c");
    box_case(&c, &BoxCase::default());
    prepare(&c);
    // A freshly initialised time has no means.
    let err = rarefoam_fails(&c, &["dsmcInitialise", "--fromFields"]);
    assert!(err.contains("UMean"), "{err}");
    // A non-positive temperature in an occupied cell names the file and the cell.
    rarefoam(&c, &["run"]);
    let t = c.join("2e-05");
    let path = t.join("translationalT");
    let text = fs::read_to_string(&path).unwrap();
    let start = text.find("internalField").unwrap();
    let mut lines: Vec<String> = text[start..].lines().map(String::from).collect();
    // internalField nonuniform List<scalar> \n N \n ( \n v0 ...: make the first value negative.
    lines[3] = "-1".into();
    fs::write(&path, format!("{}{}\n", &text[..start], lines.join("\n"))).unwrap();
    let err = rarefoam_fails(&c, &["dsmcInitialise", "--fromFields"]);
    assert!(
        err.contains("translationalT") && err.contains("cell 0"),
        "{err}"
    );
}
